// radiosity/measure/orientation.h — light that leaves through the backs of surfaces (#19:
// "wrong orientation is the most common radiosity modelling error").
//
// Surfaces are one-sided: light reaching a surface's back is neither reflected nor
// absorbed but lost, and the solve books it as escaped (with light that truly leaves an open
// model). ProbeBackFaces tells the two apart for the diffuse emitters, which carry the most
// power: from stratified points on each emitter, cosine-distributed rays (the directions its
// power leaves in) find the first surface met; a ray that meets a surface from behind
// carries its share of the emitter's power to that surface's back. A floor modelled upside
// down under a luminaire, or a window "sky" panel facing one-sided walls, shows up here with
// the surfaces' names. Photometric luminaires are not probed.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "scene/scene.h"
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

/// The warning for a report above `threshold` (of the emitted power), naming up to three
/// surfaces with their file:line; "" below it.
std::string BackFaceWarning(const Scene& scene, const BackFaceReport& report,
                            double threshold = 0.05);

}  // namespace beamrad
