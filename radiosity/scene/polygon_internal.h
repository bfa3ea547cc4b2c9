// radiosity/scene/polygon_internal.h — what the two halves of the polygon code
// share: polygon_finish.cpp (FinishPolygon, no CGAL) and polygon.cpp (all the
// CGAL code). Not a public interface: included only by those two files.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "beams/math.h"

namespace beamrad::polygon_internal {

/// D of polygon.h: the largest vertex-to-vertex distance (the bounding-box
/// diagonal above 512 vertices, to stay O(n)).
double Diameter(const std::vector<Vec3>& poly);

/// Constrained Delaunay triangulation of a closed outline in its own 2D frame
/// (counter-clockwise), keeping the faces at odd nesting level (CGAL's
/// polygon_triangulation example); indices into `outline`, a point repeated
/// later keeping its first index. Throws InputError "<source>: self-intersecting
/// polygon (its edges cross)" for crossing edges.
std::vector<std::array<uint32_t, 3>> TriangulateOutline(const std::vector<Vec2>& outline,
                                                        const std::string& source);

}  // namespace beamrad::polygon_internal
