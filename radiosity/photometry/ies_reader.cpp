// radiosity/photometry/ies_reader.cpp — IES LM-63 photometric files (1986, 1991, 1995,
// 2002, LM-63-2019); photometry.h says what is kept and in which units.
//
// Layout (photometry-notes.md; Radiance's ies2rad reads the same): an
// optional version line (`IESNA:LM-63-1995`, `IESNA:LM-63-2002`, `IESNA91`,
// `IES:LM-63-2019`, any line starting `IESNA` or `IES:LM-63`; without one the
// file is LM-63-1986 and its first lines are free text), keyword lines
// `[KEY] text` (`[LUMINAIRE]`, else `[LUMCAT]`, names the luminaire), then
// `TILT=NONE`, `TILT=INCLUDE` (tilt data follows in this file) or
// `TILT=<file>` (a file beside this one holding the same data). Tilt data:
// lamp-to-luminaire geometry (1, 2 or 3), the number of tilt angles, the
// angles (ascending, within [0, 180]) and as many multiplying factors (≥ 0).
// Then, as numbers separated by blanks, commas or line ends: #lamps,
// lumens/lamp (> 0, or −1 = absolute photometry), candela multiplier (> 0),
// #vertical, #horizontal, photometric type (1 = C, 2 = B, 3 = A),
// units type (1 = feet, 2 = metres; the opening only), width, length, height;
// ballast factor (> 0), the ballast-lamp photometric factor of 1986/1991
// files (> 0; "future use" later, ignored), input watts (≥ 0); the vertical
// angles, the horizontal angles (each strictly ascending), and #horizontal
// sets of #vertical candela values (≥ 0).
//
// Angle ranges: type C vertical within [0, 180], horizontal one of the
// symmetric ranges of photometry.h (a single angle, 0–90, 0–180, 90–270,
// 0–360 or 0 to more than 180); types A and B both within [−90, 90], a range
// starting at 0 mirrored about 0.
//
// Errors (InputError "file:line: what", exit 1): unreadable file; binary data;
// no TILT= line; a missing or malformed TILT file; a missing, non-numeric or
// non-finite number (a truncated file fails at its last line); counts < 1
// (vertical < 2) or a table over 10 million values; an unknown photometric or
// units type; negative candela or factors; angles out of range or not
// ascending; numbers left after the candela table (the counts do not match
// the data).
#include <algorithm>
#include <cctype>
#include <cmath>
#include <string>

#include "photometry/photometry.h"
#include "photometry/photometry_internal.h"
#include "util/error.h"

namespace beamrad {
namespace {

using photometry_internal::Format;
using photometry_internal::NumberStream;

std::string Trim(const std::string& s) {
  size_t b = 0, e = s.size();
  while (b < e && std::isspace(static_cast<unsigned char>(s[b]))) ++b;
  while (e > b && std::isspace(static_cast<unsigned char>(s[e - 1]))) --e;
  return s.substr(b, e - b);
}

bool StartsWith(const std::string& s, const std::string& prefix) {
  return s.size() >= prefix.size() && s.compare(0, prefix.size(), prefix) == 0;
}

std::string Directory(const std::string& path) {
  const size_t slash = path.find_last_of('/');
  return slash == std::string::npos ? std::string() : path.substr(0, slash + 1);
}

void ReadTilt(NumberStream& in, const std::string& file, TiltTable* tilt) {
  tilt->geometry = int(in.NextInt("the tilt's lamp-to-luminaire geometry"));
  if (tilt->geometry < 1 || tilt->geometry > 3)
    throw InputError(
        file, in.Line(),
        "lamp-to-luminaire geometry " + std::to_string(tilt->geometry) + " (must be 1, 2 or 3)");
  const long n = in.NextInt("the number of tilt angles");
  if (n < 1 || n > 100000)
    throw InputError(file, in.Line(), std::to_string(n) + " tilt angles (must be 1 to 100000)");
  for (long i = 0; i < n; ++i) {
    const double a = in.Next("tilt angle " + std::to_string(i + 1) + " of " + std::to_string(n));
    if (a < 0 || a > 180)
      throw InputError(file, in.Line(), "tilt angle " + Format(a) + " outside [0, 180]");
    if (!tilt->angles.empty() && !(a > tilt->angles.back()))
      throw InputError(file, in.Line(),
                       "tilt angles not ascending (" + Format(a) + " after " +
                           Format(tilt->angles.back()) + ")");
    tilt->angles.push_back(a);
  }
  for (long i = 0; i < n; ++i) {
    const double f = in.Next("tilt factor " + std::to_string(i + 1) + " of " + std::to_string(n));
    if (f < 0) throw InputError(file, in.Line(), "negative tilt factor " + Format(f));
    tilt->factors.push_back(f);
  }
}

/// The lines before TILT=: the version line and the keywords.
struct IesKeywords {
  std::string version = "LM-63-1986";
  bool old_format = true;  ///< 1986 and 1991: the ballast-lamp factor is a factor
  std::string name;        ///< [LUMINAIRE], else [LUMCAT]
  size_t tilt_line = 0;    ///< index of the TILT= line
};

IesKeywords ReadKeywords(const std::vector<std::string>& lines, const std::string& path) {
  IesKeywords k;
  size_t i = 0;
  if (!lines.empty()) {
    const std::string first = Trim(lines[0]);
    if (StartsWith(first, "IESNA") || StartsWith(first, "IES:LM-63")) {
      k.version = first;
      k.old_format = first == "IESNA91";
      i = 1;
    }
  }
  std::string luminaire, lumcat;
  size_t tilt_line = lines.size();
  for (; i < lines.size(); ++i) {
    const std::string s = Trim(lines[i]);
    if (StartsWith(s, "TILT=") || StartsWith(s, "TILT =")) {
      tilt_line = i;
      break;
    }
    if (StartsWith(s, "[LUMINAIRE]")) luminaire = Trim(s.substr(11));
    if (StartsWith(s, "[LUMCAT]")) lumcat = Trim(s.substr(8));
  }
  if (tilt_line == lines.size())
    throw InputError(path, int(std::max<size_t>(lines.size(), 1)),
                     "no TILT= line (not an IES LM-63 photometric file?)");
  k.name = !luminaire.empty() ? luminaire : lumcat;
  k.tilt_line = tilt_line;
  return k;
}

/// TILT=NONE, TILT=INCLUDE (the table follows in `in`) or TILT=<file>.
void ReadTiltSpec(const std::vector<std::string>& lines, const std::string& path, size_t tilt_line,
                  NumberStream& in, TiltTable* tilt) {
  const std::string tilt_text = Trim(lines[tilt_line]);
  const std::string tilt_spec = Trim(tilt_text.substr(tilt_text.find('=') + 1));
  if (tilt_spec == "INCLUDE") {
    ReadTilt(in, path, tilt);
  } else if (tilt_spec != "NONE") {
    if (tilt_spec.empty())
      throw InputError(path, int(tilt_line) + 1, "TILT= names no file (NONE, INCLUDE or a file)");
    const std::string tilt_path =
        (!tilt_spec.empty() && tilt_spec[0] == '/') ? tilt_spec : Directory(path) + tilt_spec;
    std::vector<std::string> tilt_lines;
    try {
      tilt_lines = photometry_internal::ReadTextLines(tilt_path, "TILT file");
    } catch (const InputError& e) {
      throw InputError(path, int(tilt_line) + 1, std::string("TILT file: ") + e.what());
    }
    NumberStream tin(tilt_path, tilt_lines, 0);
    ReadTilt(tin, tilt_path, tilt);
  }
}

/// The numbers after the tilt that the table needs.
struct IesCounts {
  long lamps = 0;
  double lumens_per_lamp = 0;
  long nv = 0, nh = 0;
  double w = 0, l = 0, h = 0;  ///< luminous width, length, height, metres
};

/// The first line of numbers: lamps, lumens per lamp, the candela
/// multiplier, the angle counts, the photometric and units types and the
/// luminous dimensions.
IesCounts ReadLampLine(NumberStream& in, const std::string& path, Photometry* p) {
  IesCounts c;
  const long lamps = c.lamps = in.NextInt("the number of lamps");
  if (lamps < 1) throw InputError(path, in.Line(), std::to_string(lamps) + " lamps (must be ≥ 1)");
  const double lumens_per_lamp = c.lumens_per_lamp = in.Next("lumens per lamp");
  if (!(lumens_per_lamp > 0) && lumens_per_lamp != -1)
    throw InputError(path, in.Line(),
                     "lumens per lamp " + Format(lumens_per_lamp) +
                         " (must be > 0, or -1 for absolute photometry)");
  p->multiplier = in.Next("the candela multiplier");
  if (!(p->multiplier > 0))
    throw InputError(path, in.Line(),
                     "candela multiplier " + Format(p->multiplier) + " (must be > 0)");
  const long nv = c.nv = in.NextInt("the number of vertical angles");
  const int nv_line = in.Line();
  const long nh = c.nh = in.NextInt("the number of horizontal angles");
  const int nh_line = in.Line();
  if (nv < 2 || nv > 100000)
    throw InputError(path, nv_line, std::to_string(nv) + " vertical angles (must be 2 to 100000)");
  if (nh < 1 || nh > 100000)
    throw InputError(path, nh_line,
                     std::to_string(nh) + " horizontal angles (must be 1 to 100000)");
  if (nv * nh > 10'000'000)
    throw InputError(
        path, nh_line,
        std::to_string(nv) + " × " + std::to_string(nh) + " candela values (more than 10 million)");
  const long type = in.NextInt("the photometric type");
  if (type != 1 && type != 2 && type != 3)
    throw InputError(path, in.Line(),
                     "unknown photometric type " + std::to_string(type) + " (1 = C, 2 = B, 3 = A)");
  p->type = type == 1 ? PhotometricType::kC : type == 2 ? PhotometricType::kB : PhotometricType::kA;
  const long units = in.NextInt("the units type");
  if (units != 1 && units != 2)
    throw InputError(path, in.Line(),
                     "unknown units type " + std::to_string(units) + " (1 = feet, 2 = metres)");
  const double to_m = units == 1 ? 0.3048 : 1.0;
  c.w = in.Next("the luminous width") * to_m;
  c.l = in.Next("the luminous length") * to_m;
  c.h = in.Next("the luminous height") * to_m;
  return c;
}

/// The second line: ballast factor, ballast-lamp factor (a future-use field
/// since 1995), input watts. Returns the ballast-lamp factor.
double ReadBallastLine(NumberStream& in, const std::string& path, bool old_format, Photometry* p) {
  p->ballast_factor = in.Next("the ballast factor");
  if (!(p->ballast_factor > 0))
    throw InputError(path, in.Line(),
                     "ballast factor " + Format(p->ballast_factor) + " (must be > 0)");
  const double ballast_lamp =
      in.Next(old_format ? "the ballast-lamp photometric factor" : "the future-use field");
  if (old_format && !(ballast_lamp > 0))
    throw InputError(path, in.Line(),
                     "ballast-lamp photometric factor " + Format(ballast_lamp) + " (must be > 0)");
  p->input_watts = in.Next("the input watts");
  if (p->input_watts < 0)
    throw InputError(path, in.Line(), "negative input watts " + Format(p->input_watts));
  return ballast_lamp;
}

/// n ascending angles in [lo, hi], named `what` ("vertical") in the errors.
void ReadAngles(NumberStream& in, const std::string& path, long n, const char* what, double lo,
                double hi, std::vector<double>* out) {
  for (long k = 0; k < n; ++k) {
    const double a =
        in.Next(std::string(what) + " angle " + std::to_string(k + 1) + " of " + std::to_string(n));
    if (a < lo || a > hi)
      throw InputError(path, in.Line(),
                       std::string(what) + " angle " + Format(a) + " outside [" + Format(lo) +
                           ", " + Format(hi) + "]");
    if (!out->empty() && !(a > out->back()))
      throw InputError(path, in.Line(),
                       std::string(what) + " angles not ascending (" + Format(a) + " after " +
                           Format(out->back()) + ")");
    out->push_back(a);
  }
}

/// nv × nh candela values, times `factor`; then nothing may follow.
void ReadCandela(NumberStream& in, const std::string& path, long nv, long nh, double factor,
                 Photometry* p) {
  p->candela.reserve(
      std::min<size_t>(size_t(nv * nh), 1u << 16));  // a lying count fails before it fills
  for (long hh = 0; hh < nh; ++hh)
    for (long vv = 0; vv < nv; ++vv) {
      const double cd =
          in.Next("candela value " + std::to_string(vv + 1) + " of " + std::to_string(nv) +
                  " for horizontal angle " + Format(p->horizontal[size_t(hh)]) + " (" +
                  std::to_string(nv) + " × " + std::to_string(nh) + " expected)");
      if (cd < 0) throw InputError(path, in.Line(), "negative candela value " + Format(cd));
      if (!std::isfinite(cd * factor))
        throw InputError(path, in.Line(),
                         "candela value " + Format(cd) + " × the factors " + Format(factor) +
                             " is not a finite number");
      p->candela.push_back(cd * factor);
    }
  if (!in.AtEnd()) {
    in.Next("trailing data");
    throw InputError(path, in.Line(),
                     "numbers after the candela table: the counts (" + std::to_string(nv) +
                         " vertical × " + std::to_string(nh) +
                         " horizontal) do not match the data");
  }
}

/// Luminous opening (LM-63-2002 §"luminous dimensions").
LuminousOpening Opening(double w, double l, double h) {
  LuminousOpening o;
  if (w == 0 && l == 0 && h == 0) {
    o.shape = LuminousOpening::Shape::kPoint;
  } else if (w >= 0 && l >= 0 && h >= 0) {
    o = {LuminousOpening::Shape::kRectangle, l, w, h};
  } else {
    const double dw = std::fabs(w), dl = std::fabs(l);
    o = {LuminousOpening::Shape::kDisc, dl > 0 ? dl : dw, dw > 0 ? dw : dl, std::fabs(h)};
  }
  return o;
}

}  // namespace

Photometry ReadIes(const std::string& path) {
  const std::vector<std::string> lines =
      photometry_internal::ReadTextLines(path, "IES photometric file");
  Photometry p;
  p.file = path;
  const IesKeywords keywords = ReadKeywords(lines, path);
  p.format = "IES " + keywords.version;
  p.name = keywords.name;
  NumberStream in(path, lines, keywords.tilt_line + 1);
  ReadTiltSpec(lines, path, keywords.tilt_line, in, &p.tilt);
  const IesCounts c = ReadLampLine(in, path, &p);
  const double ballast_lamp = ReadBallastLine(in, path, keywords.old_format, &p);

  const bool type_c = p.type == PhotometricType::kC;
  ReadAngles(in, path, c.nv, "vertical", type_c ? 0 : -90, type_c ? 180 : 90, &p.vertical);
  ReadAngles(in, path, c.nh, "horizontal", type_c ? 0 : -90, type_c ? 360 : 90, &p.horizontal);
  const int horizontal_line = in.Line();
  const double factor =
      p.multiplier * p.ballast_factor * (keywords.old_format ? ballast_lamp : 1.0);
  ReadCandela(in, path, c.nv, c.nh, factor, &p);
  p.lamps = int(c.lamps);
  p.lamp_lumens = c.lumens_per_lamp > 0 ? double(c.lamps) * c.lumens_per_lamp : 0.0;
  p.opening = Opening(c.w, c.l, c.h);
  photometry_internal::ExpandSymmetry(&p, path + ":" + std::to_string(horizontal_line));
  photometry_internal::CheckFlux(p);
  return p;
}

}  // namespace beamrad
