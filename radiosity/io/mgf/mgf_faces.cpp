// radiosity/io/mgf/mgf_faces.cpp — MGF faces: the f entity, and every polygon the
// reader makes (faces and primitive facets) taken into the scene frame, faces
// with seams cut into trapezoids, non-planar faces split into triangles.
//
// Faces ("Other Details": "Holes may be represented as concave polygons with
// coincident sides (i.e. seams)"). A face whose outline comes back to a point
// it has visited (not just the previous one) has seams: it is cut, in its own
// plane, into trapezoids by slabs through its vertices; within a slab the edges
// are sorted and the inside found by the nonzero winding rule, so the two
// opposite sides of a seam cancel; trapezoids between the same two edges in
// neighbouring slabs are merged. Their areas must add up to the face's Newell
// area, or the face crosses itself (an error). Faces must be planar, but real
// models approximate curved parts with warped quads (classroom.mgf's chairs):
// a face farther from planar than FinishPolygon accepts (kPlanarityErrorTolerance,
// polygon.h) is split into triangles, counted: a quad along its shorter
// diagonal, a larger convex face into a fan (a concave one is an error). Other
// faces go to FinishPolygon as they are. Vertex normals are not used.
#include <algorithm>
#include <cmath>
#include <map>
#include <utility>

#include "io/mgf/mgf_internal.h"
#include "scene/polygon.h"

namespace beamrad::mgf_internal {
namespace {

// --- faces with seams -----------------------------------------------------------

/// The polygon without consecutive points closer than tol (cyclically).
std::vector<Vec3> WithoutRepeats(const std::vector<Vec3>& poly, double tol) {
  std::vector<Vec3> out;
  for (const Vec3& p : poly)
    if (out.empty() || Length(p - out.back()) > tol) out.push_back(p);
  while (out.size() > 1 && Length(out.back() - out.front()) <= tol) out.pop_back();
  return out;
}

/// Whether two non-adjacent points of a (repeat-free) outline coincide.
bool HasSeam(const std::vector<Vec3>& poly, double tol) {
  const size_t n = poly.size();
  if (n < 4) return false;
  std::vector<size_t> order(n);
  for (size_t i = 0; i < n; ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](size_t a, size_t b) { return poly[a].x < poly[b].x; });
  for (size_t i = 0; i < n; ++i) {
    for (size_t j = i + 1; j < n && poly[order[j]].x - poly[order[i]].x <= tol; ++j) {
      const size_t a = order[i], b = order[j];
      const size_t gap = a > b ? a - b : b - a;
      if (gap != 1 && gap != n - 1 && Length(poly[a] - poly[b]) <= tol) return true;
    }
  }
  return false;
}

/// The slab decomposition of one outline for SplitAtSeams: the outline in its
/// own plane, the slab boundaries through its vertices (merged within tol) and
/// the edges that cross slabs.
class SeamSplitter {
 public:
  struct Piece {
    size_t bottom, top;  ///< edge indices
    int left, right;     ///< boundary indices
  };

  /// `normal`: the outline's unit Newell normal.
  SeamSplitter(const std::vector<Vec3>& poly, const Vec3& normal, double tol)
      : poly_(poly), tol_(tol) {
    Vec3 u, v;
    PlaneFrame(normal, &u, &v);  // u × v = n: the outline turns counter-clockwise
    const size_t count = poly.size();
    q_.resize(count);
    for (size_t i = 0; i < count; ++i)
      q_[i] = Vec2(Dot(poly[i] - poly[0], u), Dot(poly[i] - poly[0], v));

    // Slab boundaries: the vertices' u, merged within tol.
    std::vector<double> us;
    for (const Vec2& p : q_) us.push_back(p.x);
    std::sort(us.begin(), us.end());
    for (double x : us)
      if (cuts_.empty() || x - cuts_.back() > tol) cuts_.push_back(x);
    at_.resize(count);
    for (size_t i = 0; i < count; ++i) {
      const size_t k =
          size_t(std::upper_bound(cuts_.begin(), cuts_.end(), q_[i].x + tol) - cuts_.begin());
      at_[i] = int(k) - 1;
    }
    for (size_t i = 0; i < count; ++i) {
      const size_t j = (i + 1) % count;
      if (at_[i] == at_[j]) continue;  // along a boundary: bounds no slab
      edges_.push_back(
          {i, j, std::min(at_[i], at_[j]), std::max(at_[i], at_[j]), at_[j] > at_[i] ? 1 : -1});
    }
  }

  /// Slab by slab, the trapezoids between an edge where the winding number
  /// becomes non-zero and the one where it returns to zero; a trapezoid
  /// between the same two edges as one in the previous slab extends it.
  std::vector<Piece> Sweep() const {
    std::vector<Piece> made;
    std::map<std::pair<size_t, size_t>, size_t> open;  // (bottom, top) → piece reaching boundary k
    for (int k = 0; k + 1 < int(cuts_.size()); ++k) {
      const std::vector<Crossing> xs = Crossings(k);
      std::map<std::pair<size_t, size_t>, size_t> next_open;
      int winding = 0;
      size_t bottom = 0;
      for (size_t i = 0; i < xs.size();) {
        // Coincident edges (a seam, or a side traversed twice) cross as one.
        size_t j = i;
        int dir = 0;
        while (j < xs.size() && std::abs(xs[j].left - xs[i].left) <= tol_ &&
               std::abs(xs[j].right - xs[i].right) <= tol_)
          dir += xs[j++].dir;
        const int after = winding + dir;
        if (winding == 0 && after != 0) bottom = xs[i].edge;
        if (winding != 0 && after == 0) {
          const auto key = std::make_pair(bottom, xs[i].edge);
          auto it = open.find(key);
          size_t index;
          if (it != open.end()) {
            index = it->second;
            made[index].right = k + 1;
          } else {
            index = made.size();
            made.push_back({bottom, xs[i].edge, k, k + 1});
          }
          next_open[key] = index;
        }
        winding = after;
        i = j;
      }
      open = std::move(next_open);
    }
    return made;
  }

  /// The corners of a piece, repeats removed (fewer than 3: a sliver to skip).
  std::vector<Vec3> Corners(const Piece& piece) const {
    Vec3 bl, br, tr, tl;
    PointOn(edges_[piece.bottom], piece.left, &bl);
    PointOn(edges_[piece.bottom], piece.right, &br);
    PointOn(edges_[piece.top], piece.right, &tr);
    PointOn(edges_[piece.top], piece.left, &tl);
    return WithoutRepeats({bl, br, tr, tl}, tol_);
  }

 private:
  struct Edge {
    size_t a, b;
    int lo, hi;  ///< boundary indices spanned
    int dir;     ///< +1 towards +u
  };
  struct Crossing {
    double mid, left, right;
    size_t edge;
    int dir;
  };

  /// The point of edge e on boundary k (its own vertex where it has one
  /// there) in *p3; returns its v coordinate.
  double PointOn(const Edge& e, int k, Vec3* p3) const {
    for (size_t end : {e.a, e.b}) {
      if (at_[end] == k) {
        *p3 = poly_[end];
        return q_[end].y;
      }
    }
    const double t = std::clamp((cuts_[k] - q_[e.a].x) / (q_[e.b].x - q_[e.a].x), 0.0, 1.0);
    *p3 = poly_[e.a] + t * (poly_[e.b] - poly_[e.a]);
    return q_[e.a].y + t * (q_[e.b].y - q_[e.a].y);
  }

  /// The edges crossing slab k (between boundaries k and k + 1), bottom to top.
  std::vector<Crossing> Crossings(int k) const {
    std::vector<Crossing> xs;
    for (size_t e = 0; e < edges_.size(); ++e) {
      if (edges_[e].lo > k || edges_[e].hi < k + 1) continue;
      Vec3 dummy;
      const double l = PointOn(edges_[e], k, &dummy), r = PointOn(edges_[e], k + 1, &dummy);
      xs.push_back({0.5 * (l + r), l, r, e, edges_[e].dir});
    }
    std::sort(xs.begin(), xs.end(), [](const Crossing& a, const Crossing& b) {
      return a.mid != b.mid ? a.mid < b.mid : a.edge < b.edge;
    });
    return xs;
  }

  const std::vector<Vec3>& poly_;
  const double tol_;
  std::vector<Vec2> q_;       ///< the outline in the plane's (u, v) frame
  std::vector<double> cuts_;  ///< slab boundaries along u, ascending
  std::vector<int> at_;       ///< the boundary each vertex lies on
  std::vector<Edge> edges_;   ///< the edges that cross at least one slab
};

/// Cuts a planar outline with seams into trapezoids (file comment, "Faces").
/// Returns false if their area differs from the outline's (a crossing outline).
bool SplitAtSeams(const std::vector<Vec3>& poly, double tol,
                  std::vector<std::vector<Vec3>>* pieces) {
  const Vec3 newell = NewellNormal(poly);
  const double area = 0.5 * Length(newell);
  if (!(area > 0)) {  // zero area: FinishPolygon drops it, counted
    pieces->push_back(poly);
    return true;
  }
  const SeamSplitter splitter(poly, newell / (2 * area), tol);
  double tiled = 0;
  for (const SeamSplitter::Piece& piece : splitter.Sweep()) {
    std::vector<Vec3> corners = splitter.Corners(piece);
    if (corners.size() < 3) continue;
    tiled += PolygonArea(corners);
    pieces->push_back(std::move(corners));
  }
  double diameter = 0;
  {
    AABB box;
    for (const Vec3& p : poly) box.Extend(p);
    diameter = box.Diagonal();
  }
  return std::abs(tiled - area) <= 1e-6 * area + tol * diameter;
}

// --- non-planar faces ------------------------------------------------------------

/// Triangles of a face too far from planar for FinishPolygon (deviation beyond
/// kPlanarityErrorTolerance of its diameter, measured as polygon.h measures it):
/// a quad is split along its shorter diagonal, a larger face into a fan if it
/// is convex seen along its Newell normal. Empty: the face is planar enough.
/// Sets *concave for a non-planar face that cannot be split so.
std::vector<std::vector<Vec3>> SplitNonPlanar(const std::vector<Vec3>& poly, bool* concave) {
  *concave = false;
  const size_t n = poly.size();
  if (n < 4) return {};
  const Vec3 newell = NewellNormal(poly);
  if (!(Length(newell) > 0)) return {};
  const Vec3 normal = Normalize(newell);
  const Vec3 centre = PolygonCentroidOfVertices(poly);
  double deviation = 0, diameter = 0;
  for (const Vec3& p : poly) deviation = std::max(deviation, std::abs(Dot(p - centre, normal)));
  for (size_t i = 0; i < n; ++i)
    for (size_t j = i + 1; j < n; ++j) diameter = std::max(diameter, Length(poly[i] - poly[j]));
  if (deviation <= kPlanarityErrorTolerance * diameter) return {};
  if (n == 4) {
    if (Length(poly[0] - poly[2]) <= Length(poly[1] - poly[3]))
      return {{poly[0], poly[1], poly[2]}, {poly[0], poly[2], poly[3]}};
    return {{poly[1], poly[2], poly[3]}, {poly[1], poly[3], poly[0]}};
  }
  for (size_t i = 0; i < n; ++i) {
    const Vec3& a = poly[(i + n - 1) % n];
    const Vec3& b = poly[i];
    const Vec3& c = poly[(i + 1) % n];
    if (Dot(Cross(b - a, c - b), normal) < 0) {
      *concave = true;
      return {};
    }
  }
  std::vector<std::vector<Vec3>> fan;
  for (size_t i = 1; i + 1 < n; ++i) fan.push_back({poly[0], poly[i], poly[i + 1]});
  return fan;
}

}  // namespace

void Reader::AddPolygon(const std::vector<Vec3>& local, bool face) {
  const XfFrame& frame = xf_.back();
  std::vector<Vec3> points;
  points.reserve(local.size());
  for (const Vec3& p : local)
    points.push_back(ToSceneFrame(options_, Vec3(frame.world * glm::dvec4(p, 1.0))));
  if (frame.mirrored) std::reverse(points.begin(), points.end());

  Surface s;
  s.material = CurrentMaterial();
  s.name = object_name_;
  s.source = Where();
  AABB box;
  for (const Vec3& p : points) box.Extend(p);
  const double tol = 1e-7 * box.Diagonal();
  if (!face) points = WithoutRepeats(points, tol);  // poles, degenerate tori
  const std::vector<Vec3> outline = WithoutRepeats(points, tol);
  if (face && HasSeam(outline, tol)) {
    std::vector<std::vector<Vec3>> pieces;
    if (!SplitAtSeams(outline, tol, &pieces))
      Fail("face with seams crosses itself (its pieces do not add up to its area)");
    for (std::vector<Vec3>& piece : pieces) {
      Surface part = s;
      part.polygon = std::move(piece);
      AddSurface(std::move(part));
    }
    return;
  }
  if (face) {
    bool concave = false;
    std::vector<std::vector<Vec3>> triangles = SplitNonPlanar(outline, &concave);
    if (concave)
      Fail("non-planar concave face with " + std::to_string(outline.size()) +
           " vertices (MGF faces must be planar)");
    if (!triangles.empty()) {
      Warn("split {count} non-planar faces into triangles (MGF faces must be planar)");
      for (std::vector<Vec3>& triangle : triangles) {
        Surface part = s;
        part.polygon = std::move(triangle);
        AddSurface(std::move(part));
      }
      return;
    }
  }
  s.polygon = std::move(points);
  AddSurface(std::move(s));
}

void Reader::AddSurface(Surface&& s) {
  if (scene_->surfaces.size() - first_surface_ >= mgf_.max_surfaces)
    Fail("more than " + std::to_string(mgf_.max_surfaces) +
         " faces and facets (transform arrays too large?)");
  scene_->surfaces.push_back(std::move(s));
}

void Reader::Face(const Statement& s) {
  ExpectArgs(s, 3, size_t(-1), "f v1 v2 v3 ...");
  std::vector<Vec3> pts;
  for (size_t i = 1; i < s.tok.size(); ++i) pts.push_back(Vertex(s.tok[i]).p);
  AddPolygon(pts, true);
}

}  // namespace beamrad::mgf_internal
