// radiosity/scene/polygon.h — cleaning, measuring and triangulating one planar input polygon.
//
// Every reader hands its raw faces (vertices in scene metres, +Z up) to
// FinishPolygon (or FinishSurface, declared in scene.h, which wraps it). The
// decisions, all relative to the caller's scene epsilon ε (metres, SceneEpsilon
// in mesh.h: 1e-6 × scene diagonal, ≥ 1e-9 m):
//   - NaN/inf coordinates                      → InputError naming Surface::source;
//   - consecutive vertices closer than ε (the last one compared with the first)
//     are merged, keeping the first;
//   - fewer than 3 distinct vertices           → dropped (kTooFewVertices);
//   - zero area: the polygon's mean width 2·A/D (A area, D diameter) is ≤ ε,
//     i.e. every vertex lies within about ε of one line → dropped (kZeroArea);
//   - non-planarity: deviation δ = max distance of a vertex to the plane through
//     the vertex centroid with the Newell normal.
//       δ ≤ 1e-3·D + ε              : kept as is (vertices untouched, bit-exact);
//       1e-3·D + ε < δ ≤ 1e-2·D + ε : vertices projected onto that plane, and the
//                                      report says so (the loader counts a
//                                      warning): real models have such faces,
//                                      e.g. the Cornell box's left wall,
//                                      δ = 5 mm over D = 2.84 m;
//       δ > 1e-2·D + ε              : InputError "non-planar polygon (deviation X m)";
//   - self-intersecting outlines (crossing edges, or a triangulated area that
//     differs from the Newell area)       → InputError "self-intersecting polygon".
// D is the largest vertex-to-vertex distance (bounding-box diagonal above 512
// vertices, to stay O(n)).
//
// Triangulation, in the polygon's own 2D frame (u, v, n) with u × v = n:
// strictly convex polygons get a fan from vertex 0; all others (reflex or
// collinear vertices) a CGAL constrained Delaunay triangulation of the outline,
// keeping the faces at odd nesting level (CGAL's polygon_triangulation example).
// Triangles are counter-clockwise seen from the normal side. `convex` is the
// non-strict property (collinear vertices allowed).
//
// CGAL is included only by polygon.cpp.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "beams/math.h"
#include "scene/scene.h"

namespace beamrad {

/// Relative (to the polygon diameter) planarity tolerances, see the header comment.
inline constexpr double kPlanarityKeepTolerance = 1e-3;
inline constexpr double kPlanarityErrorTolerance = 1e-2;

struct PolygonReport {
  enum class Outcome { kKept, kTooFewVertices, kZeroArea };
  Outcome outcome = Outcome::kKept;
  std::string why;            ///< reason when dropped, e.g. "zero-area polygon (width 3e-12 m)"
  int merged_duplicates = 0;  ///< consecutive duplicate vertices removed
  double deviation = 0;       ///< δ before any flattening, metres
  bool flattened = false;     ///< vertices were projected onto the plane
};

/// Cleans surface->polygon in place and fills normal, area, convex and
/// triangles (indices into the cleaned polygon). Throws InputError (message
/// starts with surface->source) for NaN/inf, strongly non-planar and
/// self-intersecting polygons. `scene_epsilon` must be > 0.
PolygonReport FinishPolygon(Surface* surface, double scene_epsilon);

/// Orthonormal frame of a plane: u × v = n, chosen deterministically from n.
void PlaneFrame(const Vec3& normal, Vec3* u, Vec3* v);

/// Size-bounded constrained Delaunay mesh of a planar simple polygon (for the
/// mesher): CGAL::refine_Delaunay_mesh_2 with Delaunay_mesh_size_criteria_2(0.125,
/// max_edge), so every triangle edge is ≤ max_edge and no angle is below about
/// 20.7° except where the outline forces it.
///   polygon   vertices (counter-clockwise seen from `normal`), as in Surface;
///   normal    unit normal of the polygon;
///   points    out: points[i] == polygon[i] bit-exactly for i < polygon.size(),
///             then the Steiner points, lifted back onto the polygon's plane;
///   triangles out: in-domain triangles only, counter-clockwise seen from `normal`.
/// A sliver (mean width 2A/D < max_edge / 16) is not refined (refinement would
/// shrink triangles to its width all along it): its outline edges are split to
/// ≤ max_edge and their constrained triangulation is returned, needles included.
/// Deterministic: the same input gives the same output. Throws
/// std::invalid_argument for max_edge ≤ 0 or non-finite, or a polygon of fewer
/// than 3 vertices, InputError("self-intersecting polygon") for crossing edges,
/// and InputError("meshing needs more than N points") when refinement runs far
/// beyond what the polygon's area and outline call for (a thin part).
void MeshPolygonCDT(const std::vector<Vec3>& polygon, const Vec3& normal, double max_edge,
                    std::vector<Vec3>* points, std::vector<std::array<uint32_t, 3>>* triangles);

/// MeshPolygonCDT with extra constraint segments inside the polygon (the cuts
/// of surface_cuts.h: lines where walls stand on a floor), so that no triangle
/// crosses them. Outline and cuts are first snap-rounded together (CGAL's
/// iterated snap rounding, exact arithmetic) to a grid of pixel 1e-6 × the
/// polygon's diameter: cuts may cross, overlap, touch the outline or lie
/// 1e-15 m apart, and afterwards no vertex is nearer than half a pixel to an
/// edge it is not on, so refinement neither cascades nor builds NaN points.
/// Differences from MeshPolygonCDT: every output point, the polygon's corners
/// included, is a snapped one (moved by at most 0.71 pixel, on the plane), so
/// points[i] == polygon[i] does not hold; if refinement asks for a point far
/// outside the polygon, the unrefined triangulation (edges split to ≤
/// max_edge) is returned instead. Throws InputError if the meshed area
/// differs from the polygon's by more than the snapping can explain.
void MeshPolygonCDTWithCuts(const std::vector<Vec3>& polygon, const Vec3& normal, double max_edge,
                            const std::vector<std::pair<Vec3, Vec3>>& cuts,
                            std::vector<Vec3>* points,
                            std::vector<std::array<uint32_t, 3>>* triangles);

}  // namespace beamrad
