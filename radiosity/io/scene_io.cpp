// radiosity/io/scene_io.cpp — LoadScene: format dispatch, frame, finishing, warnings.
//
// Reads any scene file LoadScene knows (see scene_io.h for formats, the frame
// mapping and the --emit grammar). The readers (obj_reader.cpp, ply_reader.cpp, mgf_reader.cpp)
// deliver materials and raw polygons already in scene metres; this file
// finishes every polygon (polygon.cpp) and reports. Errors: InputError naming
// file and line; UsageError for bad options.
#include "io/scene_io.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <unordered_map>

#include "io/mgf/mgf_reader.h"
#include "io/obj_reader.h"
#include "io/ply_reader.h"
#include "scene/coplanar_covers.h"
#include "scene/polygon.h"
#include "util/error.h"
#include "util/parse.h"

namespace beamrad {
namespace {

std::string Lower(std::string s) {
  for (char& c : s) c = char(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

std::string Trim(const std::string& s) {
  size_t b = s.find_first_not_of(" \t\r\n");
  if (b == std::string::npos) return "";
  size_t e = s.find_last_not_of(" \t\r\n");
  return s.substr(b, e - b + 1);
}

std::string Extension(const std::string& path) {
  size_t slash = path.find_last_of("/\\");
  size_t dot = path.find_last_of('.');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return "";
  return Lower(path.substr(dot));
}

std::string Stem(const std::string& path) {
  size_t slash = path.find_last_of("/\\");
  std::string base = slash == std::string::npos ? path : path.substr(slash + 1);
  size_t dot = base.find_last_of('.');
  return dot == std::string::npos || dot == 0 ? base : base.substr(0, dot);
}

// The polygon's vertices from its lexicographically smallest rotation: faces with
// the same vertices in the same cyclic order (same orientation) compare equal.
std::vector<std::array<double, 3>> VertexCycle(const std::vector<Vec3>& polygon) {
  std::vector<std::array<double, 3>> v;
  for (const Vec3& p : polygon) v.push_back({p.x, p.y, p.z});
  const size_t n = v.size();
  size_t best = 0;
  for (size_t i = 1; i < n; ++i) {
    for (size_t k = 0; k < n; ++k) {
      const auto& a = v[(i + k) % n];
      const auto& b = v[(best + k) % n];
      if (a != b) {
        if (a < b) best = i;
        break;
      }
    }
  }
  std::rotate(v.begin(), v.begin() + best, v.end());
  return v;
}

uint64_t HashCycle(const std::vector<std::array<double, 3>>& cycle) {
  uint64_t h = 1469598103934665603ull;  // FNV-1a over the coordinates' bits
  for (const auto& p : cycle)
    for (double x : p) {
      if (x == 0) x = 0;  // -0 == 0
      uint64_t bits;
      std::memcpy(&bits, &x, sizeof bits);
      h = (h ^ bits) * 1099511628211ull;
    }
  return h;
}

}  // namespace

// --- EmitterRule -------------------------------------------------------------

bool EmitterRule::Matches(const Vec3& centroid, const std::array<uint8_t, 3>* face_colour) const {
  if (kind == Kind::kColour) return face_colour != nullptr && *face_colour == colour;
  const double c = centroid[axis];
  switch (op) {
    case Op::kGreater:
      return c > threshold;
    case Op::kGreaterEqual:
      return c >= threshold;
    case Op::kLess:
      return c < threshold;
    case Op::kLessEqual:
      return c <= threshold;
  }
  return false;
}

EmitterRule ParseEmitterRule(const std::string& text_in) {
  const std::string text = Trim(text_in);
  auto fail = [&](const std::string& why) -> UsageError {
    return UsageError("--emit '" + text_in + "': " + why +
                      " (expected '#RRGGBB=R,G,B' or e.g. 'z>2.9=R,G,B'; Ke in W/(sr m^2))");
  };
  EmitterRule rule;
  rule.text = text;
  const size_t eq = text.rfind('=');
  if (eq == std::string::npos || eq == 0 || eq + 1 == text.size())
    throw fail("missing SELECTOR=KE");
  std::string selector = text.substr(0, eq);  // spaces are insignificant: "z > 2.9"
  selector.erase(std::remove_if(selector.begin(), selector.end(),
                                [](char c) { return std::isspace(static_cast<unsigned char>(c)); }),
                 selector.end());
  const std::string value = Trim(text.substr(eq + 1));

  // Emitted radiance.
  std::vector<double> ke;
  size_t start = 0;
  while (true) {
    size_t comma = value.find(',', start);
    std::string part =
        Trim(value.substr(start, comma == std::string::npos ? std::string::npos : comma - start));
    double x;
    if (!ParseDecimal(part, &x)) throw fail("radiance '" + part + "' is not a number");
    if (!std::isfinite(x) || x < 0) throw fail("radiance must be finite and non-negative");
    ke.push_back(x);
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  if (ke.size() == 1) ke.assign(3, ke[0]);
  if (ke.size() != 3) throw fail("radiance needs 1 or 3 values, got " + std::to_string(ke.size()));
  rule.emission = Rgb(ke[0], ke[1], ke[2]);
  if (!(rule.emission.r > 0 || rule.emission.g > 0 || rule.emission.b > 0))
    throw fail("radiance is zero in every channel");

  // Selector.
  if (selector.size() >= 1 && selector[0] == '#') {
    if (selector.size() != 7 || !std::all_of(selector.begin() + 1, selector.end(), [](char c) {
          return std::isxdigit(static_cast<unsigned char>(c));
        }))
      throw fail("colour '" + selector + "' is not #RRGGBB");
    rule.kind = EmitterRule::Kind::kColour;
    for (int i = 0; i < 3; ++i)
      rule.colour[i] = uint8_t(std::strtoul(selector.substr(1 + 2 * i, 2).c_str(), nullptr, 16));
    return rule;
  }
  if (selector.size() < 3) throw fail("selector '" + selector + "' not understood");
  const char axis = char(std::tolower(static_cast<unsigned char>(selector[0])));
  if (axis < 'x' || axis > 'z') throw fail("selector '" + selector + "' not understood");
  rule.kind = EmitterRule::Kind::kCoordinate;
  rule.axis = axis - 'x';
  size_t num;  // where the number starts
  if (selector.compare(1, 2, ">=") == 0) {
    rule.op = EmitterRule::Op::kGreaterEqual, num = 3;
  } else if (selector.compare(1, 2, "<=") == 0) {
    rule.op = EmitterRule::Op::kLessEqual, num = 3;
  } else if (selector[1] == '>') {
    rule.op = EmitterRule::Op::kGreater, num = 2;
  } else if (selector[1] == '<') {
    rule.op = EmitterRule::Op::kLess, num = 2;
  } else {
    throw fail("selector '" + selector + "' needs one of > >= < <=");
  }
  const std::string threshold = Trim(selector.substr(num));
  if (!ParseDecimal(threshold, &rule.threshold) || !std::isfinite(rule.threshold))
    throw fail("threshold '" + threshold + "' is not a number");
  return rule;
}

// --- frame -------------------------------------------------------------------

void ValidateLoadOptions(const LoadOptions& options) {
  if (!(options.scale > 0) || !std::isfinite(options.scale))
    throw UsageError("--scale must be a positive finite number, got " +
                     std::to_string(options.scale));
  static const char* kAxes[] = {"x", "y", "z", "-x", "-y", "-z", "+x", "+y", "+z"};
  if (std::find(std::begin(kAxes), std::end(kAxes), Lower(options.up)) == std::end(kAxes))
    throw UsageError("--up must be one of x, y, z, -x, -y, -z; got '" + options.up + "'");
  if (options.two_sided && options.one_sided)
    throw UsageError("--two-sided and --one-sided contradict each other; give one");
}

Vec3 ToSceneFrame(const LoadOptions& options, const Vec3& file_point) {
  const Vec3 p = options.scale * file_point;
  std::string up = Lower(options.up);
  if (!up.empty() && up[0] == '+') up.erase(0, 1);
  if (up == "z") return p;
  if (up == "y") return Vec3(p.x, -p.z, p.y);
  if (up == "x") return Vec3(-p.z, p.y, p.x);
  if (up == "-z") return Vec3(p.x, -p.y, -p.z);
  if (up == "-y") return Vec3(p.x, p.z, -p.y);
  if (up == "-x") return Vec3(p.z, p.y, -p.x);
  throw UsageError("--up must be one of x, y, z, -x, -y, -z; got '" + options.up + "'");
}

// --- warnings ----------------------------------------------------------------

void LoadWarnings::Add(const std::string& what, const std::string& where, int count) {
  if (count <= 0) return;
  for (Entry& e : entries_) {
    if (e.what == what) {
      e.count += count;
      return;
    }
  }
  entries_.push_back({what, where, count});
}

int LoadWarnings::Total() const {
  int total = 0;
  for (const Entry& e : entries_) total += e.count;
  return total;
}

std::vector<std::string> LoadWarnings::Lines(const std::string& file) const {
  std::vector<std::string> lines;
  for (const Entry& e : entries_) {
    std::string what = e.what;
    size_t hash = what.find("{count}");
    if (hash != std::string::npos) what.replace(hash, 7, std::to_string(e.count));
    std::string line = "beamrad: warning: " + file + ": " + what;
    if (!e.first_where.empty()) line += " (first at " + e.first_where + ")";
    lines.push_back(line);
  }
  return lines;
}

// --- LoadScene ---------------------------------------------------------------

namespace {

/// The reader of the file's extension appends its raw surfaces and materials.
void ReadByExtension(const std::string& path, const LoadOptions& options, Scene* scene,
                     LoadWarnings* warnings) {
  std::error_code error;  // a directory opens as an empty file
  if (std::filesystem::is_directory(path, error))
    throw InputError(path, 0, "is a directory, not a scene file");
  const std::string ext = Extension(path);
  if (ext == ".obj") {
    if (!options.emitters.empty())
      throw UsageError(
          "--emit applies to PLY and OFF scenes only; an OBJ scene's emitters are "
          "its MTL materials with Ke > 0 (" +
          path + ")");
    ReadObj(path, options, scene, warnings);
  } else if (ext == ".ply") {
    ReadPly(path, options, scene, warnings);
  } else if (ext == ".off") {
    ReadOff(path, options, scene, warnings);
  } else if (ext == ".mgf") {
    if (!options.emitters.empty())
      throw UsageError(
          "--emit applies to PLY and OFF scenes only; an MGF scene's emitters are "
          "its materials with ed > 0 (" +
          path + ")");
    ReadMgf(path, options, scene, warnings);
  } else {
    throw InputError(path, 0,
                     "unknown scene format '" + ext + "' (expected .obj, .mgf, .ply or .off)");
  }
}

void CheckMaterials(const Scene& scene, const std::string& path) {
  for (const Material& m : scene.materials) {
    for (int c = 0; c < 3; ++c) {
      if (!(m.reflectance[c] >= 0 && m.reflectance[c] <= 1))
        throw InputError(path, 0, "material '" + m.name + "': reflectance outside [0, 1]");
      if (!(m.emission[c] >= 0) || !std::isfinite(m.emission[c]))
        throw InputError(path, 0, "material '" + m.name + "': emission negative or not finite");
    }
  }
}

/// Beyond ±1e9 m (a wrong --scale, or junk) areas and the scene epsilon overflow.
void CheckCoordinates(const Scene& scene) {
  for (const Surface& s : scene.surfaces)
    for (const Vec3& p : s.polygon)
      if (std::max({std::fabs(p.x), std::fabs(p.y), std::fabs(p.z)}) > kMaxCoordinate &&
          std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z)) {
        char buf[160];
        std::snprintf(buf, sizeof buf,
                      ": vertex (%g %g %g) m lies beyond ±%g m from the origin (wrong --scale?)",
                      p.x, p.y, p.z, kMaxCoordinate);
        throw InputError(s.source + buf);
      }
}

/// Scene epsilon from the finite vertices (non-finite ones are FinishPolygon's errors).
double SceneEpsilonOf(const Scene& scene) {
  AABB box;
  for (const Surface& s : scene.surfaces)
    for (const Vec3& p : s.polygon)
      if (std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z)) box.Extend(p);
  return std::max(1e-6 * box.Diagonal(), 1e-9);
}

/// FinishPolygon on every surface; drops degenerate faces and repeats of an
/// earlier face (the same vertex cycle), counted in *warnings.
void FinishSurfaces(const std::string& path, double eps, Scene* scene, LoadWarnings* warnings) {
  const size_t read = scene->surfaces.size();
  std::vector<Surface> kept;
  kept.reserve(read);
  std::unordered_multimap<uint64_t, size_t> cycles;  // HashCycle → index in kept
  for (Surface& s : scene->surfaces) {
    PolygonReport r = FinishPolygon(&s, eps);
    warnings->Add("merged {count} duplicate consecutive vertices", s.source, r.merged_duplicates);
    if (r.outcome == PolygonReport::Outcome::kTooFewVertices) {
      warnings->Add("dropped {count} faces with fewer than 3 distinct vertices", s.source);
      continue;
    }
    if (r.outcome == PolygonReport::Outcome::kZeroArea) {
      warnings->Add("dropped {count} zero-area faces", s.source);
      continue;
    }
    const std::vector<std::array<double, 3>> cycle = VertexCycle(s.polygon);
    const uint64_t hash = HashCycle(cycle);
    bool duplicate = false;
    for (auto [it, end] = cycles.equal_range(hash); it != end && !duplicate; ++it)
      duplicate = VertexCycle(kept[it->second].polygon) == cycle;
    if (duplicate) {
      warnings->Add(
          "dropped {count} duplicate faces (the vertices of an earlier face, in its order)",
          s.source);
      continue;
    }
    cycles.emplace(hash, kept.size());
    if (r.flattened)
      warnings->Add("flattened {count} slightly non-planar faces onto their plane", s.source);
    kept.push_back(std::move(s));
  }
  scene->surfaces = std::move(kept);
  if (scene->surfaces.empty()) {
    if (read == 0) throw InputError(path, 0, "no faces in the scene");
    throw InputError(path, 0,
                     "no faces left after dropping " + std::to_string(read) + " degenerate ones");
  }
}

/// The sides of the materials (scene_io.h, "Sides"), then the backs of the two-sided surfaces.
void MakeSides(const std::string& path, const LoadOptions& options, Scene* scene) {
  const bool mgf = Extension(path) == ".mgf";
  for (Material& m : scene->materials) {
    if (!mgf) m.two_sided = false;
    if (options.two_sided && !m.IsEmitter()) m.two_sided = true;
    if (options.one_sided) m.two_sided = false;
  }
  AddBackSides(scene);
}

}  // namespace

Scene LoadScene(const std::string& path, const LoadOptions& options) {
  return LoadScene(path, options, nullptr);
}

Scene LoadScene(const std::string& path, const LoadOptions& options,
                std::vector<std::string>* warning_lines) {
  ValidateLoadOptions(options);
  Scene scene;
  scene.name = Stem(path);
  LoadWarnings warnings;
  ReadByExtension(path, options, &scene, &warnings);
  CheckMaterials(scene, path);
  CheckCoordinates(scene);
  const double eps = SceneEpsilonOf(scene);
  FinishSurfaces(path, eps, &scene, &warnings);
  std::string first_cut;
  if (const size_t cut =
          options.cut_coplanar_covers ? CutCoplanarCovers(&scene, eps, &first_cut) : 0)
    warnings.Add(
        "cut {count} faces around the smaller coplanar faces lying on them (a flush "
        "luminaire on a one-polygon ceiling, a rug on a floor: the smaller face is what "
        "is there)",
        first_cut, int(cut));
  MakeSides(path, options, &scene);

  scene.warnings = warnings.Total();
  std::vector<std::string> lines = warnings.Lines(path);
  if (warning_lines)
    *warning_lines = std::move(lines);
  else
    for (const std::string& line : lines) std::cerr << line << "\n";
  return scene;
}

}  // namespace beamrad
