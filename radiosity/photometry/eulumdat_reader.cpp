// radiosity/photometry/eulumdat_reader.cpp — EULUMDAT (.ldt) photometric files;
// photometry.h says what is kept and in which units.
//
// Fixed line positions (photometry-notes.md; the DIAL format page):
//   1 company, 2 type indicator Ityp (0–3), 3 symmetry indicator Isym (0–4),
//   4 number of C-planes Mc, 5 their spacing Dc, 6 intensities per plane Ng,
//   7 their spacing Dg, 8 report number, 9 luminaire name, 10 luminaire
//   number, 11 file name, 12 date/user, 13–15 luminaire length (or diameter),
//   width, height (mm), 16–17 luminous-area length (or diameter), width (0 =
//   round), 18–21 luminous-area heights at C0, C90, C180, C270 (mm), 22 DFF
//   (%), 23 LORL (%), 24 conversion factor for the intensities, 25 tilt
//   during measurement, 26 number n of lamp sets, then per set in n-line
//   blocks: number of lamps (negative = absolute photometry), lamp type, total
//   lamp flux (lm), colour temperature, colour rendering, watts; then 10 direct
//   ratios, the Mc C-angles, the Ng γ-angles, and the intensities in cd per
//   1000 lm of the first set's lamp flux, for the planes the symmetry needs
//   (Isym 0: all Mc planes; 1: one; 2: C0–C180, Mc/2 + 1; 3: C90–C270, Mc/2 +
//   1; 4: C0–C90, Mc/4 + 1), Ng values each. Numbers may use a decimal comma.
//
// Candela = value × conversion factor × lamp flux / 1000. The luminous area's
// length lies along the C0–C180 plane (the luminaire's X), its width along
// C90–C270 (Y); its height is the largest of the four heights.
//
// Errors (InputError "file:line: what", exit 1): unreadable file; binary
// data; the file ends before a fixed line or the intensities (truncated);
// a non-numeric field where a number belongs; Ityp or Isym out of range; Mc
// or Ng < 1 (or Mc not divisible as Isym needs, or more than 10 million
// values); n < 1 or > 1000; negative intensities, flux, dimensions or
// factors; C-angles outside [0, 360) or γ-angles outside [0, 180], or not
// ascending; numbers after the intensities.
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <string>

#include "photometry/photometry.h"
#include "photometry/photometry_internal.h"
#include "util/error.h"

namespace beamrad {
namespace {

using photometry_internal::Format;
using photometry_internal::NumberStream;

class Lines {
 public:
  Lines(const std::string& path, std::vector<std::string> lines)
      : path_(path), lines_(std::move(lines)) {}
  /// Line n (1-based), trimmed; throws when the file has fewer lines.
  std::string Text(size_t n, const std::string& what) const {
    if (n > lines_.size())
      throw InputError(
          path_, int(std::max<size_t>(lines_.size(), 1)),
          "file ends before line " + std::to_string(n) + " (" + what + "; truncated file)");
    std::string s = lines_[n - 1];
    size_t b = 0, e = s.size();
    while (b < e && std::isspace(static_cast<unsigned char>(s[b]))) ++b;
    while (e > b && std::isspace(static_cast<unsigned char>(s[e - 1]))) --e;
    return s.substr(b, e - b);
  }
  double Number(size_t n, const std::string& what) const {
    std::string s = Text(n, what);
    for (char& c : s)
      if (c == ',') c = '.';  // decimal comma
    const char* b = s.c_str();
    char* e = nullptr;
    const double x = std::strtod(b, &e);
    if (s.empty() || e == b || *e != '\0' || !std::isfinite(x))
      throw InputError(path_, int(n), "expected " + what + ", found \"" + s + "\"");
    return x;
  }
  long Int(size_t n, const std::string& what) const {
    const double x = Number(n, what);
    if (x != std::floor(x) || std::fabs(x) > 1e9)
      throw InputError(path_, int(n), what + " must be an integer, found " + Format(x));
    return long(x);
  }
  double NonNegative(size_t n, const std::string& what) const {
    const double x = Number(n, what);
    if (x < 0) throw InputError(path_, int(n), "negative " + what + " " + Format(x));
    return x;
  }
  std::vector<std::string>& Raw() { return lines_; }

 private:
  const std::string& path_;
  std::vector<std::string> lines_;
};

/// What the fixed lines declare, as the rest of the file needs it.
struct LdtHeader {
  long isym = 0, mc = 0, ng = 0;
  double conversion = 1, flux = 0;
  double area_length = 0, area_width = 0, area_height = 0;  ///< metres
  size_t direct_ratios = 0;  ///< line of the first of the 10 direct ratios
};

/// Lines 2–7: Ityp, Isym, Mc, Dc, Ng, Dg.
void ReadCounts(const Lines& in, const std::string& path, LdtHeader* h) {
  const long ityp = in.Int(2, "the type indicator Ityp");
  if (ityp < 0 || ityp > 3)
    throw InputError(path, 2, "type indicator Ityp " + std::to_string(ityp) + " (must be 0 to 3)");
  const long isym = h->isym = in.Int(3, "the symmetry indicator Isym");
  if (isym < 0 || isym > 4)
    throw InputError(path, 3,
                     "symmetry indicator Isym " + std::to_string(isym) + " (must be 0 to 4)");
  const long mc = h->mc = in.Int(4, "the number of C-planes Mc");
  if (mc < 1 || mc > 100000)
    throw InputError(path, 4, std::to_string(mc) + " C-planes (must be 1 to 100000)");
  if ((isym == 2 || isym == 3) && mc % 2 != 0)
    throw InputError(
        path, 4,
        std::to_string(mc) + " C-planes: Isym " + std::to_string(isym) + " needs an even number");
  if (isym == 4 && mc % 4 != 0)
    throw InputError(path, 4, std::to_string(mc) + " C-planes: Isym 4 needs a multiple of 4");
  in.Number(5, "the C-plane spacing Dc");
  const long ng = h->ng = in.Int(6, "the number of intensities per plane Ng");
  if (ng < 2 || ng > 100000)
    throw InputError(path, 6, std::to_string(ng) + " intensities per plane (must be 2 to 100000)");
  if (mc * ng > 10'000'000)
    throw InputError(
        path, 6,
        std::to_string(mc) + " × " + std::to_string(ng) + " intensities (more than 10 million)");
  in.Number(7, "the intensity spacing Dg");
}

/// Lines 9 and 16–25: the name, the luminous area, LORL, the conversion factor.
void ReadLuminaire(const Lines& in, const std::string& path, LdtHeader* h, Photometry* p) {
  p->name = in.Text(9, "the luminaire name");
  h->area_length = in.NonNegative(16, "luminous-area length") / 1000.0;
  h->area_width = in.NonNegative(17, "luminous-area width") / 1000.0;
  double area_height = 0;
  for (size_t n = 18; n <= 21; ++n)
    area_height = std::max(area_height, in.NonNegative(n, "luminous-area height") / 1000.0);
  h->area_height = area_height;
  in.NonNegative(22, "downward flux fraction");
  const double lorl = in.NonNegative(23, "light output ratio LORL");
  p->stated_lor = lorl / 100.0;
  const double conversion = h->conversion = in.Number(24, "the intensity conversion factor");
  if (!(conversion > 0))
    throw InputError(path, 24,
                     "intensity conversion factor " + Format(conversion) + " (must be > 0)");
  in.Number(25, "the measurement tilt");
}

/// Line 26 and the lamp-set blocks after it, then the 10 direct ratios.
void ReadLampSets(const Lines& in, const std::string& path, LdtHeader* h, Photometry* p) {
  const long sets = in.Int(26, "the number of lamp sets");
  if (sets < 1 || sets > 1000)
    throw InputError(path, 26, std::to_string(sets) + " lamp sets (must be 1 to 1000)");
  const size_t base = 26;
  const long lamps = in.Int(base + 1, "the number of lamps");
  if (lamps == 0) throw InputError(path, int(base + 1), "0 lamps in the first lamp set");
  const double flux = h->flux = in.NonNegative(base + 2 * size_t(sets) + 1, "total lamp flux");
  if (!(flux > 0)) throw InputError(path, int(base + 2 * sets + 1), "total lamp flux must be > 0");
  p->input_watts = 0;
  for (long s = 0; s < sets; ++s) {
    in.Int(base + 1 + size_t(s), "the number of lamps");
    in.NonNegative(base + 2 * size_t(sets) + 1 + size_t(s), "total lamp flux");
    in.NonNegative(base + 5 * size_t(sets) + 1 + size_t(s), "lamp watts");
  }
  p->input_watts = in.NonNegative(base + 5 * size_t(sets) + 1, "lamp watts");
  p->lamps = int(std::labs(lamps));
  p->lamp_lumens = lamps > 0 ? flux : 0.0;  // negative count: absolute photometry
  h->direct_ratios = base + 6 * size_t(sets) + 1;
  for (size_t k = 0; k < 10; ++k) in.Number(h->direct_ratios + k, "direct ratio");
}

/// `count` ascending angles in [0, max) (or [0, max] where `max_included`),
/// named `what` ("C-angle") in the errors.
std::vector<double> ReadAngles(NumberStream* num, const std::string& path, long count,
                               const std::string& what, double max, bool max_included) {
  std::vector<double> angles;
  for (long k = 0; k < count; ++k) {
    const double a = num->Next(what + " " + std::to_string(k + 1) + " of " + std::to_string(count));
    if (a < 0 || (max_included ? a > max : a >= max))
      throw InputError(
          path, num->Line(),
          what + " " + Format(a) + " outside [0, " + Format(max) + (max_included ? "]" : ")"));
    if (!angles.empty() && !(a > angles.back()))
      throw InputError(
          path, num->Line(),
          what + "s not ascending (" + Format(a) + " after " + Format(angles.back()) + ")");
    angles.push_back(a);
  }
  return angles;
}

/// The C-planes the file gives for Isym (photometry.h: horizontal angles).
std::vector<double> GivenPlanes(const std::string& path, long isym, long mc,
                                const std::vector<double>& c_angles) {
  size_t first = 0, count = size_t(mc);
  if (isym == 1) count = 1;
  if (isym == 2) count = size_t(mc / 2 + 1);
  if (isym == 3) first = size_t(mc / 4), count = size_t(mc / 2 + 1);
  if (isym == 4) count = size_t(mc / 4 + 1);
  if (isym == 3 && mc % 4 != 0)
    throw InputError(path, 4, std::to_string(mc) + " C-planes: Isym 3 needs a multiple of 4");
  std::vector<double> horizontal;
  for (size_t k = 0; k < count; ++k) {
    const size_t index = first + k;
    if (index >= c_angles.size())
      throw InputError(
          path, 4,
          "Isym " + std::to_string(isym) + " needs more C-planes than " + std::to_string(mc));
    horizontal.push_back(isym == 1 ? 0.0 : c_angles[index]);
  }
  return horizontal;
}

/// Ng intensities per given plane, in candela; then nothing may follow.
void ReadIntensities(NumberStream* num, const std::string& path, const LdtHeader& h,
                     Photometry* p) {
  const long isym = h.isym, ng = h.ng;
  const size_t count = p->horizontal.size();
  const double factor = h.conversion * h.flux / 1000.0;
  for (size_t k = 0; k < count; ++k)
    for (long g = 0; g < ng; ++g) {
      const double v =
          num->Next("intensity " + std::to_string(g + 1) + " of " + std::to_string(ng) +
                    " of C-plane " + Format(p->horizontal[k]) + " (" + std::to_string(count) +
                    " planes expected for Isym " + std::to_string(isym) + ")");
      if (v < 0) throw InputError(path, num->Line(), "negative intensity " + Format(v));
      if (!std::isfinite(v * factor))
        throw InputError(path, num->Line(),
                         "intensity " + Format(v) + " × the factors " + Format(factor) +
                             " is not a finite number");
      p->candela.push_back(v * factor);
    }
  if (!num->AtEnd()) {
    num->Next("trailing data");
    throw InputError(path, num->Line(),
                     "numbers after the intensities: Mc " + std::to_string(h.mc) + ", Ng " +
                         std::to_string(ng) + ", Isym " + std::to_string(isym) +
                         " do not match the data");
  }
}

/// Symmetry by Isym, checked against the planes given, then expanded.
void ApplySymmetry(const std::string& path, long isym, int angles_line, Photometry* p) {
  const double lo = p->horizontal.front(), hi = p->horizontal.back();
  const bool ok = (isym == 0 && lo == 0) || isym == 1 || (isym == 2 && lo == 0 && hi == 180) ||
                  (isym == 3 && lo == 90 && hi == 270) || (isym == 4 && lo == 0 && hi == 90);
  if (!ok)
    throw InputError(path, angles_line,
                     "the C-angles do not fit Isym " + std::to_string(isym) + " (planes from " +
                         Format(lo) + " to " + Format(hi) + ")");
  photometry_internal::ExpandSymmetry(p, path + ":" + std::to_string(angles_line));
}

LuminousOpening Opening(const LdtHeader& h) {
  if (h.area_length == 0 && h.area_width == 0) {
    LuminousOpening o{LuminousOpening::Shape::kPoint, 0, 0, h.area_height};
    if (h.area_height > 0) o.shape = LuminousOpening::Shape::kRectangle;
    return o;
  }
  if (h.area_width == 0)
    return {LuminousOpening::Shape::kDisc, h.area_length, h.area_length, h.area_height};
  return {LuminousOpening::Shape::kRectangle, h.area_length, h.area_width, h.area_height};
}

}  // namespace

Photometry ReadEulumdat(const std::string& path) {
  Lines in(path, photometry_internal::ReadTextLines(path, "EULUMDAT photometric file"));
  Photometry p;
  p.file = path;
  p.format = "EULUMDAT";
  p.type = PhotometricType::kC;
  LdtHeader h;
  ReadCounts(in, path, &h);
  ReadLuminaire(in, path, &h, &p);
  ReadLampSets(in, path, &h, &p);

  // Angles and intensities: one number a line, read as a stream of numbers.
  std::vector<std::string>& raw = in.Raw();
  for (size_t k = h.direct_ratios + 9; k < raw.size(); ++k)
    for (char& c : raw[k])
      if (c == ',') c = '.';
  NumberStream num(path, raw, h.direct_ratios + 9);
  const std::vector<double> c_angles = ReadAngles(&num, path, h.mc, "C-angle", 360, false);
  p.vertical = ReadAngles(&num, path, h.ng, "γ-angle", 180, true);
  const int angles_line = num.Line();
  p.horizontal = GivenPlanes(path, h.isym, h.mc, c_angles);
  ReadIntensities(&num, path, h, &p);
  ApplySymmetry(path, h.isym, angles_line, &p);
  p.opening = Opening(h);
  photometry_internal::CheckFlux(p);
  return p;
}

}  // namespace beamrad
