// beams/view_pyramid.h — view pyramids through screen regions, and convex polygons against them.
//
// What. A ViewPyramid is the infinite four-sided cone from an eye through a quadrilateral region of
// the screen: its apex and its four corner rays, counter-clockwise seen from the eye, with the four
// side planes through the apex (inside = Eval > 0). The display pass (Ghazanfarpour & Hasenfratz
// 1998; ALGORITHMS.md §5) positions every candidate convex polygon against it without clipping:
//   kOut     all of P's vertices lie outside one side plane of the pyramid, or all four corner rays
//            lie outside one plane through the eye and an edge of P (the cone from the eye over P
//            is the intersection of those half-spaces), or the eye lies in P's plane (P is seen
//            edge-on and covers no solid angle);
//   kCover   all four corner rays hit P strictly inside (then every ray of the region does: the
//            region's section by P's plane is the convex hull of the four hits, inside convex P);
//   kPartial otherwise.
// The tests for kOut are exact for convex pairs (two cones from the same apex are disjoint iff a
// plane through the apex separates them, and one of these planes does); a polygon touching the
// boundary within `eps` is never called kOut, so nothing that touches the region can be lost.
//
// Depth order without clipping (§5). For a polygon C that covers the region, its section is the
// quadrilateral of the four corner hits; C hides the plane of any other polygon P over the whole
// region iff those four points lie strictly on the eye's side of P's plane (a convex quadrilateral
// is on one side of a plane iff its corners are). InFrontOfPlane tests exactly that.
//
// This header is part of beams/ and knows nothing about radiosity.
#pragma once

#include <array>
#include <vector>

#include "beams/math.h"
#include "beams/shaft.h"

namespace beamrad {

struct ViewPyramid {
  Vec3 apex{0.0};
  std::array<Vec3, 4>
      corner{};  ///< corner ray directions (any length), counter-clockwise from the eye
  std::array<Plane, 4> side{};  ///< side planes through the apex, unit normals, inside = Eval > 0
  bool valid = false;           ///< false for degenerate (zero-area) or non-finite corners
};

/// The pyramid from `apex` through the four corner directions (either winding; the side planes are
/// oriented inwards from the corners' mean direction).
ViewPyramid MakeViewPyramid(const Vec3& apex, const std::array<Vec3, 4>& corner);

enum class PyramidRelation : uint8_t { kOut, kCover, kPartial };

/// Where the corner rays meet a polygon's plane. `t[i]` is the ray parameter of corner i (direction
/// as given), +infinity when the ray is parallel to the plane or meets it behind the apex.
struct CornerHits {
  std::array<Vec3, 4> point{};
  std::array<double, 4> t{};
  bool all_in_front = false;  ///< every corner ray meets the plane at t > 0
};
CornerHits IntersectCorners(const ViewPyramid& pyramid, const Plane& plane);

/// Classifies a convex planar polygon (`piece`, prepared by MakeListPiece, and its `vertices`)
/// against the pyramid; see the file comment. `eps` is a length in scene units (the tolerance of
/// every strict test), `hits` may receive the corner hits on the piece's plane.
PyramidRelation ClassifyAgainstPyramid(const ViewPyramid& pyramid, const ListPiece& piece,
                                       const std::vector<Vec3>& vertices, double eps,
                                       CornerHits* hits = nullptr);

/// True when every point of `section` (a covering polygon's corner hits) lies at least `eps` on the
/// apex's side of `plane`: the covering polygon hides that plane over the whole region.
bool InFrontOfPlane(const CornerHits& section, const Vec3& apex, const Plane& plane, double eps);

/// Nearest hit of the ray apex + t·dir (t > 0) with a convex piece: t, or +infinity when it misses.
/// The inside test uses the piece's edge planes with tolerance `eps` on the inside (a ray through a
/// shared edge hits both neighbours, so none is lost).
double RayHitsPiece(const Vec3& origin, const Vec3& dir, const ListPiece& piece, double eps);

}  // namespace beamrad
