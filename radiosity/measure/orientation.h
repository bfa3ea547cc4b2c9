// radiosity/measure/orientation.h — light that leaves through the backs of surfaces (#19:
// "wrong orientation is the most common radiosity modelling error").
//
// A one-sided surface's back neither reflects nor absorbs: light reaching it is lost (the
// solve books it as back-face power, apart from light that leaves an open model: solver.h).
// The sides of a two-sided surface (scene.h, "Sides") are fronts both. Before the solve,
// ProbeBackFaces estimates the loss for the diffuse emitters, which carry the most power: from
// stratified points on each emitter, cosine-distributed rays (the directions its power leaves in)
// find the first surface met; a ray that meets a surface from behind carries its share of the
// emitter's power to that surface's back. A floor modelled upside down under a luminaire, or a
// window "sky" panel facing one-sided walls, shows up here with the surfaces' names. Photometric
// luminaires are not probed.
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "scene/scene.h"
#include "transport/solver.h"
#include "visibility/visibility.h"

namespace beamrad {

struct BackFaceShare {
  uint32_t surface = 0;
  double fraction = 0;  ///< of the diffuse emitters' power (luminance), reaching its back
};

struct BackFaceReport {
  double fraction = 0;                  ///< of the diffuse emitters' power, to any back face
  double escaped_fraction = 0;          ///< of it, meeting no surface at all
  std::vector<BackFaceShare> surfaces;  ///< the surfaces hit from behind, largest share first
};

/// About `total_rays` rays, shared among the emitting surfaces by power (at least 16 each);
/// deterministic for a seed.
BackFaceReport ProbeBackFaces(const Scene& scene, const SurfaceIntersector& rays, uint64_t seed,
                              int total_rays = 65536);

/// What the solve booked (solver.h): of the emitted power (luminous-weighted as the statistics'
/// escaped_fraction), the share lost on back faces, the share escaped, and each surface's share
/// of the back-face loss.
BackFaceReport SolvedBackFaces(const Scene& scene, const ProgressiveSolver& solver);

/// Above this share of the emitted power, light reaching back faces is warned about.
constexpr double kBackFaceWarningThreshold = 0.05;

/// The warning for a report above `threshold` (of the emitted power), naming up to three
/// surfaces (a generated back as "name (back)") with their file:line; "" below it. `solved`:
/// the report is the solve's booking (SolvedBackFaces), else the pre-solve probe's.
std::string BackFaceWarning(const Scene& scene, const BackFaceReport& report,
                            double threshold = kBackFaceWarningThreshold, bool solved = false);

/// The statistics JSON object of a report: fraction, escaped_fraction, and the ten largest
/// surfaces' shares as {name, side, source, fraction}.
nlohmann::json BackFaceJson(const Scene& scene, const BackFaceReport& report);

/// Closed-shell consistency (shell_orientation.cpp): one-sided surfaces that share whole edges
/// (vertices equal to 1e-7 of the scene's size) form shells; two neighbours face the same way
/// when they run their shared edge in opposite directions. In each orientable shell of three or
/// more surfaces, the surfaces of the smaller total area that face the other way from the rest
/// are returned (sorted): a box modelled with one face flipped names that face. Surfaces that
/// meet only at T-junctions share no edge and are not compared. *shell_count: the shells seen.
std::vector<uint32_t> FindFlippedSurfaces(const Scene& scene, size_t* shell_count = nullptr);

/// "" for none, else a warning naming up to three with their file:line.
std::string FlippedSurfacesWarning(const Scene& scene, const std::vector<uint32_t>& flipped);

}  // namespace beamrad
