// radiosity/measure/visible_source.cpp — see visible_source.h. The library's one CGAL unit.
#include "measure/visible_source.h"

#include <CGAL/Boolean_set_operations_2.h>
#include <CGAL/Exact_predicates_exact_constructions_kernel.h>
#include <CGAL/Polygon_2.h>
#include <CGAL/Polygon_set_2.h>
#include <CGAL/Polygon_with_holes_2.h>
#include <CGAL/convex_hull_2.h>

#include <cmath>
#include <iterator>

#include "formfactor/form_factor.h"

namespace beamrad {
namespace {

using Kernel = CGAL::Exact_predicates_exact_constructions_kernel;
using Point2 = Kernel::Point_2;
using Polygon2 = CGAL::Polygon_2<Kernel>;
using PolygonWithHoles2 = CGAL::Polygon_with_holes_2<Kernel>;
using PolygonSet2 = CGAL::Polygon_set_2<Kernel>;

// The 2-D frame of π: origin q, axes u, v (u × v = m).
struct Frame {
  Vec3 q, u, v, m;
  Point2 To2(const Vec3& y) const { return Point2(Dot(u, y - q), Dot(v, y - q)); }
  Vec3 To3(const Point2& p) const {
    return q + CGAL::to_double(p.x()) * u + CGAL::to_double(p.y()) * v;
  }
};

// The convex hull of the points (a central projection of a convex polygon is convex; the hull
// keeps rounding from making it non-simple), counter-clockwise; empty when of no area.
Polygon2 ConvexPolygon(const std::vector<Point2>& points) {
  std::vector<Point2> hull;
  CGAL::convex_hull_2(points.begin(), points.end(), std::back_inserter(hull));
  Polygon2 polygon(hull.begin(), hull.end());
  if (polygon.size() < 3 || polygon.area() == 0) return Polygon2();
  if (polygon.is_clockwise_oriented()) polygon.reverse_orientation();
  return polygon;
}

// Lambert's contour sum Σ θ_i n·ĉ_i over one closed contour (not yet divided by 2π).
double ContourSum(const Vec3& o, const Vec3& n, const std::vector<Vec3>& contour) {
  double sum = 0;
  const size_t count = contour.size();
  for (size_t i = 0; i < count; ++i) {
    const Vec3 a = contour[i] - o, b = contour[(i + 1) % count] - o;
    const Vec3 c = Cross(a, b);
    const double s = Length(c);
    if (!(s > 0)) continue;
    sum += std::atan2(s, Dot(a, b)) * Dot(n, c) / s;
  }
  return sum;
}

}  // namespace

double VisibleSourceFormFactor(const Vec3& x, const Vec3& o, const Vec3& n,
                               const std::vector<Vec3>& source, const Vec3& source_normal,
                               uint32_t source_surface, const CandidatePieces& pieces,
                               const std::vector<uint32_t>& ids, double plane_gap,
                               bool* hidden_any) {
  if (hidden_any) *hidden_any = false;
  const double unoccluded = PointToPolygonFormFactor(o, n, source);
  const std::vector<Vec3> front = ClipPolygonToHalfSpace(source, x, n);
  if (front.size() < 3 || !(unoccluded > 0)) return unoccluded;
  Frame frame;
  frame.q = source[0];
  frame.m = source_normal;
  frame.u = Normalize(std::fabs(frame.m.x) < 0.9 ? Cross(frame.m, Vec3(1, 0, 0))
                                                 : Cross(frame.m, Vec3(0, 1, 0)));
  frame.v = Cross(frame.m, frame.u);
  const double d0 = Dot(frame.m, x - frame.q);  // the centre of projection's height over π
  const double side = d0 > 0 ? 1.0 : -1.0;
  const Vec3 toward = side * frame.m;  // from π towards x
  // The slab's far side: the plane parallel to π through x or through o, the nearer to π.
  const double reach = std::min(std::fabs(d0), side * Dot(frame.m, o - frame.q));
  if (!(reach > plane_gap)) return unoccluded;
  const Vec3 far_plane = frame.q + reach * toward;

  // The pyramid from o over the front part: planes through o and each edge, inward.
  Vec3 centre(0.0);
  for (const Vec3& y : front) centre += y;
  centre = centre / double(front.size());
  std::vector<Vec3> walls;
  for (size_t i = 0; i < front.size(); ++i) {
    Vec3 w = Cross(front[i] - x, front[(i + 1) % front.size()] - x);
    if (!(Length(w) > 0)) continue;
    if (Dot(w, centre - x) < 0) w = -1.0 * w;
    walls.push_back(w);
  }
  std::vector<Point2> points;
  for (const Vec3& y : front) points.push_back(frame.To2(y));
  const Polygon2 visible_front = ConvexPolygon(points);
  if (visible_front.is_empty()) return unoccluded;

  std::vector<Polygon2> shadows;  // each clipped to the pyramid, so (to rounding) inside the front
  const Vec3 near_plane = frame.q + plane_gap * toward;
  for (uint32_t id : ids) {
    const CandidatePiece& piece = pieces[id];
    if (piece.surface == source_surface) continue;
    // Quick rejection: wholly within plane_gap of π (or behind it), or wholly behind o.
    double lo = INFINITY, hi = -INFINITY;
    for (const Vec3& y : piece.vertices) {
      const double h = side * Dot(frame.m, y - frame.q);
      lo = std::min(lo, h);
      hi = std::max(hi, h);
    }
    if (hi <= plane_gap || lo >= reach) continue;
    std::vector<Vec3> clipped = ClipPolygonToHalfSpace(piece.vertices, near_plane, toward);
    clipped = ClipPolygonToHalfSpace(clipped, far_plane, -1.0 * toward);
    for (const Vec3& w : walls) {
      if (clipped.size() < 3) break;
      clipped = ClipPolygonToHalfSpace(clipped, x, w);
    }
    if (clipped.size() < 3) continue;
    points.clear();
    for (const Vec3& y : clipped) {
      const double denominator = d0 - Dot(frame.m, y - frame.q);    // same sign as d0
      if (!(denominator * side > 1e-12 * std::fabs(d0))) continue;  // at x itself
      points.push_back(frame.To2(x + (d0 / denominator) * (y - x)));
    }
    if (points.size() < 3) continue;
    Polygon2 projection = ConvexPolygon(points);
    if (!projection.is_empty()) shadows.push_back(std::move(projection));
  }
  if (shadows.empty()) return unoccluded;
  PolygonSet2 hidden;
  hidden.join(shadows.begin(), shadows.end());
  PolygonSet2 visible(visible_front);
  visible.difference(hidden);
  std::vector<PolygonWithHoles2> regions;
  visible.polygons_with_holes(std::back_inserter(regions));
  // Nothing of positive area hidden (the shadows only touch the front or lie beside it): the
  // wholly visible value. Compared exactly.
  Kernel::FT area = 0;
  for (const PolygonWithHoles2& region : regions) {
    area += region.outer_boundary().area();
    for (auto hole = region.holes_begin(); hole != region.holes_end(); ++hole) area += hole->area();
  }
  if (area == visible_front.area()) return unoccluded;
  if (hidden_any) *hidden_any = true;
  double sum = 0;
  std::vector<Vec3> contour;
  const auto add = [&](const Polygon2& polygon) {
    contour.clear();
    for (auto it = polygon.vertices_begin(); it != polygon.vertices_end(); ++it)
      contour.push_back(frame.To3(*it));
    sum += ContourSum(x, n, contour);
  };
  for (const PolygonWithHoles2& region : regions) {
    add(region.outer_boundary());
    for (auto hole = region.holes_begin(); hole != region.holes_end(); ++hole) add(*hole);
  }
  const double f = std::fabs(sum) / (2.0 * M_PI);
  const double whole = PointToPolygonFormFactor(x, n, source);
  return f < whole ? f : whole;
}

}  // namespace beamrad
