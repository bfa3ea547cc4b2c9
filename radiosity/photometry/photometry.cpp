// radiosity/photometry/photometry.cpp — intensity lookup, flux, symmetry expansion and
// luminaire aiming (photometry.h). The file readers are ies_reader.cpp and
// eulumdat_reader.cpp; they share ExpandSymmetry (photometry_internal.h).
#include "photometry/photometry.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <set>
#include <sstream>

#include "photometry/photometry_internal.h"
#include "util/error.h"

namespace beamrad {
namespace {

constexpr double kDeg = M_PI / 180.0;

/// Index i with a[i] ≤ x ≤ a[i+1] and the fraction t of x in that interval;
/// false when x lies outside [a.front(), a.back()].
bool Bracket(const std::vector<double>& a, double x, size_t* i, double* t) {
  if (a.size() < 2 || !(x >= a.front() && x <= a.back())) return false;
  size_t hi = size_t(std::upper_bound(a.begin(), a.end(), x) - a.begin());
  if (hi >= a.size()) hi = a.size() - 1;
  if (hi == 0) hi = 1;
  *i = hi - 1;
  const double span = a[hi] - a[hi - 1];
  *t = span > 0 ? (x - a[hi - 1]) / span : 0.0;
  return true;
}

/// ∫_{b0}^{b1} w(b) db and ∫_{b0}^{b1} (b − b0) w(b) db / (b1 − b0) for w = sin (type C's
/// γ) or w = cos (type B's H), radians.
void WeightIntegrals(bool sine, double b0, double b1, double* w0, double* w1) {
  const double db = b1 - b0;
  if (sine) {
    *w0 = std::cos(b0) - std::cos(b1);
    const double moment = (std::sin(b1) - b1 * std::cos(b1)) - (std::sin(b0) - b0 * std::cos(b0));
    *w1 = (moment - b0 * *w0) / db;
  } else {
    *w0 = std::sin(b1) - std::sin(b0);
    const double moment = (std::cos(b1) + b1 * std::sin(b1)) - (std::cos(b0) + b0 * std::sin(b0));
    *w1 = (moment - b0 * *w0) / db;
  }
}

/// The planes' value at angle `a` of a table over `angles` (linear between planes).
double PlaneValue(const std::vector<double>& angles, const std::vector<double>& values, size_t nv,
                  double a, size_t v) {
  size_t i = 0;
  double t = 0;
  if (angles.size() == 1 || !Bracket(angles, a, &i, &t)) {
    // Outside (only through rounding of a mirrored angle): the nearest plane.
    const size_t k = (angles.size() == 1 || a <= angles.front()) ? 0 : angles.size() - 1;
    return values[k * nv + v];
  }
  return (1 - t) * values[i * nv + v] + t * values[(i + 1) * nv + v];
}

}  // namespace

double LuminousOpening::Size() const {
  return std::max({length, width, height});
}

double TiltTable::Factor(double angle_deg) const {
  if (angles.empty()) return 1.0;
  if (angle_deg <= angles.front()) return factors.front();
  if (angle_deg >= angles.back()) return factors.back();
  size_t i = 0;
  double t = 0;
  Bracket(angles, angle_deg, &i, &t);
  return (1 - t) * factors[i] + t * factors[i + 1];
}

double Photometry::IntensityAt(double h, double v) const {
  if (type == PhotometricType::kC) {
    h = std::fmod(h, 360.0);
    if (h < 0) h += 360.0;
  }
  size_t i = 0, j = 0;
  double s = 0, t = 0;
  if (!Bracket(horizontal, h, &i, &s) || !Bracket(vertical, v, &j, &t)) return 0.0;
  const size_t nv = vertical.size();
  const double a = candela[i * nv + j], b = candela[i * nv + j + 1];
  const double c = candela[(i + 1) * nv + j], d = candela[(i + 1) * nv + j + 1];
  return (1 - s) * ((1 - t) * a + t * b) + s * ((1 - t) * c + t * d);
}

double Photometry::Intensity(const Vec3& w) const {
  if (type == PhotometricType::kC) {
    const double gamma = std::acos(std::clamp(-w.z, -1.0, 1.0)) / kDeg;
    const double c = (w.x == 0 && w.y == 0) ? 0.0 : std::atan2(w.y, w.x) / kDeg;
    return IntensityAt(c, gamma);
  }
  // Type A: the type B web turned by Rz(+90°) (photometry.h), so ω in type B's frame is
  // Rz(−90°) ω = (ω_y, −ω_x, ω_z).
  const Vec3 b = type == PhotometricType::kA ? Vec3(w.y, -w.x, w.z) : w;
  const double h = std::asin(std::clamp(b.y, -1.0, 1.0)) / kDeg;
  const double v = (b.x == 0 && b.z == 0) ? 0.0 : std::atan2(b.x, -b.z) / kDeg;
  return IntensityAt(h, v);
}

double Photometry::Flux() const {
  // Σ over cells of ∫∫ bilinear · weight: type C weight sin γ on the vertical axis,
  // types A and B weight cos H on the horizontal axis.
  const size_t nh = horizontal.size(), nv = vertical.size();
  if (nh < 2 || nv < 2) return 0.0;
  const bool type_c = type == PhotometricType::kC;
  double flux = 0;
  for (size_t i = 0; i + 1 < nh; ++i)
    for (size_t j = 0; j + 1 < nv; ++j) {
      const double f00 = candela[i * nv + j], f01 = candela[i * nv + j + 1];
      const double f10 = candela[(i + 1) * nv + j], f11 = candela[(i + 1) * nv + j + 1];
      double a0, a1, b0, b1, g0, g1;  // a: unweighted axis, b: weighted axis; g: mean over a
      if (type_c) {
        a0 = horizontal[i], a1 = horizontal[i + 1], b0 = vertical[j], b1 = vertical[j + 1];
        g0 = 0.5 * (f00 + f10), g1 = 0.5 * (f01 + f11);
      } else {
        a0 = vertical[j], a1 = vertical[j + 1], b0 = horizontal[i], b1 = horizontal[i + 1];
        g0 = 0.5 * (f00 + f01), g1 = 0.5 * (f10 + f11);
      }
      if (!(b1 > b0) || !(a1 > a0)) continue;
      double w0 = 0, w1 = 0;
      WeightIntegrals(type_c, b0 * kDeg, b1 * kDeg, &w0, &w1);
      flux += (a1 - a0) * kDeg * (g0 * (w0 - w1) + g1 * w1);
    }
  return flux;
}

double PlacedLuminaire::TiltDeg() const {
  const Vec3 nadir = -axes[2];
  return std::acos(std::clamp(-nadir.z, -1.0, 1.0)) / kDeg;
}

std::array<Vec3, 3> AimByAngles(double yaw_deg, double pitch_deg, double roll_deg) {
  const auto rz = [](double a, const Vec3& p) {
    return Vec3(std::cos(a) * p.x - std::sin(a) * p.y, std::sin(a) * p.x + std::cos(a) * p.y, p.z);
  };
  const auto ry = [](double a, const Vec3& p) {  // right-handed about +Y
    return Vec3(std::cos(a) * p.x + std::sin(a) * p.z, p.y, -std::sin(a) * p.x + std::cos(a) * p.z);
  };
  std::array<Vec3, 3> axes{Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(0, 0, 1)};
  for (Vec3& a : axes) a = rz(yaw_deg * kDeg, ry(-pitch_deg * kDeg, rz(roll_deg * kDeg, a)));
  return axes;
}

std::array<Vec3, 3> AimAtTarget(const Vec3& position, const Vec3& target, double roll_deg) {
  const Vec3 d = Normalize(target - position);
  const double pitch = std::acos(std::clamp(-d.z, -1.0, 1.0)) / kDeg;
  const double yaw = (d.x == 0 && d.y == 0) ? 0.0 : std::atan2(d.y, d.x) / kDeg;
  return AimByAngles(yaw, pitch, roll_deg);
}

Photometry ReadPhotometry(const std::string& path) {
  const size_t dot = path.find_last_of('.');
  std::string ext = dot == std::string::npos ? std::string() : path.substr(dot + 1);
  for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
  return ext == "ldt" ? ReadEulumdat(path) : ReadIes(path);
}

namespace photometry_internal {

void ExpandSymmetry(Photometry* p, const std::string& where) {
  const size_t nv = p->vertical.size();
  std::vector<double>& h = p->horizontal;
  const std::vector<double> given = h, values = p->candela;
  std::set<double> full;
  std::function<double(double)> fold;  // full-table angle → angle of the given table
  if (p->type == PhotometricType::kC) {
    const double first = given.front(), last = given.back();
    if (given.size() == 1) {
      p->symmetry = "axial";
      full = {0.0, 360.0};
      fold = [first](double) { return first; };
    } else if (first == 0 && last == 90) {
      p->symmetry = "quadrant";
      for (double c : given) full.insert({c, 180 - c, 180 + c, 360 - c});
      fold = [](double c) {
        if (c > 180) c = 360 - c;
        return c > 90 ? 180 - c : c;
      };
    } else if (first == 0 && last == 180) {
      p->symmetry = "bilateral 0-180";
      for (double c : given) full.insert({c, 360 - c});
      fold = [](double c) { return c > 180 ? 360 - c : c; };
    } else if (first == 90 && last == 270) {
      p->symmetry = "bilateral 90-270";
      for (double c : given) full.insert({c, c <= 180 ? 180 - c : 540 - c});
      fold = [](double c) { return c < 90 ? 180 - c : (c > 270 ? 540 - c : c); };
    } else if (first == 0 && last > 180 && last <= 360) {
      p->symmetry = "none";
      full.insert(given.begin(), given.end());
      full.insert(360.0);
      fold = [last](double c) { return c > last ? last : c; };  // 360 handled below
    } else {
      throw InputError(where + ": horizontal angles from " + Format(first) + " to " + Format(last) +
                       " match no type C symmetry (a single angle, 0-90, 0-180, 90-270 or "
                       "0-360)");
    }
    h.assign(full.begin(), full.end());
    std::vector<double> out(h.size() * nv);
    for (size_t i = 0; i < h.size(); ++i)
      for (size_t v = 0; v < nv; ++v) {
        const bool wrap = p->symmetry == "none" && h[i] == 360.0 && given.back() < 360.0;
        out[i * nv + v] = wrap ? values[v] : PlaneValue(given, values, nv, fold(h[i]), v);
      }
    p->candela = std::move(out);
    return;
  }
  // Types A and B: a range starting at 0 is mirrored about 0 (H laterally; V about the
  // horizontal plane through the axis).
  const auto mirror = [](const std::vector<double>& a) {
    if (a.front() != 0) return a;
    std::vector<double> m;
    for (size_t k = a.size(); k-- > 1;) m.push_back(-a[k]);
    m.insert(m.end(), a.begin(), a.end());
    return m;
  };
  const std::vector<double> gv = p->vertical;
  const std::vector<double> fh = mirror(given), fv = mirror(gv);
  p->symmetry =
      std::string(given.front() == 0 ? "lateral" : "none") + (gv.front() == 0 ? ", vertical" : "");
  std::vector<double> out(fh.size() * fv.size());
  for (size_t i = 0; i < fh.size(); ++i) {
    const size_t si =
        size_t(std::lower_bound(given.begin(), given.end(), std::fabs(fh[i])) - given.begin());
    const size_t gi = given.front() == 0 ? si : i;
    for (size_t v = 0; v < fv.size(); ++v) {
      const size_t sv =
          size_t(std::lower_bound(gv.begin(), gv.end(), std::fabs(fv[v])) - gv.begin());
      const size_t gvi = gv.front() == 0 ? sv : v;
      out[i * fv.size() + v] = values[gi * nv + gvi];
    }
  }
  p->horizontal = fh;
  p->vertical = fv;
  p->candela = std::move(out);
}

void CheckFlux(const Photometry& p) {
  const double flux = p.Flux();
  if (!std::isfinite(flux))
    throw InputError(p.file, 0, "the luminous flux of the candela table is not a finite number");
}

std::string Format(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", x);
  return buf;
}

}  // namespace photometry_internal
}  // namespace beamrad

// ----------------------------------------------------------------------------
// Text input shared by the readers.

namespace beamrad::photometry_internal {

std::vector<std::string> ReadTextLines(const std::string& path, const std::string& what) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, 0, "cannot open " + what);
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) throw InputError(path, 0, "error while reading " + what);
  const std::string text = ss.str();
  std::vector<std::string> lines;
  std::string line;
  for (size_t i = 0; i < text.size(); ++i) {
    const unsigned char c = static_cast<unsigned char>(text[i]);
    if (c == '\n' || c == '\r') {
      lines.push_back(line);
      line.clear();
      if (c == '\r' && i + 1 < text.size() && text[i + 1] == '\n') ++i;
      continue;
    }
    // Control bytes other than tab (and a DOS end-of-file ^Z) mean binary data.
    if ((c < 0x20 && c != '\t' && c != 0x1A) || c == 0x7F)
      throw InputError(path, int(lines.size()) + 1,
                       "binary data (control byte " + std::to_string(int(c)) + ") in " + what);
    if (c != 0x1A) line += char(c);
  }
  if (!line.empty()) lines.push_back(line);
  return lines;
}

NumberStream::NumberStream(const std::string& file, const std::vector<std::string>& lines,
                           size_t first_line)
    : file_(file), lines_(lines), line_(first_line) {}

bool NumberStream::NextWord(std::string* word) {
  while (line_ < lines_.size()) {
    const std::string& s = lines_[line_];
    while (pos_ < s.size() && (s[pos_] == ' ' || s[pos_] == '\t' || s[pos_] == ',')) ++pos_;
    if (pos_ < s.size()) {
      const size_t b = pos_;
      while (pos_ < s.size() && s[pos_] != ' ' && s[pos_] != '\t' && s[pos_] != ',') ++pos_;
      *word = s.substr(b, pos_ - b);
      return true;
    }
    if (line_ + 1 >= lines_.size()) return false;  // stay on the last line for messages
    ++line_;
    pos_ = 0;
  }
  return false;
}

bool NumberStream::AtEnd() {
  const size_t line = line_, pos = pos_;
  std::string word;
  const bool any = NextWord(&word);
  if (any) line_ = line, pos_ = pos;
  return !any;
}

double NumberStream::Next(const std::string& what) {
  std::string word;
  if (!NextWord(&word))
    throw InputError(file_, Line(), "file ends where " + what + " should be (truncated file)");
  const char* b = word.c_str();
  char* e = nullptr;
  errno = 0;
  const double x = std::strtod(b, &e);
  if (e == b || *e != '\0')
    throw InputError(file_, Line(), "expected " + what + ", found \"" + word + "\"");
  if (!std::isfinite(x) || errno == ERANGE)
    throw InputError(file_, Line(), what + " \"" + word + "\" is not a finite number");
  return x;
}

long NumberStream::NextInt(const std::string& what) {
  const double x = Next(what);
  if (x != std::floor(x) || std::fabs(x) > 1e9)
    throw InputError(file_, Line(), what + " must be an integer, found " + Format(x));
  return long(x);
}

}  // namespace beamrad::photometry_internal
