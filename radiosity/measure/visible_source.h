// radiosity/measure/visible_source.h — the exact direct light of a sensor in the penumbra
// (issue #18): Lambert's form factor of the part of an emitting polygon a point sees.
//
// For a sensor point x (unit normal n, shadow rays from o = x + ε·n) and a convex source polygon
// P (plane π, unit normal m): P is clipped to x's front half-space, each occluding piece is
// clipped to the pyramid from x over that part and to the slab between π and the nearer to π of
// the planes parallel to it through x and o, less `plane_gap` at π (pieces within plane_gap of π
// — the source's own ceiling, a wall along its edge — block nothing, as the shortened shadow rays
// find), projected centrally from x onto π, and the projections (convex) are taken away from P
// one by one with exact 2-D convex clipping (CGAL's exact kernel: every side test an exact
// predicate, every vertex the meet of two lines through input points; the only CGAL of this
// library is in visible_source.cpp): what is left is kept as disjoint convex pieces, each piece
// P cut by a shadow S into P ∩ (right of S's edge 0), P ∩ (left of edge 0) ∩ (right of edge 1),
// …, P ∩ S dropped. The result is Lambert's contour integral from x summed over the pieces (the
// integral is additive over edges; the cuts' edges cancel to rounding). The slab keeps the surface
// x lies on out (it is behind o); the form factor is x's, not o's: seen from o, the strip of the
// luminaire that the floor point under the desk of validation/box_rooms.py's furnished room sees
// is 4.3 % smaller than from x (ε = 2.4e-4 m in that 10 × 6 × 3 m room; check_rooms.py's closed
// form with x raised by ε).
#pragma once

#include <cstdint>
#include <vector>

#include "beams/math.h"
#include "culling/candidate_list.h"

namespace beamrad {

/// F from x (normal n; rays from o) to the part of `source` (convex, unit normal source_normal)
/// not hidden by the pieces `ids` of `pieces` (in the order given; callers pass them sorted, so
/// the same set gives the same bits; pieces of `source_surface` are skipped, as the back end skips
/// them; extra pieces whose shadows miss the front change nothing, others the rounding). When no
/// piece hides a part of positive area, the value is PointToPolygonFormFactor(o, n, source) bit for
/// bit (the wholly visible source's value, from o as before; it differs from x's by O(ε /
/// distance)); when the pieces hide all of it, 0. `hidden_any` (may be null) is set to whether some
/// part of positive area was hidden.
double VisibleSourceFormFactor(const Vec3& x, const Vec3& o, const Vec3& n,
                               const std::vector<Vec3>& source, const Vec3& source_normal,
                               uint32_t source_surface, const CandidatePieces& pieces,
                               const std::vector<uint32_t>& ids, double plane_gap,
                               bool* hidden_any = nullptr);

}  // namespace beamrad
