// beams/view_pyramid.cpp — view pyramids and the OUT / COVER / PARTIAL classification (see
// view_pyramid.h; ALGORITHMS.md §5).
#include "beams/view_pyramid.h"

#include <cmath>

namespace beamrad {
namespace {

bool Finite(const Vec3& p) {
  return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z);
}

}  // namespace

ViewPyramid MakeViewPyramid(const Vec3& apex, const std::array<Vec3, 4>& corner) {
  ViewPyramid pyramid;
  pyramid.apex = apex;
  pyramid.corner = corner;
  if (!Finite(apex)) return pyramid;
  Vec3 mean(0.0);
  for (const Vec3& d : corner) {
    if (!Finite(d) || !(Length(d) > 0)) return pyramid;
    mean += Normalize(d);
  }
  for (int i = 0; i < 4; ++i) {
    const Vec3 n = Cross(corner[i], corner[(i + 1) % 4]);
    const double len = Length(n);
    if (!(len > 0)) return pyramid;
    Plane side{n / len, 0.0};
    side.d = -Dot(side.n, apex);
    // Inside is where the mean corner direction points (either winding of the corners).
    if (Dot(side.n, mean) < 0) {
      side.n = -side.n;
      side.d = -side.d;
    }
    pyramid.side[i] = side;
  }
  pyramid.valid = true;
  return pyramid;
}

CornerHits IntersectCorners(const ViewPyramid& pyramid, const Plane& plane) {
  CornerHits hits;
  hits.all_in_front = true;
  const double e = plane.Eval(pyramid.apex);
  for (int i = 0; i < 4; ++i) {
    const double denom = Dot(plane.n, pyramid.corner[i]);
    const double t = denom != 0 ? -e / denom : INFINITY;
    if (!(t > 0) || !std::isfinite(t)) {
      hits.t[i] = INFINITY;
      hits.point[i] = Vec3(INFINITY);
      hits.all_in_front = false;
    } else {
      hits.t[i] = t;
      hits.point[i] = pyramid.apex + t * pyramid.corner[i];
    }
  }
  return hits;
}

PyramidRelation ClassifyAgainstPyramid(const ViewPyramid& pyramid, const ListPiece& piece,
                                       const std::vector<Vec3>& vertices, double eps,
                                       CornerHits* hits_out) {
  if (!pyramid.valid || vertices.size() < 3) return PyramidRelation::kPartial;
  // Seen edge-on: no solid angle, no pixel (and no stable plane intersection).
  if (std::fabs(piece.plane.Eval(pyramid.apex)) <= eps) return PyramidRelation::kOut;
  // 1. All vertices outside one side plane of the pyramid.
  for (const Plane& side : pyramid.side) {
    bool all_out = true;
    for (const Vec3& v : vertices)
      if (side.Eval(v) >= -eps) {
        all_out = false;
        break;
      }
    if (all_out) return PyramidRelation::kOut;
  }
  // 2. All corner rays outside one plane through the eye and an edge of P. The plane is oriented
  // so that P's vertex centroid is inside; the apex is on it, so the corner directions' signs are
  // those of the corner rays' points. `eps` is applied at unit distance along each ray.
  const Vec3 centroid = PolygonCentroidOfVertices(vertices);
  const size_t n = vertices.size();
  for (size_t i = 0; i < n; ++i) {
    const Vec3 a = vertices[i] - pyramid.apex, b = vertices[(i + 1) % n] - pyramid.apex;
    Vec3 normal = Cross(a, b);
    const double len = Length(normal);
    if (!(len > 0)) continue;
    normal /= len;
    if (Dot(normal, centroid - pyramid.apex) < 0) normal = -normal;
    bool all_out = true;
    for (const Vec3& d : pyramid.corner)
      if (Dot(normal, d) >= -eps * Length(d)) {
        all_out = false;
        break;
      }
    if (all_out) return PyramidRelation::kOut;
  }
  // 3. COVER: every corner ray meets P's plane in front of the eye, strictly inside every edge.
  const CornerHits hits = IntersectCorners(pyramid, piece.plane);
  if (hits_out) *hits_out = hits;
  if (!hits.all_in_front) return PyramidRelation::kPartial;
  for (const Vec3& p : hits.point)
    for (const Plane& edge : piece.edges)
      if (edge.Eval(p) <= eps) return PyramidRelation::kPartial;
  return PyramidRelation::kCover;
}

bool InFrontOfPlane(const CornerHits& section, const Vec3& apex, const Plane& plane, double eps) {
  const double eye_side = plane.Eval(apex);
  if (std::fabs(eye_side) <= eps || !section.all_in_front) return false;
  for (const Vec3& p : section.point) {
    const double e = plane.Eval(p);
    if (eye_side > 0 ? !(e > eps) : !(e < -eps)) return false;
  }
  return true;
}

double RayHitsPiece(const Vec3& origin, const Vec3& dir, const ListPiece& piece, double eps) {
  const double denom = Dot(piece.plane.n, dir);
  if (denom == 0) return INFINITY;
  const double t = -piece.plane.Eval(origin) / denom;
  if (!(t > 0) || !std::isfinite(t)) return INFINITY;
  const Vec3 p = origin + t * dir;
  for (const Plane& edge : piece.edges)
    if (edge.Eval(p) < -eps) return INFINITY;
  return t;
}

}  // namespace beamrad
