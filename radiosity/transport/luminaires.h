// radiosity/transport/luminaires.h — placing photometric luminaires and their direct light.
//
// Placement file (`beamrad solve --luminaires FILE`, repeatable), one
// statement a line, `#` starts a comment, words separated by blanks; all
// lengths in scene metres (after --scale/--up: the placement is not scaled),
// angles in degrees, paths relative to the placement file's folder:
//
//   luminaire FILE at X Y Z [AIM] [multiplier M]
//   grid FILE NXxNY over X0 Y0 X1 Y1 at Z [AIM] [multiplier M]
//
// AIM is `yaw Y`, `pitch P`, `roll R` (any of them, in any order; photometry.h
// AimByAngles: roll about the luminaire's own axis, pitch tilts its nadir
// towards +X, yaw turns about the scene's +Z) or `target X Y Z` (the nadir
// points there; `roll` may still be given). Without AIM a luminaire hangs
// straight down with its C0 plane along +X. `grid` places NX × NY copies at
// the centres of the cells of the rectangle [X0, X1] × [Y0, Y1] (spacing
// (X1 − X0)/NX, half a spacing from the edges), all at height Z: "a 3 × 4 grid
// at 2.7 m over a 6 m × 8 m room" is `grid downlight.ies 3x4 over 0 0 6 8 at 2.7`.
// `--luminaire 'FILE at X Y Z …'` is one such statement on the command line
// (the leading `luminaire` may be left out; paths relative to the working
// folder). `multiplier` scales the file's candela (≥ 0); the file's own
// multiplier, ballast factor and (TILT=INCLUDE) the tilt factor at the
// luminaire's tilt from straight down apply as well.
//
// Errors: InputError "file:line: what" (exit 1) for an unknown statement,
// a missing or non-numeric value, a target at the luminaire's own position,
// a grid of less than 1 × 1 or more than 100 000 luminaires, and for every
// error of the photometric file itself (named with its own file:line).
//
// Direct light (ALGORITHMS.md §8.4): the luminous opening (photometry.h
// LuminousOpening) is cut into a grid of n cells no side of which is longer
// than κ·r (r = distance from the receiver to the photometric centre; at most
// 64 cells a side), each emitting I(ω_k)/n from its centre y_k:
//   E(x) = Σ_k (I(ω_k) / n) · cosθ_k / r_k² · V(x, y_k)   [lux],
// ω_k the direction from y_k to x in the luminaire frame, θ_k the angle of
// incidence at x, V the shadow ray. Far from the opening (r ≥ size/κ) this
// is the point-source law E = I cosθ / d² exactly; near it the illuminance
// stays finite (r_k ≥ the distance to the opening).
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "beams/math.h"
#include "photometry/photometry.h"
#include "scene/scene.h"

namespace beamrad {

class Visibility;

/// Reads a placement file, appending to *placements. Throws InputError.
void ReadLuminairePlacements(const std::string& path, std::vector<LuminairePlacement>* placements);
/// One statement (a line of a placement file) from the command line; `where`
/// names it in messages ("--luminaire 2"), relative paths stay as given.
void ParseLuminaireStatement(const std::string& statement, const std::string& where,
                             const std::string& base_dir,
                             std::vector<LuminairePlacement>* placements);

/// The photometric files of a set of placements, read once each, and the
/// placed luminaires pointing into them.
class LuminaireSet {
 public:
  LuminaireSet() = default;
  LuminaireSet(const LuminaireSet&) = delete;
  LuminaireSet& operator=(const LuminaireSet&) = delete;
  /// Reads every file (InputError on a bad one) and places the luminaires.
  void Add(const std::vector<LuminairePlacement>& placements);
  /// Places a luminaire of an already-read photometry (tests).
  void Add(const Photometry& photometry, const LuminairePlacement& placement);
  const std::vector<PlacedLuminaire>& Luminaires() const { return placed_; }
  bool Empty() const { return placed_.empty(); }
  double TotalFlux() const;  ///< lumens
  /// Σ of the files' input watts (0 where a file gives none), W.
  double TotalInputWatts() const;

 private:
  std::vector<std::unique_ptr<Photometry>> photometries_;
  std::vector<PlacedLuminaire> placed_;
};

/// Samples (positions, scene metres) of a luminaire's opening for a receiver
/// at distance r, by the rule above; each carries weight 1/n.
void LuminaireSamples(const PlacedLuminaire& luminaire, double r, double kappa,
                      std::vector<Vec3>* samples);

/// The source volume of a luminaire's shot for the cullers (culling.h BeginLuminaireShot): the
/// 8 corners of its opening's box (length × width × height in the luminaire frame, a disc by its
/// bounding box), each half-side at least `pad` metres, so a flat opening or a point luminaire
/// is a thin box around it rather than a degenerate shape. Every sample LuminaireSamples gives,
/// for any receiver, lies strictly inside.
void LuminaireSourceHull(const PlacedLuminaire& luminaire, double pad, std::vector<Vec3>* hull);

/// Direct illuminance in lux at `point` (unit `normal`, front side only) from
/// one luminaire; shadow rays from `ray_origin` to every sample (`rays`
/// counts them). `visibility` may be null: unoccluded.
double LuminaireIlluminance(const PlacedLuminaire& luminaire, const Vec3& point,
                            const Vec3& ray_origin, const Vec3& normal, double kappa,
                            const Visibility* visibility, uint64_t* rays);

}  // namespace beamrad
