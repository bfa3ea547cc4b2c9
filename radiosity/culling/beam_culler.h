// radiosity/culling/beam_culler.h — occluder beams over a voxel grid (Hasenfratz 1998,
// survey §5.2; ALGORITHMS.md §3).
//
// Before a shot casts any ray, the beam culler picks the best occluders for
// the shooter among the modelling polygons (convex pieces of the unmeshed
// surfaces: whole convex polygons, triangles of concave ones), ranked by the
// solid angle Ω ≈ A|n·u|/d² they subtend from the shooter; builds for each
// the exact umbra beam (beams/umbra.h: the region every segment from the
// shooter crosses the occluder); walks the voxels of a regular grid that the
// beam covers (beams/voxel_grid.h), and marks hidden every receiver vertex
// whose ray origin is strictly inside. A voxel wholly inside the beam marks
// all its vertices without tests; a mailbox makes sure each vertex is tested
// once per beam. Marked vertices get F = 0 with no rays.
//
// Conservative by construction: a vertex is marked only if every segment from
// its ray origin to any point of the shooter crosses an occluder polygon at a
// point farther than the ray shortening from the shooter, which the exact
// rays would also report as blocked. Occluders closer to the shooter's plane
// than 4 ray epsilons are skipped for that reason, and the inside test uses
// the ray epsilon (not the much smaller plane epsilon) as its margin, so
// Embree's float arithmetic cannot disagree on points near the boundary.
//
// Occluder fusion (§3.6): coplanar pieces that touch along edges, T-junctions
// included (a wall cut by a door into the parts beside it and above it, panels,
// tiles), are fused into the largest rectangles inside their union
// (FuseCoplanarOccluders, beams/occluders.h), each an occluder of its own; per
// shot, a chosen occluder that meets another along an edge (a room's corner) is
// extended past it into that one's umbra (ExtendIntoUmbra). Limits: what
// occluders that do not meet along an edge hide only together (a wall and a
// cupboard) is still missed; such receivers simply get rays.
#pragma once

#include <memory>

#include "culling/culling.h"
#include "mesh/mesh.h"
#include "scene/scene.h"

namespace beamrad {

std::unique_ptr<ShotCuller> MakeBeamCuller(const Scene& scene, const Mesh& mesh,
                                           const CullOptions& options);

/// The beams as the first stage of --cull all (pyramid_culler.h). Their payoff model then
/// counts only their marginal decisions: after each shot the next stage settles it with the
/// vertices the beams hid that it would otherwise have cast rays for (SettleShot), so the beams
/// rest where the next stage decides the same receivers itself.
class BeamStage : public ShotCuller {
 public:
  /// Vertices hidden this shot (0 while resting): when 0, Classify need not be asked.
  virtual uint64_t HiddenThisShot() const = 0;
  /// Of those, the ones the solver would have cast rays for (not rejected as facing away).
  virtual uint64_t UsefulThisShot() const = 0;
  /// Settles this shot's payoff with `marginal` saved vertex-shots (after BeginShot; a shot
  /// left unsettled counts none).
  virtual void SettleShot(uint64_t marginal) = 0;
};

std::unique_ptr<BeamStage> MakeBeamStage(const Scene& scene, const Mesh& mesh,
                                         const CullOptions& options);

}  // namespace beamrad
