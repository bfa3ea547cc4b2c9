// radiosity/scene/polygon.cpp — everything that uses CGAL: the constrained
// triangulation of a non-convex outline for FinishPolygon (TriangulateOutline,
// polygon_internal.h; the checks around it are in polygon_finish.cpp), and the
// size-bounded meshes MeshPolygonCDT and MeshPolygonCDTWithCuts (polygon.h).
// Errors: InputError (self-intersecting outlines, refinement beyond its
// budget), std::invalid_argument for bad arguments.
//
// This is the only translation unit that includes CGAL (≈ 20 s to compile):
// keep code that needs no CGAL out of it.
#include "scene/polygon.h"

#include <CGAL/Constrained_Delaunay_triangulation_2.h>
#include <CGAL/Delaunay_mesh_face_base_2.h>
#include <CGAL/Delaunay_mesh_size_criteria_2.h>
#include <CGAL/Delaunay_mesh_vertex_base_2.h>
#include <CGAL/Delaunay_mesher_2.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Exact_rational.h>
#include <CGAL/Simple_cartesian.h>
#include <CGAL/Snap_rounding_2.h>
#include <CGAL/Snap_rounding_traits_2.h>
#include <CGAL/Triangulation_face_base_with_info_2.h>
#include <CGAL/Triangulation_vertex_base_with_info_2.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <list>
#include <map>
#include <set>
#include <stdexcept>

#include "scene/polygon_internal.h"
#include "util/error.h"

namespace beamrad {
namespace {

using polygon_internal::Diameter;

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point2 = K::Point_2;
// Crossing constraints throw instead of inserting constructed intersection
// points: a polygon whose outline crosses itself is an input error.
using Itag = CGAL::No_constraint_intersection_requiring_constructions_tag;

constexpr uint32_t kNoIndex = std::numeric_limits<uint32_t>::max();

struct VertexInfo {
  uint32_t index = kNoIndex;  ///< index in the input polygon; kNoIndex for Steiner points
};
struct FaceInfo {
  int nesting_level = -1;
  bool InDomain() const { return nesting_level % 2 == 1; }
};

// Plain CDT for FinishPolygon.
using Vb = CGAL::Triangulation_vertex_base_with_info_2<VertexInfo, K>;
using Fb = CGAL::Constrained_triangulation_face_base_2<
    K, CGAL::Triangulation_face_base_with_info_2<FaceInfo, K>>;
using Cdt =
    CGAL::Constrained_Delaunay_triangulation_2<K, CGAL::Triangulation_data_structure_2<Vb, Fb>,
                                               Itag>;

// Refinable CDT for MeshPolygonCDT.
using MeshVb = CGAL::Triangulation_vertex_base_with_info_2<VertexInfo, K,
                                                           CGAL::Delaunay_mesh_vertex_base_2<K>>;
using MeshFb = CGAL::Delaunay_mesh_face_base_2<
    K, CGAL::Constrained_Delaunay_triangulation_face_base_2<
           K, CGAL::Constrained_triangulation_face_base_2<
                  K, CGAL::Triangulation_face_base_with_info_2<FaceInfo, K>>>>;
using MeshCdt = CGAL::Constrained_Delaunay_triangulation_2<
    K, CGAL::Triangulation_data_structure_2<MeshVb, MeshFb>, Itag>;
using MeshCriteria = CGAL::Delaunay_mesh_size_criteria_2<MeshCdt>;

// Exact rational kernel for the snap rounding of the cuts (it needs exact
// intersection points) and for ill-conditioned circumcentres.
using SrKernel = CGAL::Simple_cartesian<CGAL::Exact_rational>;
using SrTraits = CGAL::Snap_rounding_traits_2<SrKernel>;
using SrPoint = SrKernel::Point_2;
using SrSegment = SrKernel::Segment_2;

// Keeps the refinement of one cut mesh (this thread's) inside a box around
// the polygon: a refinement point outside it, or not finite, throws Failure and
// MeshPolygonCDTWithCuts falls back to the unrefined triangulation.
struct CutMeshGuard {
  struct Failure {};
  double min_x = 0, min_y = 0, max_x = 0, max_y = 0;
  static CutMeshGuard*& Current() {
    thread_local CutMeshGuard* current = nullptr;
    return current;
  }
  struct Scope {
    explicit Scope(CutMeshGuard* g) { Current() = g; }
    ~Scope() { Current() = nullptr; }
  };
  static void Check(const Point2& p) {
    const CutMeshGuard* g = Current();
    if (!(std::isfinite(p.x()) && std::isfinite(p.y()))) throw Failure{};
    if (g && (p.x() < g->min_x || p.x() > g->max_x || p.y() < g->min_y || p.y() > g->max_y))
      throw Failure{};
  }
};

// Epick whose circumcentre is computed exactly (then rounded) for a nearly
// flat triangle. Snapping leaves outline edges with a kink of 180° − ε where a
// cut ends on them; the flat triangle under such a kink is "bad" for Delaunay
// refinement, and the double formula divides by a determinant that cancels to
// 0: a NaN point, on which the exact predicates abort (SIGFPE in GMP).
struct CutKernel : public K {
  struct Construct_circumcenter_2 {
    using result_type = Point2;
    Point2 operator()(const Point2& p, const Point2& q, const Point2& r) const {
      const double qx = q.x() - p.x(), qy = q.y() - p.y(), rx = r.x() - p.x(), ry = r.y() - p.y();
      const double det = qx * ry - qy * rx;
      const double scale = (qx * qx + qy * qy) + (rx * rx + ry * ry);
      Point2 c;
      if (std::fabs(det) > 1e-6 * scale) {
        c = K().construct_circumcenter_2_object()(p, q, r);
      } else {
        const SrPoint e =
            CGAL::circumcenter(SrPoint(p.x(), p.y()), SrPoint(q.x(), q.y()), SrPoint(r.x(), r.y()));
        c = Point2(CGAL::to_double(e.x()), CGAL::to_double(e.y()));
      }
      CutMeshGuard::Check(c);
      return c;
    }
    Point2 operator()(const Point2& p, const Point2& q) const { return CGAL::midpoint(p, q); }
  };
  Construct_circumcenter_2 construct_circumcenter_2_object() const { return {}; }
};

// Refinable CDT for the cuts of MeshPolygonCDTWithCuts; after snap rounding
// its constraints meet only at end points, Exact_predicates_tag is a safety net.
using CutVb =
    CGAL::Triangulation_vertex_base_with_info_2<VertexInfo, CutKernel,
                                                CGAL::Delaunay_mesh_vertex_base_2<CutKernel>>;
using CutFb = CGAL::Delaunay_mesh_face_base_2<
    CutKernel,
    CGAL::Constrained_Delaunay_triangulation_face_base_2<
        CutKernel, CGAL::Constrained_triangulation_face_base_2<
                       CutKernel, CGAL::Triangulation_face_base_with_info_2<FaceInfo, CutKernel>>>>;
using CutCdt = CGAL::Constrained_Delaunay_triangulation_2<
    CutKernel, CGAL::Triangulation_data_structure_2<CutVb, CutFb>, CGAL::Exact_predicates_tag>;
using CutCriteria = CGAL::Delaunay_mesh_size_criteria_2<CutCdt>;

// Nesting levels by flood fill from the infinite face across unconstrained
// edges (CGAL's polygon_triangulation example): odd levels are inside.
template <class Tri>
void MarkDomain(Tri& cdt, typename Tri::Face_handle start, int level,
                std::list<typename Tri::Edge>* border) {
  if (start->info().nesting_level != -1) return;
  std::list<typename Tri::Face_handle> queue{start};
  while (!queue.empty()) {
    typename Tri::Face_handle fh = queue.front();
    queue.pop_front();
    if (fh->info().nesting_level != -1) continue;
    fh->info().nesting_level = level;
    for (int i = 0; i < 3; ++i) {
      typename Tri::Face_handle nb = fh->neighbor(i);
      if (nb->info().nesting_level != -1) continue;
      if (cdt.is_constrained(typename Tri::Edge(fh, i)))
        border->push_back(typename Tri::Edge(fh, i));
      else
        queue.push_back(nb);
    }
  }
}

template <class Tri>
void MarkDomains(Tri& cdt) {
  for (auto f = cdt.all_faces_begin(); f != cdt.all_faces_end(); ++f) f->info().nesting_level = -1;
  std::list<typename Tri::Edge> border;
  MarkDomain(cdt, cdt.infinite_face(), 0, &border);
  while (!border.empty()) {
    typename Tri::Edge e = border.front();
    border.pop_front();
    typename Tri::Face_handle nb = e.first->neighbor(e.second);
    if (nb->info().nesting_level == -1)
      MarkDomain(cdt, nb, e.first->info().nesting_level + 1, &border);
  }
}

/// Inserts the outline of `pts` as constraints; returns the vertex handle of each point.
template <class Tri>
std::vector<typename Tri::Vertex_handle> InsertOutline(Tri* cdt, const std::vector<Point2>& pts,
                                                       const std::string& source) {
  std::vector<typename Tri::Vertex_handle> vh(pts.size());
  for (size_t i = 0; i < pts.size(); ++i) {
    vh[i] = cdt->insert(pts[i]);
    // A point repeated later in the outline keeps its first index.
    if (vh[i]->info().index == kNoIndex) vh[i]->info().index = uint32_t(i);
  }
  try {
    for (size_t i = 0; i < pts.size(); ++i) {
      const auto& a = vh[i];
      const auto& b = vh[(i + 1) % pts.size()];
      if (a != b) cdt->insert_constraint(a, b);
    }
  } catch (const typename Tri::Intersection_of_constraints_exception&) {
    throw InputError(source + ": self-intersecting polygon (its edges cross)");
  }
  return vh;
}

// Mean width 2A/D below max_edge / kSliverWidthFraction: Delaunay refinement
// would shrink its triangles to the width all along it (D / width of them: a
// 2 m face 1e-5 m wide took hours), so a sliver's outline edges are split to
// ≤ max_edge instead and its constrained triangulation is used unrefined.
constexpr double kSliverWidthFraction = 16;

bool IsSliver(const std::vector<Vec3>& polygon, double max_edge) {
  const double diameter = Diameter(polygon);
  return diameter > 0 && 2 * PolygonArea(polygon) / diameter < max_edge / kSliverWidthFraction;
}

/// Constrains a→b, split into pieces of at most max_edge when `split`.
template <class Tri>
void InsertSplitConstraint(Tri* cdt, typename Tri::Vertex_handle a, typename Tri::Vertex_handle b,
                           bool split, double max_edge) {
  if (a == b) return;
  if (split) {
    const Point2 pa = a->point(), pb = b->point();
    const double length = std::hypot(pb.x() - pa.x(), pb.y() - pa.y());
    const int pieces = std::max(1, int(std::ceil(length / max_edge)));
    for (int k = 1; k < pieces; ++k) {
      const double t = double(k) / pieces;
      const auto v =
          cdt->insert(Point2(pa.x() + t * (pb.x() - pa.x()), pa.y() + t * (pb.y() - pa.y())));
      if (v != a) cdt->insert_constraint(a, v);
      a = v;
    }
  }
  if (a != b) cdt->insert_constraint(a, b);
}

// Delaunay refinement with a budget: a thin part of a polygon (a wedge where a
// cut meets an edge at a grazing angle, a face that nearly folds onto itself)
// makes refinement shrink triangles to its width all along it; beyond
// max_vertices it throws RefinementBudgetExceeded and the caller keeps the
// unrefined constrained triangulation instead of meshing for an hour. Same
// result as refine_Delaunay_mesh_2 otherwise.
struct RefinementBudgetExceeded {};
template <class Tri, class Criteria>
void RefineWithBudget(Tri* cdt, const Criteria& criteria, size_t max_vertices) {
  CGAL::Delaunay_mesher_2<Tri, Criteria> mesher(*cdt, criteria);
  mesher.init(true);  // our in-domain marks
  while (!mesher.is_refinement_done()) {
    mesher.step_by_step_refine_mesh();
    if (cdt->number_of_vertices() > max_vertices) throw RefinementBudgetExceeded{};
  }
}

/// Generous bound on the points a refinement of `polygon` needs: 64 times the
/// triangles of side max_edge that tile it and its outline, plus the cut ends.
size_t RefinementBudget(const std::vector<Vec3>& polygon, double max_edge, size_t cuts) {
  double perimeter = 0;
  for (size_t i = 0; i < polygon.size(); ++i)
    perimeter += Length(polygon[(i + 1) % polygon.size()] - polygon[i]);
  const double expected = 4 * PolygonArea(polygon) / (max_edge * max_edge) + perimeter / max_edge +
                          double(polygon.size()) + 4.0 * double(cuts);
  return size_t(std::min(64 * expected + 10000, 1e9));
}

}  // namespace

namespace polygon_internal {

std::vector<std::array<uint32_t, 3>> TriangulateOutline(const std::vector<Vec2>& outline,
                                                        const std::string& source) {
  std::vector<Point2> pts(outline.size());
  for (size_t i = 0; i < outline.size(); ++i) pts[i] = Point2(outline[i].x, outline[i].y);
  Cdt cdt;
  InsertOutline(&cdt, pts, source);
  MarkDomains(cdt);
  std::vector<std::array<uint32_t, 3>> triangles;
  for (auto f = cdt.finite_faces_begin(); f != cdt.finite_faces_end(); ++f) {
    if (!f->info().InDomain()) continue;
    triangles.push_back(
        {f->vertex(0)->info().index, f->vertex(1)->info().index, f->vertex(2)->info().index});
  }
  return triangles;
}

}  // namespace polygon_internal

void MeshPolygonCDT(const std::vector<Vec3>& polygon, const Vec3& normal, double max_edge,
                    std::vector<Vec3>* points, std::vector<std::array<uint32_t, 3>>* triangles) {
  if (!(max_edge > 0) || !std::isfinite(max_edge))
    throw std::invalid_argument("MeshPolygonCDT: max_edge must be positive and finite");
  if (polygon.size() < 3) throw std::invalid_argument("MeshPolygonCDT: fewer than 3 vertices");
  Vec3 u, v;
  PlaneFrame(normal, &u, &v);
  const Vec3 origin = polygon[0];
  std::vector<Point2> pts(polygon.size());
  for (size_t i = 0; i < polygon.size(); ++i)
    pts[i] = Point2(Dot(polygon[i] - origin, u), Dot(polygon[i] - origin, v));

  // The outline as constraints: for refinement (split: false), or, for a sliver or a
  // polygon whose refinement ran over its budget, split to ≤ max_edge and left unrefined.
  const auto build = [&](MeshCdt* cdt, bool split) {
    if (!split) {
      InsertOutline(cdt, pts, "MeshPolygonCDT");
    } else {
      std::vector<MeshCdt::Vertex_handle> vh(pts.size());
      for (size_t i = 0; i < pts.size(); ++i) {
        vh[i] = cdt->insert(pts[i]);
        if (vh[i]->info().index == kNoIndex) vh[i]->info().index = uint32_t(i);
      }
      try {
        for (size_t i = 0; i < pts.size(); ++i)
          InsertSplitConstraint(cdt, vh[i], vh[(i + 1) % pts.size()], true, max_edge);
      } catch (const MeshCdt::Intersection_of_constraints_exception&) {
        throw InputError("MeshPolygonCDT: self-intersecting polygon (its edges cross)");
      }
    }
    MarkDomains(*cdt);
    for (auto f = cdt->all_faces_begin(); f != cdt->all_faces_end(); ++f)
      f->set_in_domain(!cdt->is_infinite(f) && f->info().InDomain());
  };
  MeshCdt cdt;
  const bool sliver = IsSliver(polygon, max_edge);
  build(&cdt, sliver);
  if (!sliver) {
    try {
      RefineWithBudget(&cdt, MeshCriteria(0.125, max_edge), RefinementBudget(polygon, max_edge, 0));
    } catch (const RefinementBudgetExceeded&) {
      cdt.clear();
      build(&cdt, true);
    }
  }

  points->assign(polygon.begin(), polygon.end());
  triangles->clear();
  // Steiner points get indices after the polygon's, in the triangulation's
  // (deterministic) vertex order.
  for (auto vit = cdt.finite_vertices_begin(); vit != cdt.finite_vertices_end(); ++vit) {
    if (vit->info().index != kNoIndex) continue;
    vit->info().index = uint32_t(points->size());
    const Point2& p = vit->point();
    points->push_back(origin + p.x() * u + p.y() * v);
  }
  for (auto f = cdt.finite_faces_begin(); f != cdt.finite_faces_end(); ++f) {
    if (!f->is_in_domain()) continue;
    triangles->push_back(
        {f->vertex(0)->info().index, f->vertex(1)->info().index, f->vertex(2)->info().index});
  }
}

namespace {

struct AABB2 {
  double min_x, min_y, max_x, max_y;
  double Diagonal() const { return std::hypot(max_x - min_x, max_y - min_y); }
};

AABB2 BoundingBox2(const std::vector<Point2>& pts) {
  AABB2 b{pts[0].x(), pts[0].y(), pts[0].x(), pts[0].y()};
  for (const Point2& p : pts) {
    b.min_x = std::min(b.min_x, p.x());
    b.min_y = std::min(b.min_y, p.y());
    b.max_x = std::max(b.max_x, p.x());
    b.max_y = std::max(b.max_y, p.y());
  }
  return b;
}

// Constrains the snapped outline and cuts (grid coordinates, pixel `pixel`),
// each split into pieces ≤ max_edge when `split`, and marks the faces inside
// the outline. The marking is topological, like MarkDomains, but only outline
// edges flip inside/outside (cuts lie inside the domain): a centroid test in
// doubles misjudged the flat triangles next to a snapped outline kink, and
// refinement of such an outside sliver ran away.
template <class GridSegments>
void BuildCutCdt(const GridSegments& outline, const GridSegments& cuts, double pixel, bool split,
                 double max_edge, CutCdt* cdt) {
  using GridPoint = typename GridSegments::value_type::first_type;
  std::map<GridPoint, CutCdt::Vertex_handle> handle;
  auto vertex = [&](const GridPoint& g) {
    auto it = handle.find(g);
    if (it != handle.end()) return it->second;
    const Point2 p((double(g.first) + 0.5) * pixel, (double(g.second) + 0.5) * pixel);
    return handle.emplace(g, cdt->insert(p)).first->second;
  };
  // Pieces of the outline, as vertex pairs (the split points are new vertices).
  std::set<std::pair<CutCdt::Vertex_handle, CutCdt::Vertex_handle>> outline_pieces;
  auto constrain = [&](const GridPoint& ga, const GridPoint& gb, bool is_outline) {
    CutCdt::Vertex_handle a = vertex(ga);
    const CutCdt::Vertex_handle b = vertex(gb);
    const Point2 pa = a->point(), pb = b->point();
    const double length = std::hypot(pb.x() - pa.x(), pb.y() - pa.y());
    const int pieces = split ? std::max(1, int(std::ceil(length / max_edge))) : 1;
    for (int k = 1; k <= pieces; ++k) {
      const double t = double(k) / pieces;
      const CutCdt::Vertex_handle next =
          k == pieces
              ? b
              : cdt->insert(Point2(pa.x() + t * (pb.x() - pa.x()), pa.y() + t * (pb.y() - pa.y())));
      if (next != a) {
        cdt->insert_constraint(a, next);
        if (is_outline) outline_pieces.insert(std::minmax(a, next));
      }
      a = next;
    }
  };
  for (const auto& [a, b] : outline) constrain(a, b, true);
  for (const auto& [a, b] : cuts) constrain(a, b, false);

  // Flood fill from the infinite face; crossing an outline piece flips the
  // level. (Were a piece split by a vertex lying exactly on it, the fill
  // would leak; MeshPolygonCDTWithCuts checks the meshed area for that.)
  auto is_outline_edge = [&](CutCdt::Face_handle f, int i) {
    if (!cdt->is_constrained(CutCdt::Edge(f, i))) return false;
    const auto va = f->vertex(CutCdt::cw(i)), vb = f->vertex(CutCdt::ccw(i));
    return outline_pieces.count(std::minmax(va, vb)) > 0;
  };
  for (auto f = cdt->all_faces_begin(); f != cdt->all_faces_end(); ++f)
    f->info().nesting_level = -1;
  std::list<CutCdt::Face_handle> queue{cdt->infinite_face()};
  cdt->infinite_face()->info().nesting_level = 0;
  std::list<CutCdt::Face_handle> next_level;
  while (!queue.empty()) {
    while (!queue.empty()) {
      const CutCdt::Face_handle f = queue.front();
      queue.pop_front();
      for (int i = 0; i < 3; ++i) {
        const CutCdt::Face_handle nb = f->neighbor(i);
        if (nb->info().nesting_level != -1) continue;
        if (is_outline_edge(f, i)) {
          next_level.push_back(nb);
          continue;
        }
        nb->info().nesting_level = f->info().nesting_level;
        queue.push_back(nb);
      }
    }
    // Faces across the outline from this level start the next one.
    for (const CutCdt::Face_handle f : next_level) {
      if (f->info().nesting_level != -1) continue;
      int level = 0;
      for (int i = 0; i < 3; ++i)
        if (is_outline_edge(f, i) && f->neighbor(i)->info().nesting_level != -1)
          level = f->neighbor(i)->info().nesting_level + 1;
      f->info().nesting_level = level;
      queue.push_back(f);
    }
    next_level.clear();
  }
  for (auto f = cdt->all_faces_begin(); f != cdt->all_faces_end(); ++f)
    f->set_in_domain(!cdt->is_infinite(f) && f->info().InDomain());
}

using GridPoint = std::pair<int64_t, int64_t>;
using GridSegment = std::pair<GridPoint, GridPoint>;

/// The polygon's own 2D frame for the cut mesh: origin at its first vertex.
struct CutFrame {
  Vec3 origin, u, v;
  SrPoint To2(const Vec3& p) const { return SrPoint(Dot(p - origin, u), Dot(p - origin, v)); }
};

// Snap rounding (Hobby; iterated, Halperin & Packer): the outline and the
// cuts are rounded together to a grid of pixel `pixel`, every segment routed
// through the centres of the pixels that hold an end point or an
// intersection. Afterwards no vertex lies closer than pixel/2 to an edge it
// does not belong to. Without it, cut ends computed from different faces of
// one object (rounding apart), cuts 1e-15 m apart from touching boxes, or a
// cut end within rounding of a slanted outline edge make Delaunay refinement
// cascade down to that scale (a hang) or construct a NaN circumcentre (a
// crash in the exact predicates). The mesh moves by at most pixel/√2.
// Grid points become triangulation vertices; grid segments are deduplicated,
// so overlapping cuts (a wall flush with the floor's edge) become one
// constraint, and a cut along the outline is the outline's.
void SnapOutlineAndCuts(const std::vector<Vec3>& polygon,
                        const std::vector<std::pair<Vec3, Vec3>>& cuts, const CutFrame& frame,
                        double pixel, std::set<GridSegment>* outline_segments_snapped,
                        std::set<GridSegment>* cut_segments_snapped) {
  std::list<SrSegment> segments;
  const size_t outline_segments = polygon.size();
  for (size_t i = 0; i < polygon.size(); ++i)
    segments.push_back(
        SrSegment(frame.To2(polygon[i]), frame.To2(polygon[(i + 1) % polygon.size()])));
  for (const auto& [a, b] : cuts) {
    const SrPoint pa = frame.To2(a), pb = frame.To2(b);
    if (pa != pb) segments.push_back(SrSegment(pa, pb));
  }
  std::list<std::list<SrPoint>> polylines;  // one per input segment, in order; integer grid
  CGAL::snap_rounding_2<SrTraits, std::list<SrSegment>::const_iterator,
                        std::list<std::list<SrPoint>>>(segments.begin(), segments.end(), polylines,
                                                       SrKernel::FT(pixel), true, true, 1);

  auto grid_point = [](const SrPoint& p) {
    return GridPoint(int64_t(std::llround(CGAL::to_double(p.x()))),
                     int64_t(std::llround(CGAL::to_double(p.y()))));
  };
  size_t segment_index = 0;
  for (const auto& polyline : polylines) {
    std::vector<GridPoint> chain;
    for (const SrPoint& p : polyline) {
      const GridPoint g = grid_point(p);
      if (chain.empty() || chain.back() != g) chain.push_back(g);
    }
    auto& into =
        segment_index < outline_segments ? *outline_segments_snapped : *cut_segments_snapped;
    for (size_t k = 0; k + 1 < chain.size(); ++k) into.insert(std::minmax(chain[k], chain[k + 1]));
    ++segment_index;
  }
  for (const GridSegment& e : *outline_segments_snapped) cut_segments_snapped->erase(e);
}

/// The refined cut mesh, or where refinement wants a point far outside the
/// polygon, the unrefined one.
void BuildRefinedCutCdt(const std::vector<Vec3>& polygon, const CutFrame& frame,
                        const std::set<GridSegment>& outline, const std::set<GridSegment>& cuts,
                        size_t cut_count, double pixel, double max_edge, CutCdt* cdt) {
  const bool sliver = IsSliver(polygon, max_edge);
  CutMeshGuard guard;
  std::vector<Point2> corners;
  for (const Vec3& p : polygon)
    corners.push_back(Point2(Dot(p - frame.origin, frame.u), Dot(p - frame.origin, frame.v)));
  const AABB2 box = BoundingBox2(corners);
  guard.min_x = box.min_x - box.Diagonal();
  guard.min_y = box.min_y - box.Diagonal();
  guard.max_x = box.max_x + box.Diagonal();
  guard.max_y = box.max_y + box.Diagonal();
  try {
    CutMeshGuard::Scope scope(&guard);
    BuildCutCdt(outline, cuts, pixel, sliver, max_edge, cdt);
    if (!sliver)
      RefineWithBudget(cdt, CutCriteria(0.125, max_edge),
                       RefinementBudget(polygon, max_edge, cut_count));
  } catch (const CutMeshGuard::Failure&) {
    // Refinement wanted a point far outside the polygon (a flat triangle that
    // the quality criterion cannot fix): keep the constrained triangulation,
    // its edges split to ≤ max_edge, unrefined: valid, only less shapely.
    cdt->clear();
    BuildCutCdt(outline, cuts, pixel, true, max_edge, cdt);
  } catch (const RefinementBudgetExceeded&) {  // a thin wedge between a cut and an edge: the same
    cdt->clear();
    BuildCutCdt(outline, cuts, pixel, true, max_edge, cdt);
  }
}

/// Every vertex is a snapped one, polygon corners included (they moved by at
/// most pixel/√2), numbered in the triangulation's deterministic order.
/// Returns the meshed area.
double ExtractCutMesh(CutCdt& cdt, const CutFrame& frame, double pixel, std::vector<Vec3>* points,
                      std::vector<std::array<uint32_t, 3>>* triangles) {
  points->clear();
  triangles->clear();
  double meshed_area = 0;
  for (auto vit = cdt.finite_vertices_begin(); vit != cdt.finite_vertices_end(); ++vit) {
    vit->info().index = uint32_t(points->size());
    const Point2& p = vit->point();
    points->push_back(frame.origin + p.x() * frame.u + p.y() * frame.v);
  }
  for (auto f = cdt.finite_faces_begin(); f != cdt.finite_faces_end(); ++f) {
    if (!f->is_in_domain()) continue;
    // A triangle of (numerically) zero area carries no light and would give a
    // NaN weight; snap rounding leaves none, this is a guard.
    const double doubled_area =
        std::fabs(CGAL::to_double(
            CGAL::area(f->vertex(0)->point(), f->vertex(1)->point(), f->vertex(2)->point()))) *
        2;
    if (!(doubled_area > pixel * pixel)) continue;
    triangles->push_back(
        {f->vertex(0)->info().index, f->vertex(1)->info().index, f->vertex(2)->info().index});
    meshed_area += 0.5 * doubled_area;
  }
  return meshed_area;
}

}  // namespace

void MeshPolygonCDTWithCuts(const std::vector<Vec3>& polygon, const Vec3& normal, double max_edge,
                            const std::vector<std::pair<Vec3, Vec3>>& cuts,
                            std::vector<Vec3>* points,
                            std::vector<std::array<uint32_t, 3>>* triangles) {
  if (cuts.empty()) {
    MeshPolygonCDT(polygon, normal, max_edge, points, triangles);
    return;
  }
  if (!(max_edge > 0) || !std::isfinite(max_edge))
    throw std::invalid_argument("MeshPolygonCDTWithCuts: max_edge must be positive and finite");
  if (polygon.size() < 3)
    throw std::invalid_argument("MeshPolygonCDTWithCuts: fewer than 3 vertices");
  CutFrame frame;
  PlaneFrame(normal, &frame.u, &frame.v);
  frame.origin = polygon[0];

  const double pixel = 1e-6 * Diameter(polygon);
  std::set<GridSegment> outline_segments_snapped, cut_segments_snapped;
  SnapOutlineAndCuts(polygon, cuts, frame, pixel, &outline_segments_snapped, &cut_segments_snapped);
  CutCdt cdt;
  BuildRefinedCutCdt(polygon, frame, outline_segments_snapped, cut_segments_snapped, cuts.size(),
                     pixel, max_edge, &cdt);
  const double meshed_area = ExtractCutMesh(cdt, frame, pixel, points, triangles);

  // The snapped outline encloses the polygon's area to pixel × perimeter; a
  // different meshed area means the inside/outside marking went wrong.
  double perimeter = 0;
  for (size_t i = 0; i < polygon.size(); ++i)
    perimeter += Length(polygon[(i + 1) % polygon.size()] - polygon[i]);
  const double area = PolygonArea(polygon);
  if (!(std::fabs(meshed_area - area) <= 2 * pixel * perimeter + 1e-9 * area))
    throw InputError("meshing with cuts covered " + std::to_string(meshed_area) + " m² of a " +
                     std::to_string(area) + " m² face");
}

}  // namespace beamrad
