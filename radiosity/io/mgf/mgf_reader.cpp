// radiosity/io/mgf/mgf_reader.cpp — MGF scenes: Greg Ward's Materials and Geometry
// Format, the MGF specification 2.0 (section names below are that
// file's headings).
//
// Reads, per the entity table of "Hierarchical Contexts":
//   v p n          named vertex contexts; normals orient ring and torus and are
//                  otherwise unused (beamrad's surfaces are flat);
//   c cxy cspec cct cmix   named colour contexts (a chromaticity);
//   m rd ed sides  named material contexts; rd and ed take the colour current
//                  at their statement; sides 2 (the default) makes the material's
//                  surfaces two-sided, sides 1 one-sided (Material::two_sided,
//                  scene.h "Sides"; --one-sided overrides);
//   f              polygons, one Surface each, faces with holes by seams;
//   sph cyl cone ring torus prism   tessellated into planar facets;
//   o              object names (hierarchical): Surface::name = "a/b/c";
//   xf             transforms, nested, with arrays (-a) and repeats (-i);
//   i              includes, relative to the including file, with a transform.
// Ignored, one counted warning per kind: rs, ts (specular), td (diffuse
// transmission: surfaces are opaque), ir, unknown entities.
//   ies file [-m f] [xform]   a photometric luminaire (luminaires.h): the file
//                  relative to this one, -m its multiplier (≥ 0), the
//                  transform (arrays give one luminaire per instance) places
//                  the luminaire frame of the MGF IES notes (photometric centre
//                  at the origin, X along 0–180°, Y along 90–270°, Z up) into
//                  the scene: Scene::luminaires. The photometric file is read
//                  when the solve starts; its MGF geometry (GEOM=) is not.
//
// Lengths ("Other Details"): metres, Z up; LoadOptions::scale and ::up apply
// after the file's own transforms, as for the other readers.
//
// Contexts ("Entities and Contexts"): the unnamed vertex is the origin, the
// unnamed colour neutral (1/3, 1/3), the unnamed material a perfect absorber
// (faces that use it unmodified are counted); "x id =" (re)defines from the
// template or the unnamed default, "x id" reselects, a bare "x" restores the
// unnamed default. A face takes its material's values at the face, so a
// later change affects only later faces.
//
// Includes ("Other Details"): "i file [xform]" reads file, relative to the
// including file's folder, under the transform (arrays included); what it
// defines stays defined. Absolute paths are an error (the spec forbids them),
// and so is a file that includes itself, directly or not.
//
// Errors (InputError "file:line: what", plus " (included from file:line, …)"
// inside included files): unreadable file, binary bytes; a wrong number of
// arguments or a non-number; an undefined vertex, colour or material; values
// out of range (rd, ed, cxy, radii, sides, …); an unknown transform option;
// unbalanced xf or o; a missing include, an absolute include, an include cycle;
// a file that expands (arrays, includes, primitives) beyond
// MgfOptions::max_statements executed statements or ::max_surfaces faces.
//
// The other entities are read where their rules are written down:
// mgf_contexts.cpp (colours → linear RGB, rd, ed), mgf_transform.cpp (xf,
// arrays), mgf_faces.cpp (faces with seams, non-planar faces),
// mgf_primitives.cpp (sph, cyl, cone, ring, torus, prism); mgf_internal.h
// declares the Reader they share.
#include "io/mgf/mgf_reader.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "io/mgf/mgf_internal.h"
#include "util/error.h"
#include "util/parse.h"

namespace beamrad {
namespace mgf_internal {
namespace {

std::string Directory(const std::string& path) {
  const size_t slash = path.find_last_of('/');
  return slash == std::string::npos ? std::string() : path.substr(0, slash + 1);
}

std::string Canonical(const std::string& path) {
  std::error_code ec;
  const std::filesystem::path p = std::filesystem::weakly_canonical(path, ec);
  return ec ? path : p.string();
}

}  // namespace

std::string Num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

void Reader::ReadTop(const std::string& path) {
  ReadFile(path, Canonical(path));
}

// --- messages and arguments ---------------------------------------------------

// " (included from a.mgf:3, from b.mgf:9)" for the files under the current one.
std::string Reader::IncludeChain() const {
  std::string chain;
  for (size_t i = files_.size() - 1; i-- > 0;)
    chain += (chain.empty() ? " (included from " : ", from ") + files_[i].path + ":" +
             std::to_string(files_[i].line);
  if (!chain.empty()) chain += ")";
  return chain;
}

void Reader::Fail(const std::string& message) const {
  throw InputError(files_.back().path, files_.back().line, message + IncludeChain());
}

void Reader::Reject(const std::string& message) {
  rejected_.push_back({files_.back().path, files_.back().line, message + IncludeChain()});
}

void Reader::ThrowRejected() const {
  if (rejected_.empty()) return;
  constexpr size_t kListed = 20;
  std::string message = rejected_[0].message;
  for (size_t i = 1; i < rejected_.size() && i < kListed; ++i)
    message += (i == 1 ? "; also " : "; ") + rejected_[i].path + ":" +
               std::to_string(rejected_[i].line) + ": " + rejected_[i].message;
  if (rejected_.size() > kListed)
    message += "; and " + std::to_string(rejected_.size() - kListed) + " more";
  if (rejected_.size() > 1)
    message += " (" + std::to_string(rejected_.size()) + " statements to fix)";
  throw InputError(rejected_[0].path, rejected_[0].line, message);
}

void Reader::ExpectArgs(const Statement& s, size_t lo, size_t hi, const char* usage) const {
  const size_t n = s.tok.size() - 1;
  if (n >= lo && n <= hi) return;
  Fail("'" + s.tok[0] + "' takes " +
       (lo == hi           ? std::to_string(lo)
        : hi == size_t(-1) ? "at least " + std::to_string(lo)
                           : std::to_string(lo) + " to " + std::to_string(hi)) +
       " argument" + (lo == 1 && hi == 1 ? "" : "s") + " (" + usage + "), got " +
       std::to_string(n));
}

double Reader::Number(const Statement& s, size_t i) const {
  double v;
  if (!ParseDecimal(s.tok[i], &v))
    Fail("'" + s.tok[0] + "' argument '" + s.tok[i] + "' is not a finite number");
  return v;
}

const MgfVertex& Reader::Vertex(const std::string& id) const {
  auto it = vertices_.named.find(id);
  if (it == vertices_.named.end()) Fail("undefined vertex '" + id + "'");
  return it->second;
}

// --- files ----------------------------------------------------------------------

std::shared_ptr<const Statements> Reader::Load(const std::string& path,
                                               const std::string& canonical) {
  auto cached = cache_.find(canonical);
  if (cached != cache_.end()) return cached->second;
  std::ifstream in(path, std::ios::binary);
  if (!in) Fail("cannot open MGF file");
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) Fail("error while reading MGF file");
  const std::string text = ss.str();

  auto statements = std::make_shared<Statements>();
  std::string logical;
  int first_line = 0, line = 0;
  size_t pos = 0;
  while (pos < text.size()) {
    // One physical line; ends at \n, \r or \r\n ("Other Details").
    size_t end = pos;
    while (end < text.size() && text[end] != '\n' && text[end] != '\r') ++end;
    std::string physical = text.substr(pos, end - pos);
    pos = end + (end + 1 < text.size() && text[end] == '\r' && text[end + 1] == '\n' ? 2 : 1);
    ++line;
    files_.back().line = line;
    for (unsigned char c : physical) {
      if ((c < 0x20 && c != '\t' && c != '\f' && c != '\v') || c == 0x7f) {
        char buf[96];
        std::snprintf(buf, sizeof buf, "control byte 0x%02x: binary data, not an MGF file", c);
        Fail(buf);
      }
    }
    if (logical.empty()) first_line = line;
    const bool continued = !physical.empty() && physical.back() == '\\';
    if (continued) physical.back() = ' ';
    logical += physical;
    if (continued && pos < text.size()) {
      logical += ' ';
      continue;
    }
    Statement s;
    s.line = first_line;
    std::istringstream words(logical);
    for (std::string w; words >> w;) s.tok.push_back(w);
    logical.clear();
    if (s.tok.empty() || s.tok[0][0] == '#') continue;
    statements->push_back(std::move(s));
  }
  files_.back().line = 0;
  cache_[canonical] = statements;
  return statements;
}

void Reader::ReadFile(const std::string& path, const std::string& canonical) {
  files_.push_back({path, canonical, 0, xf_.size()});
  const std::shared_ptr<const Statements> statements = Load(path, canonical);
  for (size_t k = 0; k < statements->size(); ++k) {
    files_.back().line = (*statements)[k].line;
    if (++executed_ > mgf_.max_statements)
      Fail("the file expands to more than " + std::to_string(mgf_.max_statements) +
           " statements (transform arrays and includes re-read their bodies; "
           "xf -a counts too large?)");
    Execute(*statements, &k);
  }
  if (xf_.size() > files_.back().xf_base) {
    files_.back().line = xf_.back().line;
    Fail("xf not ended in this file (a bare 'xf' ends it; transforms must balance per file)");
  }
  files_.pop_back();
}

void Reader::Include(const Statement& s) {
  ExpectArgs(s, 1, size_t(-1), "i file [transform]");
  const std::string& name = s.tok[1];
  if (name[0] == '/' || (name.size() > 1 && name[1] == ':'))
    Fail("absolute include path '" + name +
         "' (MGF forbids them: include paths are relative to the including file)");
  const std::string path = Directory(files_.back().path) + name;
  if (!std::ifstream(path))
    Fail("cannot open included file '" + name + "' (looked for " + path + ")");
  const std::string canonical = Canonical(path);
  for (size_t i = 0; i < files_.size(); ++i) {
    if (files_[i].canonical != canonical) continue;
    std::string cycle;
    for (size_t j = i; j < files_.size(); ++j) cycle += files_[j].path + " includes ";
    Fail("include cycle: " + cycle + path);
  }
  Xform xform = ParseXform(s, 2);
  do {
    XfFrame frame;
    frame.world = xf_.back().world * xform.Instance();
    frame.mirrored = glm::determinant(frame.world) < 0;
    frame.line = s.line;
    xf_.push_back(frame);
    ReadFile(path, canonical);
    xf_.pop_back();
  } while (xform.Next());
}

void Reader::Luminaire(const Statement& s) {
  ExpectArgs(s, 1, size_t(-1), "ies file [-m f] [transform]");
  const std::string& name = s.tok[1];
  const std::string path = name[0] == '/' ? name : Directory(files_.back().path) + name;
  if (!std::ifstream(path)) Fail("cannot open IES file '" + name + "' (looked for " + path + ")");
  size_t first = 2;
  double multiplier = 1;
  if (s.tok.size() > 2 && s.tok[2] == "-m") {
    if (s.tok.size() < 4) Fail("'ies' option -m needs a multiplier");
    multiplier = Number(s, 3);
    if (!(multiplier >= 0)) Fail("'ies' multiplier " + s.tok[3] + " is negative");
    first = 4;
  }
  Xform xform = ParseXform(s, first);
  do {
    const glm::dmat4 world = xf_.back().world * xform.Instance();
    LuminairePlacement placement;
    placement.file = path;
    placement.multiplier = multiplier;
    placement.source = Where();
    placement.position = ToSceneFrame(options_, Vec3(world * glm::dvec4(0, 0, 0, 1)));
    for (int a = 0; a < 3; ++a) {
      glm::dvec4 e(0, 0, 0, 1);
      e[a] = 1;
      const Vec3 d = ToSceneFrame(options_, Vec3(world * e)) - placement.position;
      if (!(Length(d) > 0)) Fail("'ies' transform collapses the luminaire frame (scale 0)");
      placement.axes[size_t(a)] = Normalize(d);
    }
    scene_->luminaires.push_back(placement);
  } while (xform.Next());
}

void Reader::Object(const Statement& s) {
  ExpectArgs(s, 0, 1, "o [name]");
  if (s.tok.size() == 1) {
    if (objects_.empty()) Fail("'o' ends an object, but none is open");
    objects_.pop_back();
  } else {
    objects_.push_back(s.tok[1]);
  }
  object_name_.clear();
  for (const std::string& o : objects_) object_name_ += (object_name_.empty() ? "" : "/") + o;
}

// --- dispatch -------------------------------------------------------------------

void Reader::Execute(const Statements& statements, size_t* k) {
  const Statement& s = statements[*k];
  const std::string& key = s.tok[0];
  if (key == "v") {
    Select(&vertices_, s, "vertex");
  } else if (key == "p" || key == "n") {
    ExpectArgs(s, 3, 3, key == "p" ? "p x y z" : "n dx dy dz");
    (key == "p" ? vertices_.current->p : vertices_.current->n) = Number3(s, 1);
  } else if (key == "c") {
    Select(&colours_, s, "colour");
  } else if (key == "cxy" || key == "cspec" || key == "cct" || key == "cmix") {
    Colour(s);
  } else if (key == "m") {
    Select(&materials_, s, "material");
  } else if (key == "rd" || key == "ed" || key == "td" || key == "rs" || key == "ts" ||
             key == "ir" || key == "sides") {
    MaterialValue(s);
  } else if (key == "o") {
    Object(s);
  } else if (key == "xf") {
    Transform(statements, k);
  } else if (key == "i") {
    Include(s);
  } else if (key == "ies") {
    Luminaire(s);
  } else if (key == "f") {
    Face(s);
  } else if (key == "sph") {
    ExpectArgs(s, 2, 2, "sph vc radius");
    Sphere(Vertex(s.tok[1]).p, Number(s, 2));
  } else if (key == "cyl") {
    ExpectArgs(s, 3, 3, "cyl v1 radius v2");
    const double r = Number(s, 2);
    Cone(Vertex(s.tok[1]).p, r, Vertex(s.tok[3]).p, r);
  } else if (key == "cone") {
    ExpectArgs(s, 4, 4, "cone v1 rad1 v2 rad2");
    Cone(Vertex(s.tok[1]).p, Number(s, 2), Vertex(s.tok[3]).p, Number(s, 4));
  } else if (key == "ring") {
    ExpectArgs(s, 3, 3, "ring vc rmin rmax");
    Ring(Vertex(s.tok[1]), s.tok[1], Number(s, 2), Number(s, 3));
  } else if (key == "torus") {
    ExpectArgs(s, 3, 3, "torus vc rmin rmax");
    Torus(Vertex(s.tok[1]), s.tok[1], Number(s, 2), Number(s, 3));
  } else if (key == "prism") {
    Prism(s);
  } else {
    Warn("ignored {count} unknown MGF entities");
  }
}

}  // namespace mgf_internal

int MgfCircleSegments(double chord_tolerance) {
  if (!(chord_tolerance > 0 && chord_tolerance < 1))
    throw UsageError("MGF chord tolerance must lie in (0, 1), got " +
                     mgf_internal::Num(chord_tolerance));
  const double n = std::ceil(M_PI / std::acos(1 - chord_tolerance) - 1e-9);
  const int rounded = 4 * int(std::ceil(std::min(n, 4096.0) / 4));
  return std::clamp(rounded, 8, 4096);
}

void ReadMgf(const std::string& path, const LoadOptions& options, Scene* scene,
             LoadWarnings* warnings, const MgfOptions& mgf) {
  mgf_internal::Reader reader(options, mgf, scene, warnings);
  reader.ReadTop(path);
  reader.ThrowRejected();
}

}  // namespace beamrad
