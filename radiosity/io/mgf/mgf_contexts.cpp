// radiosity/io/mgf/mgf_contexts.cpp — the MGF reader's named contexts: selecting
// vertices, colours and materials (v, c, m), the colour entities (cxy, cspec,
// cct, cmix) and the material entities (rd, ed, sides; td, rs, ts, ir are
// ignored), and the Scene material of the current MGF material. The contexts'
// rules ("Entities and Contexts") are in mgf_reader.cpp's file comment.
//
// Colour → linear RGB. An MGF colour is a chromaticity only ("Color in this
// system does not include intensity"). (x, y) → XYZ = (x/y, 1, (1−x−y)/y) →
// RGB by the inverse of the RGB→XYZ matrix of Radiance's primaries
// R (0.640, 0.330), G (0.290, 0.600), B (0.150, 0.060) with the equal-energy
// white (1/3, 1/3): Rec. 709 red and blue, a green 0.01 from Rec. 709's, and
// the white of MGF's neutral grey. Its luminance row is (0.265, 0.670, 0.065),
// the weights of beamrad's lux (IlluminanceLux, beams/math.h), so lumens in
// the file are lumens in the output, and MGF's neutral (1/3, 1/3) is
// R = G = B (sRGB's D65 white would tint it pink). Negative channels
// (chromaticities outside the gamut) are set to 0, counted; the result is
// scaled to luminance 1 with beamrad's weights. cspec and cct go through CIE
// 1931 XYZ with the multi-lobe fit of the colour-matching functions by Wyman,
// Sloan & Shirley (JCGT 2(2), 2013), 1 nm steps over 380–780 nm; cmix adds the
// colours' XYZ with Y = the weights ("the mixing coefficients are in effect
// relative luminances").
//
// rd (diffuse reflectance, photometric, at normal incidence) with its colour c:
//   ρ = rd · rgb(c) per channel, clamped to [0, 1] (counted),
// whose luminance is rd unless clamped (a saturated colour with a high rd).
//
// ed (diffuse emittance in lumens/m², "emittance, not exitance": the light the
// surface emits itself, "Other Details") with its colour c. With 179 lm/W, the
// luminous efficacy beamrad's lux uses, the emitted exitance π·Ke must have
// luminance ed / 179 W/m², so
//   Ke = ed / (179 · π) · rgb(c)    [W·sr⁻¹·m⁻² per channel];
// e.g. ed 1000 in neutral grey → Ke = 1.778 in every channel.
#include <algorithm>
#include <cmath>
#include <glm/glm.hpp>
#include <type_traits>

#include "io/mgf/mgf_internal.h"
#include "io/mgf/mgf_reader.h"

namespace beamrad {
namespace mgf_internal {
namespace {

// --- colour science ---------------------------------------------------------------

/// One lobe of Wyman, Sloan & Shirley's piecewise Gaussian fit.
double Lobe(double l, double mu, double sigma_below, double sigma_above) {
  const double t = (l - mu) / (l < mu ? sigma_below : sigma_above);
  return std::exp(-0.5 * t * t);
}

/// CIE 1931 2° colour-matching functions (x̄, ȳ, z̄) at wavelength l (nm).
Vec3 CieColourMatching(double l) {
  return Vec3(1.056 * Lobe(l, 599.8, 37.9, 31.0) + 0.362 * Lobe(l, 442.0, 16.0, 26.7) -
                  0.065 * Lobe(l, 501.1, 20.4, 26.2),
              0.821 * Lobe(l, 568.8, 46.9, 40.5) + 0.286 * Lobe(l, 530.9, 16.3, 31.1),
              1.217 * Lobe(l, 437.0, 11.8, 36.0) + 0.681 * Lobe(l, 459.0, 26.0, 13.8));
}

/// Chromaticity of a spectral power distribution; false if it has no luminance.
template <class Spectrum>
bool ChromaticityOfSpectrum(const Spectrum& power, Chromaticity* out) {
  Vec3 xyz(0.0);
  for (int l = 380; l <= 780; ++l) xyz += power(double(l)) * CieColourMatching(double(l));
  // A signed spectrum (legal in MGF) can integrate to a negative X or Z: such
  // a colour lies outside the spectral locus and would be clipped to the
  // gamut anyway, so clip its tristimulus values first (keeps x, y ≥ 0).
  xyz.x = std::max(xyz.x, 0.0);
  xyz.z = std::max(xyz.z, 0.0);
  const double sum = xyz.x + xyz.y + xyz.z;
  if (!(xyz.y > 0) || !(sum > 0) || !std::isfinite(sum)) return false;
  out->x = xyz.x / sum;
  out->y = xyz.y / sum;
  return true;
}

/// CIE XYZ → linear RGB of Radiance's primaries with the equal-energy white.
const glm::dmat3& XyzToRgb() {
  static const glm::dmat3 matrix = [] {
    const double primaries[3][2] = {{0.640, 0.330}, {0.290, 0.600}, {0.150, 0.060}};
    glm::dmat3 p;  // column i: XYZ of primary i with Y = 1
    for (int i = 0; i < 3; ++i) {
      const double x = primaries[i][0], y = primaries[i][1];
      p[i] = glm::dvec3(x / y, 1.0, (1.0 - x - y) / y);
    }
    const glm::dvec3 white(1.0, 1.0, 1.0);  // x = y = 1/3, Y = 1
    const glm::dvec3 s = glm::inverse(p) * white;
    glm::dmat3 rgb_to_xyz;
    for (int i = 0; i < 3; ++i) rgb_to_xyz[i] = p[i] * s[i];
    return glm::inverse(rgb_to_xyz);
  }();
  return matrix;
}

}  // namespace

// --- contexts -----------------------------------------------------------------

template <class T>
void Reader::Select(Contexts<T>* ctx, const Statement& s, const std::string& kind) {
  ExpectArgs(s, 0, 3, (s.tok[0] + " [id [= [template]]]").c_str());
  if (s.tok.size() == 1) {
    ctx->unnamed = T();
    ctx->current = &ctx->unnamed;
    ctx->current_name.clear();
    return;
  }
  const std::string& id = s.tok[1];
  if (s.tok.size() == 2) {
    auto it = ctx->named.find(id);
    if (it == ctx->named.end())
      Fail("undefined " + kind + " '" + id + "' (define it with '" + s.tok[0] + " " + id + " =')");
    ctx->current = &it->second;
    ctx->current_name = id;
    return;
  }
  if (s.tok[2] != "=")
    Fail("expected '=' after '" + s.tok[0] + " " + id + "', got '" + s.tok[2] + "'");
  T value;
  if (s.tok.size() == 4) {
    auto it = ctx->named.find(s.tok[3]);
    if (it == ctx->named.end()) Fail("undefined " + kind + " template '" + s.tok[3] + "'");
    value = it->second;
  }
  if constexpr (std::is_same_v<T, MgfMaterial>) {
    value.pristine = false;  // named: not the unnamed absorber
    value.engine = -1;       // a new name makes a new Scene material
  }
  T& slot = ctx->named[id];
  slot = value;
  ctx->current = &slot;
  ctx->current_name = id;
}

template void Reader::Select(Contexts<MgfVertex>*, const Statement&, const std::string&);
template void Reader::Select(Contexts<MgfColour>*, const Statement&, const std::string&);
template void Reader::Select(Contexts<MgfMaterial>*, const Statement&, const std::string&);

MgfMaterial& Reader::ChangeMaterial() {
  MgfMaterial& m = *materials_.current;
  m.pristine = false;
  m.engine = -1;
  return m;
}

// --- colours --------------------------------------------------------------------

Chromaticity Reader::CheckedXy(double x, double y) {
  if (!(x >= 0 && y >= 0 && x + y <= 1 + 1e-9)) {
    Reject("chromaticity (" + Num(x) + ", " + Num(y) +
           ") is not a colour (needs x ≥ 0, y ≥ 0, x + y ≤ 1)");
    return {};
  }
  if (y == 0) {
    Warn(
        "read {count} chromaticities with y = 0 (legal in MGF, but without luminance) as "
        "neutral grey (1/3, 1/3)");
    return {};
  }
  return {x, y};
}

void Reader::Colour(const Statement& s) {
  const std::string& key = s.tok[0];
  if (key == "cxy") {
    ExpectArgs(s, 2, 2, "cxy x y");
    colours_.current->xy = CheckedXy(Number(s, 1), Number(s, 2));
  } else if (key == "cspec") {
    ExpectArgs(s, 4, size_t(-1), "cspec l_min l_max v1 v2 ...");
    const double lo = Number(s, 1), hi = Number(s, 2);
    if (!(lo >= 0 && hi > lo)) Fail("cspec needs 0 ≤ l_min < l_max (nm)");
    // mgflib (c_hcolor, "cspec") takes signed samples, scaled by the largest
    // magnitude; only a spectrum whose luminance Y is not positive is illegal.
    // Negative samples (the CIE daylight basis S1, S2 of illums.mgf) are
    // integrated as given, one counted warning; a chromaticity outside the
    // spectral locus is then clipped to the gamut like any other colour.
    std::vector<double> values;
    bool negative = false;
    for (size_t i = 3; i < s.tok.size(); ++i) {
      values.push_back(Number(s, i));
      negative = negative || values.back() < 0;
    }
    if (negative)
      Warn(
          "integrated {count} cspec spectra with negative samples as given (legal in MGF; "
          "the colour is clipped to the RGB gamut)");
    auto power = [&](double l) {
      if (l < lo || l > hi) return 0.0;
      const double f = (l - lo) / (hi - lo) * double(values.size() - 1);
      const size_t i = std::min(size_t(f), values.size() - 2);
      return values[i] + (f - double(i)) * (values[i + 1] - values[i]);
    };
    Chromaticity xy;
    if (!ChromaticityOfSpectrum(power, &xy))
      Fail("cspec spectrum has no positive luminance Y between 380 and 780 nm");
    colours_.current->xy = xy;
  } else if (key == "cct") {
    ExpectArgs(s, 1, 1, "cct temperature");
    const double t = Number(s, 1);
    if (!(t > 0)) return Reject("cct temperature must be positive (kelvin), got " + s.tok[1]);
    auto planck = [t](double l) {
      return 1.0 / (std::pow(l * 1e-3, 5) * std::expm1(1.4388e7 / (l * t)));
    };
    Chromaticity xy;
    if (!ChromaticityOfSpectrum(planck, &xy))
      return Reject("cct temperature " + s.tok[1] + " K emits no visible light");
    colours_.current->xy = xy;
  } else {  // cmix w1 c1 w2 c2 ...
    ExpectArgs(s, 2, size_t(-1), "cmix w1 c1 w2 c2 ...");
    if ((s.tok.size() - 1) % 2 != 0) Fail("cmix takes pairs of weight and colour name");
    Vec3 xyz(0.0);
    for (size_t i = 1; i + 1 < s.tok.size(); i += 2) {
      const double w = Number(s, i);
      if (w < 0) return Reject("cmix weight " + s.tok[i] + " is negative");
      auto it = colours_.named.find(s.tok[i + 1]);
      if (it == colours_.named.end()) Fail("undefined colour '" + s.tok[i + 1] + "'");
      const Chromaticity& c = it->second.xy;
      xyz += w * Vec3(c.x / c.y, 1.0, (1.0 - c.x - c.y) / c.y);
    }
    const double sum = xyz.x + xyz.y + xyz.z;
    if (!(sum > 0)) return Reject("cmix weights are all zero");
    colours_.current->xy = {xyz.x / sum, xyz.y / sum};
  }
}

// --- materials ------------------------------------------------------------------

void Reader::MaterialValue(const Statement& s) {
  const std::string& key = s.tok[0];
  if (key == "rd") {
    ExpectArgs(s, 1, 1, "rd rho_d");
    const double rd = Number(s, 1);
    if (rd < 0 || rd > 1) return Reject("diffuse reflectance rd " + s.tok[1] + " outside [0, 1]");
    MgfMaterial& m = ChangeMaterial();
    m.rd = rd;
    m.rd_colour = colours_.current->xy;
  } else if (key == "ed") {
    ExpectArgs(s, 1, 1, "ed epsilon_d (lm/m^2)");
    const double ed = Number(s, 1);
    if (ed < 0) return Reject("diffuse emittance ed " + s.tok[1] + " is negative");
    // The sun's disc emits about 5e9 lm/m²; far beyond it is junk, and
    // powers, radiosities and their sums would overflow towards inf.
    if (ed > kMaxEmittance)
      return Reject("diffuse emittance ed " + s.tok[1] + " is absurd (more than " +
                    Num(kMaxEmittance) + " lm/m², 200 times the sun's)");
    MgfMaterial& m = ChangeMaterial();
    m.ed = ed;
    m.ed_colour = colours_.current->xy;
  } else if (key == "td") {
    ExpectArgs(s, 1, 1, "td tau_d");
    Number(s, 1);
    Warn("ignored {count} diffuse transmittance (td) entities: surfaces are opaque");
  } else if (key == "rs" || key == "ts") {
    ExpectArgs(s, 2, 2, (key + (key == "rs" ? " rho_s alpha_r" : " tau_s alpha_t")).c_str());
    Number(s, 1);
    Number(s, 2);
    Warn(key == "rs" ? "ignored {count} specular reflectance (rs) entities: beamrad is diffuse-only"
                     : "ignored {count} specular transmittance (ts) entities: surfaces are opaque");
  } else if (key == "ir") {
    ExpectArgs(s, 2, 2, "ir n_real n_imag");
    Number(s, 1);
    Number(s, 2);
    Warn("ignored {count} index of refraction (ir) entities: beamrad is diffuse-only");
  } else {  // sides
    ExpectArgs(s, 1, 1, "sides 1|2");
    if (s.tok[1] != "1" && s.tok[1] != "2")
      return Reject("sides must be 1 or 2, got '" + s.tok[1] + "'");
    // "Surfaces are two-sided unless the sides entity is used to set the number of sides
    // for a material to one" (MGF 2.0, "Other Details"): Material::two_sided (scene.h).
    ChangeMaterial().sides = s.tok[1] == "1" ? 1 : 2;
  }
}

uint32_t Reader::CurrentMaterial() {
  MgfMaterial& m = *materials_.current;
  if (m.pristine) Warn("gave {count} faces the unnamed MGF material (a perfect absorber)");
  if (m.engine >= 0) return uint32_t(m.engine);
  Material mat;
  mat.name = materials_.current_name.empty() ? "(unnamed)" : materials_.current_name;
  bool clipped = false;
  mat.reflectance = Rgb(0.0);
  if (m.rd > 0) {
    mat.reflectance = m.rd * MgfChromaticityToRgb(m.rd_colour.x, m.rd_colour.y, &clipped);
    bool clamped = false;
    for (int c = 0; c < 3; ++c)
      if (mat.reflectance[c] > 1) mat.reflectance[c] = 1, clamped = true;
    if (clamped)
      Warn(
          "clamped the reflectance of {count} materials to 1 in some channel (saturated colour "
          "with a high rd)");
  }
  if (m.ed > 0) {
    bool clipped_ed = false;
    mat.emission = m.ed / (kLumensPerWatt * M_PI) *
                   MgfChromaticityToRgb(m.ed_colour.x, m.ed_colour.y, &clipped_ed);
    clipped = clipped || clipped_ed;
  }
  if (clipped)
    Warn(
        "clipped {count} material colours outside the RGB gamut (negative channels set to 0, "
        "luminance kept)");
  mat.two_sided = m.sides == 2;
  const auto key =
      std::make_tuple(mat.name, mat.reflectance.r, mat.reflectance.g, mat.reflectance.b,
                      mat.emission.r, mat.emission.g, mat.emission.b, mat.two_sided);
  auto it = engine_materials_.find(key);
  if (it == engine_materials_.end()) {
    it = engine_materials_.emplace(key, uint32_t(scene_->materials.size())).first;
    scene_->materials.push_back(mat);
  }
  m.engine = int(it->second);
  return it->second;
}

}  // namespace mgf_internal

Rgb MgfChromaticityToRgb(double x, double y, bool* clipped) {
  const Vec3 xyz(x / y, 1.0, (1.0 - x - y) / y);
  Rgb rgb = RgbFromVec3(mgf_internal::XyzToRgb() * xyz);
  bool clip = false;
  for (int c = 0; c < 3; ++c) {
    if (rgb[c] < -1e-9) clip = true;
    rgb[c] = std::max(rgb[c], 0.0);
  }
  if (clipped) *clipped = clip;
  return rgb / (IlluminanceLux(rgb) / mgf_internal::kLumensPerWatt);
}

}  // namespace beamrad
