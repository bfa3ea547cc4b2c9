// radiosity/photometry/photometry.h — luminaire photometry (IES LM-63, EULUMDAT) and placed
// luminaires.
//
// A Photometry is what a photometric file says about a luminaire, in SI units
// and with every factor applied: the intensity distribution I in candela over
// the photometric angles, the luminous opening in metres, lamp lumens and
// input watts. Readers: ReadIes (ies_reader.cpp; LM-63-1986, -1991, -1995,
// -2002, LM-63-2019) and ReadEulumdat (eulumdat_reader.cpp); ReadPhotometry
// picks one by the file's extension (.ldt → EULUMDAT, anything else → IES).
//
// Photometric systems (ALGORITHMS.md §8.4, photometry-notes.md), in the
// luminaire's own frame (X, Y, Z; the MGF IES notes' frame: X along the
// 0–180° plane, Y along the 90–270° plane, Z up):
//   type C  (IES type 1, every EULUMDAT file): γ = vertical angle from the
//           nadir −Z (0° down, 180° up), C = horizontal angle counter-clockwise
//           seen from above from +X (C 90° = +Y):
//           ω = (sinγ cosC, sinγ sinC, −cosγ).
//   type B  (IES type 2, floodlights): the photometric axis (H = V = 0) is −Z,
//           the planes V = const contain the polar axis +Y and are tilted by V
//           about it towards +X, H is measured inside a plane towards +Y:
//           ω = cosH (cosV·(−Z) + sinV·X) + sinH·Y,  dΩ = cosH dH dV.
//   type A  (IES type 3, automotive): LM-63 puts its polar axis along the
//           luminaire's major axis (length, X) where type B has it along the
//           minor axis (width, Y); CIE 121 / prEN 13032-1 (as IFC's
//           IfcLightDistributionCurveEnum quotes them): the A system is the B
//           system turned 90° counter-clockwise about Z. So with the same
//           roles of the angles (V the plane's tilt about the polar axis, H the
//           angle inside a plane towards the pole) and the same photometric
//           axis −Z, the web is type B's rotated by Rz(+90°) (X → Y, Y → −X):
//           ω = cosH (cosV·(−Z) + sinV·Y) − sinH·X,  dΩ = cosH dH dV;
//           H = asin(−ω_x), V = atan2(ω_y, −ω_z). Angle ranges, symmetry and
//           flux as type B.
// The table is stored with its symmetry expanded (type C: C over [0°, 360°]
// with the last plane = the first; types A and B: H and V over the file's
// range, mirrored about 0 when it starts at 0). I(ω) interpolates bilinearly in the
// two angles (linear in each, as the standards intend); outside the measured
// vertical (or V) range it is 0.
//
// Units and factors: Photometry::candela holds the file's values × the
// candela multiplier × the ballast factor (IES: × ballast-lamp factor of 1986
// files; EULUMDAT: cd/klm × total lamp flux / 1000) — the luminaire as
// installed, before a placement's own multiplier and tilt factor.
// Flux() = ∮ I dΩ in lumens, integrated exactly for the bilinear interpolant.
// lamp_lumens = #lamps × lumens per lamp (0 for absolute photometry, IES
// lumens/lamp = −1, or EULUMDAT negative lamp count). The light output
// ratio is Flux() / (lamp_lumens × multiplier × ballast factor).
//
// Radiometric equivalent (project convention, README "Units"): a luminaire of
// I cd is white light of I / 179 W/sr per RGB channel, so that
// lux = 179 · (0.265 R + 0.670 G + 0.065 B) of the irradiance gives back lux.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "beams/math.h"
#include "util/rgb.h"

namespace beamrad {

/// Lumens per watt of the project's white: I_W = I_cd / kLumensPerWatt per channel.
inline constexpr double kLumensPerWatt = 179.0;

enum class PhotometricType { kC = 1, kB = 2, kA = 3 };

/// The luminous opening, in metres, in the luminaire frame, centred on the
/// photometric centre: `length` along X (the 0–180° plane), `width` along Y
/// (90–270°), `height` along Z. IES: from the width/length/height fields
/// (LM-63-2002 rules: all 0 = point; positive = rectangle, a box when height
/// > 0; a negative width = round: a disc of diameter |width| (an ellipse
/// |width| × |length| when length is negative too), a cylinder when height ≠ 0;
/// the sphere and ellipsoid cases are sampled as that cylinder). EULUMDAT:
/// the luminous-area fields (length, width, or a diameter when the width is 0).
struct LuminousOpening {
  enum class Shape { kPoint, kRectangle, kDisc };
  Shape shape = Shape::kPoint;
  double length = 0, width = 0, height = 0;  ///< metres, ≥ 0
  /// The largest dimension (the "size" of the d ≥ 5 × size far-field rule).
  double Size() const;
};

struct TiltTable {
  int geometry = 0;  ///< LM-63 lamp-to-luminaire geometry 1, 2 or 3 (0: no table)
  std::vector<double> angles, factors;  ///< degrees ascending; multiplying factors ≥ 0
  /// Factor at a tilt angle (degrees), linear, clamped to the table's ends; 1 without a table.
  double Factor(double angle_deg) const;
};

struct Photometry {
  std::string file;    ///< path as given, for messages
  std::string format;  ///< "IES LM-63-2002", "IES LM-63-1986", "EULUMDAT", …
  std::string name;    ///< luminaire description ([LUMINAIRE]/[LUMCAT], EULUMDAT name)
  PhotometricType type = PhotometricType::kC;
  std::vector<double> vertical;  ///< γ (type C) or V (types A, B), degrees, ascending, expanded
  std::vector<double>
      horizontal;  ///< C (type C, [0, 360]) or H (types A, B), degrees, ascending, expanded
  std::vector<double> candela;  ///< [h · vertical.size() + v], cd, factors applied
  int lamps = 1;
  double lamp_lumens = 0;     ///< #lamps × lm/lamp; 0 = absolute photometry
  double multiplier = 1;      ///< the file's candela multiplier (already in candela)
  double ballast_factor = 1;  ///< already in candela
  double input_watts = 0;     ///< 0 when the file gives none
  LuminousOpening opening;
  TiltTable tilt;         ///< TILT=INCLUDE or TILT=<file>; applied per placement
  std::string symmetry;   ///< "none", "axial", "quadrant", "bilateral 0-180", "bilateral 90-270"
  double stated_lor = 0;  ///< EULUMDAT LORL as a fraction (0: not stated)

  /// Bilinear I(horizontal, vertical) in cd, angles in degrees (any value:
  /// type C's C wraps modulo 360).
  double IntensityAt(double horizontal_deg, double vertical_deg) const;
  /// I(ω) for a unit direction in the luminaire frame.
  double Intensity(const Vec3& direction) const;
  /// ∮ I dΩ in lumens: each cell of the bilinear interpolant integrated in closed form.
  double Flux() const;
};

/// Throws InputError "file:line: what" (exit 1) for anything malformed; see the readers.
Photometry ReadIes(const std::string& path);
Photometry ReadEulumdat(const std::string& path);
/// By extension: .ldt/.LDT → ReadEulumdat, otherwise ReadIes.
Photometry ReadPhotometry(const std::string& path);

/// A luminaire placed in the scene: the photometric centre at `position`
/// (scene metres) and the luminaire frame's axes `axes` (columns: where the
/// luminaire's X, Y, Z point in the scene).
struct PlacedLuminaire {
  const Photometry* photometry = nullptr;  ///< not owned (LuminaireSet owns them)
  Vec3 position{0.0};
  std::array<Vec3, 3> axes{Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(0, 0, 1)};
  double multiplier = 1;  ///< the placement's multiplier × the tilt factor
  std::string source;     ///< "file:line" of the placement, for messages and statistics

  Vec3 ToLocal(const Vec3& world_direction) const {
    return Vec3(Dot(world_direction, axes[0]), Dot(world_direction, axes[1]),
                Dot(world_direction, axes[2]));
  }
  Vec3 ToWorld(const Vec3& local) const {
    return local.x * axes[0] + local.y * axes[1] + local.z * axes[2];
  }
  /// Candela towards a world direction (unit), the placement's multiplier applied.
  double Intensity(const Vec3& world_direction) const {
    return multiplier * photometry->Intensity(ToLocal(world_direction));
  }
  double Flux() const { return multiplier * photometry->Flux(); }  ///< lumens
  /// Emitted power per RGB channel, W (white light, kLumensPerWatt).
  Rgb Power() const { return Rgb(Flux() / kLumensPerWatt); }
  /// Tilt of the photometric axis from straight down (−Z of the scene), degrees.
  double TiltDeg() const;
};

/// Axes of a luminaire aimed by yaw, pitch, roll (degrees): roll turns it about
/// its own Z axis first, pitch then tilts its nadir (−Z) towards +X, yaw
/// finally turns it about the scene's +Z: axes = Rz(yaw) · Ry(−pitch) · Rz(roll).
std::array<Vec3, 3> AimByAngles(double yaw_deg, double pitch_deg, double roll_deg);
/// Axes whose nadir −Z points from `position` at `target` (yaw and pitch
/// follow from the direction; roll as above). Requires target ≠ position.
std::array<Vec3, 3> AimAtTarget(const Vec3& position, const Vec3& target, double roll_deg);

}  // namespace beamrad
