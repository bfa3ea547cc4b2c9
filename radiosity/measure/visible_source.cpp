// radiosity/measure/visible_source.cpp — see visible_source.h. The library's one CGAL unit.
#include "measure/visible_source.h"

#include <CGAL/Exact_predicates_exact_constructions_kernel.h>
#include <CGAL/Polygon_2.h>
#include <CGAL/convex_hull_2.h>

#include <cmath>
#include <iterator>
#include <utility>
#include <vector>

#include "formfactor/form_factor.h"

namespace beamrad {
namespace {

using Kernel = CGAL::Exact_predicates_exact_constructions_kernel;
using Point2 = Kernel::Point_2;
using Polygon2 = CGAL::Polygon_2<Kernel>;
// A line through two input points (doubles, as the frame gives them: no construction).
struct Line {
  Point2 a, b;
};
// A convex polygon of positive area, counter-clockwise; edge i (points i → i + 1) lies on
// lines[i].
struct Ring {
  std::vector<Point2> points;
  std::vector<Line> lines;
};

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

// The intersection of the lines p1p2 and ab (not parallel), from the four input points alone:
// every vertex of a ring is at most one construction away from the input doubles, so an exact
// evaluation (when a filter fails) stays small.
Point2 Meet(const Line& l, const Line& m) {
  const Kernel::FT dx = l.b.x() - l.a.x(), dy = l.b.y() - l.a.y();
  const Kernel::FT ex = m.b.x() - m.a.x(), ey = m.b.y() - m.a.y();
  const Kernel::FT t = ((m.a.x() - l.a.x()) * ey - (m.a.y() - l.a.y()) * ex) / (dx * ey - dy * ex);
  return Point2(l.a.x() + t * dx, l.a.y() + t * dy);
}

// The part of the convex ring (positive area, counter-clockwise) on one side of the directed
// line `cut`: `left` keeps the closed left half-plane, else the closed right one. `side[i]` is
// CGAL::orientation(cut.a, cut.b, ring vertex i) (exact). The result has positive area exactly
// when some vertex lies strictly on the kept side (the ring is convex with positive area), and
// is empty otherwise. Each output edge keeps its supporting line (the ring's or `cut`).
void ClipRing(const Ring& ring, const std::vector<CGAL::Orientation>& side, const Line& cut,
              bool left, Ring* out) {
  out->points.clear();
  out->lines.clear();
  const CGAL::Orientation keep = left ? CGAL::LEFT_TURN : CGAL::RIGHT_TURN;
  const CGAL::Orientation drop = left ? CGAL::RIGHT_TURN : CGAL::LEFT_TURN;
  bool strictly = false;
  for (CGAL::Orientation o : side) strictly |= o == keep;
  if (!strictly) return;
  const size_t count = ring.points.size();
  for (size_t i = 0; i < count; ++i) {
    const size_t j = (i + 1) % count;
    const CGAL::Orientation si = side[i], sj = side[j];
    if (si == keep) {
      out->points.push_back(ring.points[i]);
      out->lines.push_back(ring.lines[i]);
      if (sj == drop) {  // leaves the half-plane strictly between i and j
        out->points.push_back(Meet(ring.lines[i], cut));
        out->lines.push_back(cut);
      }
    } else if (si == CGAL::COLLINEAR) {
      out->points.push_back(ring.points[i]);
      out->lines.push_back(sj == drop ? cut : ring.lines[i]);
    } else if (sj == keep) {  // enters strictly between i and j
      out->points.push_back(Meet(ring.lines[i], cut));
      out->lines.push_back(ring.lines[i]);
    }
  }
}

// `pieces` (disjoint convex rings) less the convex polygon `shadow`: each piece P is cut into
// P ∩ (right of edge 0), P ∩ (left of edge 0) ∩ (right of edge 1), …, the last remainder (P ∩
// shadow) dropped; a piece the shadow misses comes out whole (it lies right of some edge). Every
// piece kept has positive area. Returns whether some part of positive area was taken away.
bool SubtractConvex(const Polygon2& shadow, std::vector<Ring>* pieces) {
  std::vector<Ring> out;
  bool removed = false;
  Ring rest, cut;
  std::vector<CGAL::Orientation> side;
  const size_t edges = shadow.size();
  for (Ring& piece : *pieces) {
    rest = std::move(piece);
    bool inside = true;  // the remainder (rest) still has positive area
    for (size_t e = 0; e < edges; ++e) {
      const Line line{shadow.vertex(e), shadow.vertex((e + 1) % edges)};
      side.resize(rest.points.size());
      bool any_right = false, any_left = false;
      for (size_t i = 0; i < rest.points.size(); ++i) {
        side[i] = CGAL::orientation(line.a, line.b, rest.points[i]);
        any_right |= side[i] == CGAL::RIGHT_TURN;
        any_left |= side[i] == CGAL::LEFT_TURN;
      }
      if (!any_left) {  // wholly outside this edge: the rest of the piece is not hidden
        out.push_back(std::move(rest));
        inside = false;
        break;
      }
      if (!any_right) continue;  // wholly inside this edge's half-plane
      ClipRing(rest, side, line, false, &cut);
      out.push_back(cut);
      ClipRing(rest, side, line, true, &cut);
      std::swap(rest, cut);
    }
    if (inside) removed = true;  // rest = P ∩ shadow, of positive area: hidden
  }
  *pieces = std::move(out);
  return removed;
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
  // The front less the union of the shadows, as disjoint convex pieces (exact: every vertex is
  // a constructed point of the exact kernel, every side test an exact predicate), taken away
  // shadow by shadow in the order given.
  std::vector<Ring> parts(1);
  parts[0].points.assign(visible_front.vertices_begin(), visible_front.vertices_end());
  for (size_t i = 0; i < parts[0].points.size(); ++i)
    parts[0].lines.push_back(
        {parts[0].points[i], parts[0].points[(i + 1) % parts[0].points.size()]});
  bool hidden = false;
  for (const Polygon2& shadow : shadows) {
    if (parts.empty()) break;
    hidden |= SubtractConvex(shadow, &parts);
  }
  // Nothing of positive area hidden (the shadows only touch the front or lie beside it): the
  // wholly visible value.
  if (!hidden) return unoccluded;
  if (hidden_any) *hidden_any = true;
  double sum = 0;
  std::vector<Vec3> contour;
  for (const Ring& part : parts) {
    contour.clear();
    for (const Point2& p : part.points) contour.push_back(frame.To3(p));
    sum += ContourSum(x, n, contour);
  }
  const double f = std::fabs(sum) / (2.0 * M_PI);
  const double whole = PointToPolygonFormFactor(x, n, source);
  return f < whole ? f : whole;
}

}  // namespace beamrad
