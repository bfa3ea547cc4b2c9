// radiosity/transport/luminaires.cpp — placement statements, the luminaire set and the
// direct light of a luminaire (luminaires.h).
#include "transport/luminaires.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>

#include "photometry/photometry_internal.h"
#include "util/error.h"
#include "visibility/visibility.h"

namespace beamrad {
namespace {

std::string Directory(const std::string& path) {
  const size_t slash = path.find_last_of('/');
  return slash == std::string::npos ? std::string() : path.substr(0, slash + 1);
}

class Words {
 public:
  Words(const std::string& text, const std::string& where) : where_(where) {
    std::istringstream in(text);
    std::string w;
    while (in >> w) words_.push_back(w);
  }
  bool Done() const { return i_ >= words_.size(); }
  std::string Word(const std::string& what) {
    if (Done()) Fail("missing " + what);
    return words_[i_++];
  }
  double Number(const std::string& what) {
    const std::string w = Word(what);
    char* e = nullptr;
    const double x = std::strtod(w.c_str(), &e);
    if (e == w.c_str() || *e != '\0' || !std::isfinite(x))
      Fail("expected " + what + ", found \"" + w + "\"");
    return x;
  }
  void Expect(const std::string& keyword) {
    const std::string w = Word("'" + keyword + "'");
    if (w != keyword) Fail("expected '" + keyword + "', found \"" + w + "\"");
  }
  [[noreturn]] void Fail(const std::string& message) const {
    throw InputError(where_ + ": " + message);
  }

 private:
  std::vector<std::string> words_;
  size_t i_ = 0;
  std::string where_;
};

struct Aim {
  double yaw = 0, pitch = 0, roll = 0, multiplier = 1;
  bool has_target = false, has_angles = false;
  Vec3 target{0.0};
};

Aim ReadOptions(Words* w) {
  Aim aim;
  while (!w->Done()) {
    const std::string key = w->Word("an option");
    if (key == "yaw" || key == "pitch" || key == "roll") {
      const double a = w->Number(key + " in degrees");
      (key == "yaw" ? aim.yaw : key == "pitch" ? aim.pitch : aim.roll) = a;
      if (key != "roll") aim.has_angles = true;
    } else if (key == "target") {
      aim.target.x = w->Number("target x");
      aim.target.y = w->Number("target y");
      aim.target.z = w->Number("target z");
      aim.has_target = true;
    } else if (key == "multiplier") {
      aim.multiplier = w->Number("the multiplier");
      if (!(aim.multiplier >= 0)) w->Fail("negative multiplier");
    } else {
      w->Fail("unknown option \"" + key + "\" (yaw, pitch, roll, target or multiplier)");
    }
  }
  if (aim.has_target && aim.has_angles) w->Fail("give either yaw/pitch or a target, not both");
  return aim;
}

LuminairePlacement Place(const std::string& file, const Vec3& position, const Aim& aim,
                         const std::string& where, Words* w) {
  LuminairePlacement p;
  p.file = file;
  p.position = position;
  p.multiplier = aim.multiplier;
  p.source = where;
  if (aim.has_target) {
    if (!(Length(aim.target - position) > 0)) w->Fail("the target is the luminaire's position");
    p.axes = AimAtTarget(position, aim.target, aim.roll);
  } else {
    p.axes = AimByAngles(aim.yaw, aim.pitch, aim.roll);
  }
  return p;
}

}  // namespace

void ParseLuminaireStatement(const std::string& statement, const std::string& where,
                             const std::string& base_dir,
                             std::vector<LuminairePlacement>* placements) {
  Words w(statement, where);
  if (w.Done()) return;
  std::string kind = w.Word("a statement");
  std::string file;
  if (kind != "luminaire" && kind != "grid") {
    file = kind;  // --luminaire 'FILE at …'
    kind = "luminaire";
  } else {
    file = w.Word("the photometric file");
  }
  if (file.empty() || file[0] != '/') file = base_dir + file;
  if (kind == "luminaire") {
    w.Expect("at");
    Vec3 p;
    p.x = w.Number("x"), p.y = w.Number("y"), p.z = w.Number("z");
    const Aim aim = ReadOptions(&w);
    placements->push_back(Place(file, p, aim, where, &w));
    return;
  }
  const std::string size = w.Word("the grid size NXxNY");
  std::string text = size;
  for (size_t at; (at = text.find("×")) != std::string::npos;) text.replace(at, 2, "x");
  for (char& c : text)
    if (c == 'X') c = 'x';
  long nx = 0, ny = 0;
  char extra = 0;
  if (std::sscanf(text.c_str(), "%ldx%ld%c", &nx, &ny, &extra) != 2 || nx < 1 || ny < 1 ||
      nx * ny > 100000)
    w.Fail("grid size \"" + size + "\" (expected NXxNY, 1 to 100000 luminaires, e.g. 3x4)");
  w.Expect("over");
  const double x0 = w.Number("x0"), y0 = w.Number("y0"), x1 = w.Number("x1"), y1 = w.Number("y1");
  w.Expect("at");
  const double z = w.Number("the grid's height z");
  const Aim aim = ReadOptions(&w);
  for (long j = 0; j < ny; ++j)
    for (long i = 0; i < nx; ++i) {
      const Vec3 p(x0 + (i + 0.5) * (x1 - x0) / nx, y0 + (j + 0.5) * (y1 - y0) / ny, z);
      placements->push_back(Place(file, p, aim, where, &w));
    }
}

void ReadLuminairePlacements(const std::string& path, std::vector<LuminairePlacement>* placements) {
  const std::vector<std::string> lines =
      photometry_internal::ReadTextLines(path, "luminaire placement file");
  for (size_t i = 0; i < lines.size(); ++i) {
    std::string line = lines[i];
    const size_t hash = line.find('#');
    if (hash != std::string::npos) line.resize(hash);
    ParseLuminaireStatement(line, path + ":" + std::to_string(i + 1), Directory(path), placements);
  }
}

void LuminaireSet::Add(const std::vector<LuminairePlacement>& placements) {
  std::map<std::string, const Photometry*> by_file;
  for (const auto& p : photometries_) by_file[p->file] = p.get();
  for (const LuminairePlacement& placement : placements) {
    auto it = by_file.find(placement.file);
    if (it == by_file.end()) {
      if (!std::ifstream(placement.file))
        throw InputError(placement.source + ": cannot open photometric file " + placement.file);
      photometries_.push_back(std::make_unique<Photometry>(ReadPhotometry(placement.file)));
      it = by_file.emplace(placement.file, photometries_.back().get()).first;
    }
    Add(*it->second, placement);
  }
}

void LuminaireSet::Add(const Photometry& photometry, const LuminairePlacement& placement) {
  PlacedLuminaire l;
  l.photometry = &photometry;
  l.position = placement.position;
  l.axes = placement.axes;
  l.source = placement.source;
  l.multiplier = placement.multiplier;
  l.multiplier *= photometry.tilt.Factor(l.TiltDeg());
  if (!std::isfinite(l.Flux()))
    throw InputError(placement.source + ": multiplier " +
                     photometry_internal::Format(l.multiplier) +
                     " makes the luminaire's flux infinite");
  placed_.push_back(l);
}

double LuminaireSet::TotalFlux() const {
  double flux = 0;
  for (const PlacedLuminaire& l : placed_) flux += l.Flux();
  return flux;
}

double LuminaireSet::TotalInputWatts() const {
  double watts = 0;
  for (const PlacedLuminaire& l : placed_) watts += l.photometry->input_watts;
  return watts;
}

void LuminaireSamples(const PlacedLuminaire& lum, double r, double kappa,
                      std::vector<Vec3>* samples) {
  samples->clear();
  const LuminousOpening& o = lum.photometry->opening;
  const auto cells = [&](double side) {
    if (!(side > 0)) return 1;
    const double limit = kappa * r;
    if (!(limit > 0)) return 64;
    return int(std::clamp(std::ceil(side / limit), 1.0, 64.0));
  };
  const int nx = cells(o.length), ny = cells(o.width), nz = cells(o.height);
  const bool disc = o.shape == LuminousOpening::Shape::kDisc;
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        const double u = (i + 0.5) / nx - 0.5, v = (j + 0.5) / ny - 0.5, w = (k + 0.5) / nz - 0.5;
        if (disc && u * u + v * v > 0.25) continue;  // outside the ellipse
        samples->push_back(lum.position +
                           lum.ToWorld(Vec3(u * o.length, v * o.width, w * o.height)));
      }
  if (samples->empty()) samples->push_back(lum.position);
}

void LuminaireSourceHull(const PlacedLuminaire& lum, double pad, std::vector<Vec3>* hull) {
  const LuminousOpening& o = lum.photometry->opening;
  const double hx = std::max(0.5 * o.length, pad), hy = std::max(0.5 * o.width, pad),
               hz = std::max(0.5 * o.height, pad);
  hull->clear();
  // The bottom face counter-clockwise, then the top face the same way round (a list whose
  // Newell normal is not zero, as beams/umbra.h asks of an emitter).
  for (const double z : {-hz, hz})
    for (const auto& [x, y] : {std::pair{-hx, -hy}, {hx, -hy}, {hx, hy}, {-hx, hy}})
      hull->push_back(lum.position + lum.ToWorld(Vec3(x, y, z)));
}

double LuminaireIlluminance(const PlacedLuminaire& lum, const Vec3& point, const Vec3& ray_origin,
                            const Vec3& normal, double kappa, const Visibility* visibility,
                            uint64_t* rays) {
  thread_local std::vector<Vec3> samples;
  LuminaireSamples(lum, Length(point - lum.position), kappa, &samples);
  const double share = 1.0 / double(samples.size());
  double e = 0;
  for (const Vec3& y : samples) {
    const Vec3 d = point - y;
    const double r2 = LengthSquared(d);
    if (!(r2 > 0)) continue;
    const double r = std::sqrt(r2);
    const Vec3 w = d / r;  // from the luminaire to the receiver
    const double cos_receiver = -Dot(normal, w);
    if (!(cos_receiver > 0)) continue;
    const double intensity = lum.Intensity(w);
    if (!(intensity > 0)) continue;
    if (visibility) {
      ++*rays;
      if (visibility->Occluded(ray_origin, y)) continue;
    }
    e += share * intensity * cos_receiver / r2;
  }
  return e;
}

}  // namespace beamrad
