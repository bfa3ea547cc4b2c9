// beams/occluders.cpp — occluder ranking, ALGORITHMS.md §3.4 (solid angle) and §4 (Choi's f).
#include "beams/occluders.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <tuple>

namespace beamrad {

namespace {

// Unit normal and area of a candidate, recomputing what the caller left unset.
bool CandidateNormalArea(const OccluderCandidate& c, Vec3* unit_normal, double* area) {
  if (c.vertices.size() < 3) return false;
  Vec3 n = c.normal;
  if (!(LengthSquared(n) > 0)) n = NewellNormal(c.vertices);
  const double len = Length(n);
  if (!(len > 0) || !std::isfinite(len)) return false;
  *unit_normal = n / len;
  *area = c.area > 0 ? c.area : PolygonArea(c.vertices);
  return *area > 0 && std::isfinite(*area);
}

}  // namespace

double SolidAngleEstimate(double area, const Vec3& unit_normal, const Vec3& from, const Vec3& to) {
  const Vec3 r = to - from;
  const double d2 = LengthSquared(r);
  if (!(d2 > 0)) return 0.0;
  const Vec3 u = r / std::sqrt(d2);
  return area * std::abs(Dot(unit_normal, u)) / d2;
}

double ChoiShadowFactor(double area, double distance, const Vec3& unit_normal,
                        const Vec3& unit_axis) {
  if (!(distance > 0)) return 0.0;
  return area / distance * std::abs(Dot(unit_normal, unit_axis));
}

bool IsUsableOccluder(const std::vector<Vec3>& shooter, const OccluderCandidate& candidate,
                      double eps) {
  Vec3 n;
  double area;
  if (shooter.size() < 3 || !CandidateNormalArea(candidate, &n, &area)) return false;
  // Shooter strictly on one side of the occluder's plane (§3.3).
  Plane occ_plane;
  occ_plane.n = n;
  occ_plane.d = -Dot(n, PolygonCentroidOfVertices(candidate.vertices));
  int above = 0, below = 0;
  for (const Vec3& s : shooter) {
    const double v = occ_plane.Eval(s);
    if (!(std::abs(v) > eps)) return false;
    (v > 0 ? above : below)++;
  }
  if (above > 0 && below > 0) return false;
  // Some part of the occluder in front of the shooter.
  Plane front;
  if (!Plane::FromPointNormal(PolygonCentroidOfVertices(shooter), NewellNormal(shooter), &front)) {
    return false;
  }
  for (const Vec3& v : candidate.vertices) {
    if (front.Eval(v) > eps) return true;
  }
  return false;
}

std::vector<RankedOccluder> RankOccluders(const std::vector<Vec3>& shooter,
                                          const std::vector<OccluderCandidate>& candidates,
                                          const OccluderRankOptions& options) {
  std::vector<RankedOccluder> ranked;
  if (options.k == 0 || shooter.size() < 3) return ranked;
  const Vec3 shooter_center = PolygonCentroidOfVertices(shooter);
  const bool fixed_axis = LengthSquared(options.axis) > 0;
  const Vec3 axis = fixed_axis ? Normalize(options.axis) : Vec3(0.0);
  for (size_t i = 0; i < candidates.size(); ++i) {
    const OccluderCandidate& c = candidates[i];
    Vec3 n;
    double area;
    if (!CandidateNormalArea(c, &n, &area) || !IsUsableOccluder(shooter, c, options.eps)) continue;
    const Vec3 center = PolygonCentroidOfVertices(c.vertices);
    const double d = Length(center - shooter_center);
    if (!(d > 0)) continue;
    const Vec3 u = (center - shooter_center) / d;
    RankedOccluder r;
    r.id = c.id;
    r.index = i;
    r.distance = d;
    r.solid_angle = SolidAngleEstimate(area, n, shooter_center, center);
    r.choi_f = ChoiShadowFactor(area, d, n, fixed_axis ? axis : u);
    r.score = options.metric == OccluderMetric::kChoi ? r.choi_f : r.solid_angle;
    if (!std::isfinite(r.score)) continue;
    ranked.push_back(r);
  }
  const auto better = [](const RankedOccluder& a, const RankedOccluder& b) {
    if (a.score != b.score) return a.score > b.score;
    if (a.id != b.id) return a.id < b.id;
    return a.index < b.index;
  };
  const size_t k = std::min(options.k, ranked.size());
  // The order is total (index is unique), so partial_sort is deterministic.
  std::partial_sort(ranked.begin(), ranked.begin() + static_cast<std::ptrdiff_t>(k), ranked.end(),
                    better);
  ranked.resize(k);
  return ranked;
}

namespace {

// The convex union of two convex polygons sharing the edge a–b, or false when the union is not
// convex. `p` runs …→a→b→… and `q` runs …→b→a→… (same orientation, neighbours across a–b).
bool MergeAcrossEdge(const std::vector<Vec3>& p, size_t pa, const std::vector<Vec3>& q, size_t qb,
                     const Vec3& normal, double eps, std::vector<Vec3>* out) {
  // Walk p from b around to a, then q from a (after b→a) around to b, skipping the shared edge.
  out->clear();
  const size_t np = p.size(), nq = q.size();
  for (size_t k = 0; k < np; ++k) out->push_back(p[(pa + 1 + k) % np]);  // b … a
  for (size_t k = 2; k < nq; ++k) out->push_back(q[(qb + k) % nq]);      // after a … before b
  // Convex (allowing straight angles, which are then dropped) and counter-clockwise about normal.
  std::vector<Vec3> kept;
  const size_t n = out->size();
  for (size_t i = 0; i < n; ++i) {
    const Vec3& prev = (*out)[(i + n - 1) % n];
    const Vec3& cur = (*out)[i];
    const Vec3& next = (*out)[(i + 1) % n];
    const double turn = Dot(Cross(cur - prev, next - cur), normal);
    const double scale = Length(cur - prev) * Length(next - cur);
    if (turn < -eps * scale) return false;
    if (turn > eps * scale) kept.push_back(cur);
  }
  if (kept.size() < 3) return false;
  *out = std::move(kept);
  return true;
}

// One output candidate of the mergers, numbered by its position, and the inputs it covers.
void AppendCandidate(std::vector<Vec3> vertices, const Vec3& normal, double area,
                     std::vector<uint32_t> members, std::vector<OccluderCandidate>* out,
                     std::vector<std::vector<uint32_t>>* groups) {
  OccluderCandidate c;
  c.id = uint32_t(out->size());
  c.vertices = std::move(vertices);
  c.normal = normal;
  c.area = area;
  out->push_back(std::move(c));
  if (groups) groups->push_back(std::move(members));
}

}  // namespace

std::vector<OccluderCandidate> MergeCoplanarNeighbours(const std::vector<OccluderCandidate>& in,
                                                       double eps,
                                                       std::vector<std::vector<uint32_t>>* groups) {
  struct Piece {
    std::vector<Vec3> vertices;
    Vec3 normal;
    double area;
    std::vector<uint32_t> members;
    bool alive = true;
  };
  std::vector<Piece> pieces;
  pieces.reserve(in.size());
  for (uint32_t i = 0; i < in.size(); ++i) {
    Vec3 n;
    double area;
    if (!CandidateNormalArea(in[i], &n, &area)) {
      pieces.push_back({in[i].vertices, in[i].normal, in[i].area, {i}, true});
      continue;
    }
    // Orient every piece counter-clockwise about its own Newell normal (as given).
    pieces.push_back({in[i].vertices, n, area, {i}, true});
  }
  // Buckets of (nearly) the same plane: key = rounded normal and offset.
  auto key = [&](const Piece& p) {
    const double d = Dot(p.normal, p.vertices.empty() ? Vec3(0.0) : p.vertices[0]);
    const double q = 1e-6;
    return std::make_tuple(std::llround(p.normal.x / q), std::llround(p.normal.y / q),
                           std::llround(p.normal.z / q), std::llround(d / std::max(q, 100 * eps)));
  };
  std::map<std::tuple<long long, long long, long long, long long>, std::vector<size_t>> buckets;
  for (size_t i = 0; i < pieces.size(); ++i)
    if (pieces[i].vertices.size() >= 3 && pieces[i].area > 0) buckets[key(pieces[i])].push_back(i);

  std::vector<Vec3> merged;
  for (auto& [k, members] : buckets) {
    if (members.size() < 2) continue;
    bool changed = true;
    while (changed) {
      changed = false;
      for (size_t x = 0; x < members.size() && !changed; ++x) {
        Piece& p = pieces[members[x]];
        if (!p.alive) continue;
        for (size_t y = x + 1; y < members.size() && !changed; ++y) {
          Piece& q = pieces[members[y]];
          if (!q.alive || Dot(p.normal, q.normal) < 1 - 1e-12) continue;
          // A shared edge: p has a→b, q has b→a.
          for (size_t i = 0; i < p.vertices.size() && !changed; ++i) {
            const Vec3& a = p.vertices[i];
            const Vec3& b = p.vertices[(i + 1) % p.vertices.size()];
            for (size_t j = 0; j < q.vertices.size(); ++j) {
              if (!(q.vertices[j] == b && q.vertices[(j + 1) % q.vertices.size()] == a)) continue;
              if (MergeAcrossEdge(p.vertices, i, q.vertices, j, p.normal, 1e-9, &merged)) {
                p.vertices = merged;
                p.area += q.area;
                p.members.insert(p.members.end(), q.members.begin(), q.members.end());
                q.alive = false;
                changed = true;
              }
              break;
            }
          }
        }
      }
    }
  }
  std::vector<OccluderCandidate> out;
  if (groups) groups->clear();
  for (Piece& p : pieces) {
    if (!p.alive) continue;
    std::sort(p.members.begin(), p.members.end());
    AppendCandidate(std::move(p.vertices), p.normal, p.area, std::move(p.members), &out, groups);
  }
  return out;
}

namespace {

// --- Occluder fusion (FuseCoplanarOccluders) -------------------------------------------------

using Poly2 = std::vector<Vec2>;

double Cross2(const Vec2& a, const Vec2& b) {
  return a.x * b.y - a.y * b.x;
}

double SignedArea2(const Poly2& p) {
  double a = 0;
  for (size_t i = 0; i < p.size(); ++i) a += Cross2(p[i], p[(i + 1) % p.size()]);
  return 0.5 * a;
}

double Perimeter2(const Poly2& p) {
  double l = 0;
  for (size_t i = 0; i < p.size(); ++i) l += glm::length(p[(i + 1) % p.size()] - p[i]);
  return l;
}

// The part of convex `in` on the left of a→b (keep_left) or on its right.
Poly2 ClipHalfPlane(const Poly2& in, const Vec2& a, const Vec2& b, bool keep_left) {
  Poly2 out;
  const Vec2 t = b - a;
  const size_t n = in.size();
  for (size_t i = 0; i < n; ++i) {
    const Vec2& cur = in[i];
    const Vec2& next = in[(i + 1) % n];
    double sc = Cross2(t, cur - a), sn = Cross2(t, next - a);
    if (!keep_left) sc = -sc, sn = -sn;
    if (sc >= 0) out.push_back(cur);
    if ((sc > 0 && sn < 0) || (sc < 0 && sn > 0))
      out.push_back(cur + (next - cur) * (sc / (sc - sn)));
  }
  return out;
}

// A remainder thinner than eps (2·area / perimeter ≈ its width) counts as covered.
bool Negligible(const Poly2& p, double eps) {
  if (p.size() < 3) return true;
  const double perimeter = Perimeter2(p);
  return !(perimeter > 0) || 2 * std::abs(SignedArea2(p)) <= eps * perimeter;
}

struct Piece2 {
  uint32_t index;  // in the input
  Poly2 poly;      // counter-clockwise about the bucket's normal
  Vec2 lo, hi;     // bounding box
};

void Bounds2(Piece2* p) {
  p->lo = Vec2(std::numeric_limits<double>::infinity());
  p->hi = -p->lo;
  for (const Vec2& q : p->poly) {
    p->lo = glm::min(p->lo, q);
    p->hi = glm::max(p->hi, q);
  }
}

// Whether an edge of a and an edge of b are collinear (within eps) and overlap by more than eps.
bool TouchAlongEdges(const Poly2& a, const Poly2& b, double eps) {
  for (size_t i = 0; i < a.size(); ++i) {
    const Vec2& p = a[i];
    const Vec2 e = a[(i + 1) % a.size()] - p;
    const double len = glm::length(e);
    if (!(len > eps)) continue;
    const Vec2 t = e / len;
    for (size_t j = 0; j < b.size(); ++j) {
      const Vec2& c = b[j];
      const Vec2& d = b[(j + 1) % b.size()];
      if (std::abs(Cross2(t, c - p)) > eps || std::abs(Cross2(t, d - p)) > eps) continue;
      const double sc = glm::dot(t, c - p), sd = glm::dot(t, d - p);
      if (std::min(len, std::max(sc, sd)) - std::max(0.0, std::min(sc, sd)) > eps) return true;
    }
  }
  return false;
}

// Sorted values grouped into clusters no wider than eps: each cluster's least and greatest value.
void Cluster(std::vector<double> values, double eps, std::vector<double>* lo,
             std::vector<double>* hi) {
  std::sort(values.begin(), values.end());
  lo->clear();
  hi->clear();
  for (double x : values) {
    if (lo->empty() || x > lo->back() + eps) {
      lo->push_back(x);
      hi->push_back(x);
    } else {
      hi->back() = x;
    }
  }
}

// Whether the pieces cover the rectangle `cell` up to slivers thinner than eps (convex
// remainders, at most a bounded number of them).
bool CellCovered(const Vec2& lo, const Vec2& hi, const std::vector<Piece2>& pieces, double eps) {
  std::vector<Poly2> rest = {{lo, Vec2(hi.x, lo.y), hi, Vec2(lo.x, hi.y)}};
  for (const Piece2& p : pieces) {
    if (!(p.lo.x < hi.x - eps && p.hi.x > lo.x + eps && p.lo.y < hi.y - eps && p.hi.y > lo.y + eps))
      continue;
    std::vector<Poly2> next;
    for (Poly2& r : rest) {
      Poly2 inside = std::move(r);
      for (size_t k = 0; k < p.poly.size() && inside.size() >= 3; ++k) {
        const Vec2& a = p.poly[k];
        const Vec2& b = p.poly[(k + 1) % p.poly.size()];
        Poly2 outside = ClipHalfPlane(inside, a, b, /*keep_left=*/false);
        if (!Negligible(outside, eps)) next.push_back(std::move(outside));
        inside = ClipHalfPlane(inside, a, b, /*keep_left=*/true);
      }
    }
    rest = std::move(next);
    if (rest.empty()) return true;
    if (rest.size() > 64) return false;  // bounded work; not covered is the safe answer
  }
  return rest.empty();
}

struct Rect2 {
  double u0, u1, v0, v1;
};

// The greedy rectangles of one group (pieces in the group's frame), see FuseCoplanarOccluders.
std::vector<Rect2> GroupRectangles(const std::vector<Piece2>& pieces, double eps,
                                   const OccluderFusionOptions& options) {
  std::vector<double> us, vs, ulo, uhi, vlo, vhi;
  for (const Piece2& p : pieces)
    for (const Vec2& q : p.poly) {
      us.push_back(q.x);
      vs.push_back(q.y);
    }
  Cluster(us, eps, &ulo, &uhi);
  Cluster(vs, eps, &vlo, &vhi);
  std::vector<Rect2> rects;
  if (ulo.size() < 2 || vlo.size() < 2 || ulo.size() > options.max_coordinates ||
      vlo.size() > options.max_coordinates)
    return rects;
  // Cell (i, j) spans [uhi[i], ulo[i+1]] × [vhi[j], vlo[j+1]] (shrunk to the clusters' inner
  // values, so that it lies inside whatever covers it).
  const size_t nu = ulo.size() - 1, nv = vlo.size() - 1;
  std::vector<char> covered(nu * nv), chosen(nu * nv, 0);
  for (size_t i = 0; i < nu; ++i)
    for (size_t j = 0; j < nv; ++j)
      covered[i * nv + j] =
          CellCovered(Vec2(uhi[i], vhi[j]), Vec2(ulo[i + 1], vlo[j + 1]), pieces, eps);
  std::vector<char> column(nv);
  std::vector<uint32_t> fresh(nv);
  while (rects.size() < options.max_rectangles) {
    // The largest covered rectangle of cells holding a cell no chosen rectangle holds: for each
    // column range, the runs of rows covered across it. It is maximal: extending it would keep
    // that cell and grow. Ties go to the first found (deterministic).
    double best = 0;
    size_t bi0 = 0, bi1 = 0, bj0 = 0, bj1 = 0;
    for (size_t i0 = 0; i0 < nu; ++i0) {
      std::fill(column.begin(), column.end(), 1);
      std::fill(fresh.begin(), fresh.end(), 0);
      for (size_t i1 = i0; i1 < nu; ++i1) {
        for (size_t j = 0; j < nv; ++j) {
          column[j] &= covered[i1 * nv + j];
          fresh[j] += covered[i1 * nv + j] && !chosen[i1 * nv + j];
        }
        const double width = ulo[i1 + 1] - uhi[i0];
        for (size_t j = 0; j < nv;) {
          if (!column[j]) {
            ++j;
            continue;
          }
          const size_t j0 = j;
          uint32_t n_fresh = 0;
          for (; j < nv && column[j]; ++j) n_fresh += fresh[j];
          const double area = width * (vlo[j] - vhi[j0]);
          if (n_fresh > 0 && area > best) {
            best = area;
            bi0 = i0, bi1 = i1, bj0 = j0, bj1 = j - 1;
          }
        }
      }
    }
    if (!(best > 0)) break;
    for (size_t i = bi0; i <= bi1; ++i)
      for (size_t j = bj0; j <= bj1; ++j) chosen[i * nv + j] = 1;
    rects.push_back({uhi[bi0], ulo[bi1 + 1], vhi[bj0], vlo[bj1 + 1]});
  }
  return rects;
}

}  // namespace

std::vector<OccluderCandidate> FuseCoplanarOccluders(const std::vector<OccluderCandidate>& in,
                                                     double eps,
                                                     const OccluderFusionOptions& options,
                                                     std::vector<std::vector<uint32_t>>* groups) {
  // Buckets of (nearly) one plane, either orientation: the unit normal with its largest
  // component made positive, rounded, and the rounded offset.
  std::vector<Vec3> normal(in.size(), Vec3(0.0));
  std::map<std::tuple<long long, long long, long long, long long>, std::vector<uint32_t>> buckets;
  for (uint32_t i = 0; i < in.size(); ++i) {
    double area;
    if (!CandidateNormalArea(in[i], &normal[i], &area)) continue;
    Vec3& n = normal[i];
    const Vec3 a = glm::abs(n);
    const int k = a.x >= a.y && a.x >= a.z ? 0 : (a.y >= a.z ? 1 : 2);
    if (n[k] < 0) n = -n;
    const double d = Dot(n, in[i].vertices[0]);
    const double q = 1e-6;
    buckets[std::make_tuple(std::llround(n.x / q), std::llround(n.y / q), std::llround(n.z / q),
                            std::llround(d / std::max(q, 100 * eps)))]
        .push_back(i);
  }
  std::vector<char> keep(in.size(), 1);
  struct Fused {
    uint32_t first;  // the group's first input candidate
    std::vector<Vec3> vertices;
    Vec3 normal;
    double area;
    std::vector<uint32_t> members;
  };
  std::vector<Fused> fused;
  for (auto& [key, members] : buckets) {
    if (members.size() < 2) continue;
    // The bucket's plane and frame: the first piece's normal N, U ⊥ N, V = N × U.
    const Vec3 n = normal[members[0]];
    const Vec3 origin = n * Dot(n, in[members[0]].vertices[0]);  // the plane's point nearest 0
    const Vec3 a = glm::abs(n);
    const Vec3 axis =
        a.x <= a.y && a.x <= a.z ? Vec3(1, 0, 0) : (a.y <= a.z ? Vec3(0, 1, 0) : Vec3(0, 0, 1));
    const Vec3 u_axis = Normalize(axis - n * Dot(n, axis));
    const Vec3 v_axis = Cross(n, u_axis);
    std::vector<Piece2> pieces;
    for (uint32_t i : members) {
      Piece2 p;
      p.index = i;
      bool in_plane = true;
      for (const Vec3& x : in[i].vertices) {
        const Vec3 r = x - origin;
        in_plane &= std::abs(Dot(n, r)) <= eps;
        p.poly.push_back(Vec2(Dot(u_axis, r), Dot(v_axis, r)));
      }
      if (!in_plane) continue;
      if (SignedArea2(p.poly) < 0) std::reverse(p.poly.begin(), p.poly.end());
      Bounds2(&p);
      pieces.push_back(std::move(p));
    }
    if (pieces.size() < 2) continue;
    // Pieces touching along edges, joined (union–find; a sweep along u finds the pairs).
    std::vector<size_t> parent(pieces.size());
    std::iota(parent.begin(), parent.end(), size_t(0));
    const auto find = [&](size_t x) {
      while (parent[x] != x) x = parent[x] = parent[parent[x]];
      return x;
    };
    std::vector<size_t> order(pieces.size());
    std::iota(order.begin(), order.end(), size_t(0));
    std::sort(order.begin(), order.end(), [&](size_t l, size_t r) {
      return pieces[l].lo.x != pieces[r].lo.x ? pieces[l].lo.x < pieces[r].lo.x : l < r;
    });
    for (size_t x = 0; x < order.size(); ++x) {
      const Piece2& p = pieces[order[x]];
      for (size_t y = x + 1; y < order.size() && pieces[order[y]].lo.x <= p.hi.x + eps; ++y) {
        const Piece2& q = pieces[order[y]];
        if (q.lo.y > p.hi.y + eps || p.lo.y > q.hi.y + eps) continue;
        if (find(order[x]) == find(order[y])) continue;
        if (TouchAlongEdges(p.poly, q.poly, eps)) parent[find(order[x])] = find(order[y]);
      }
    }
    std::map<size_t, std::vector<size_t>> by_root;  // pieces are in input order
    for (size_t x = 0; x < pieces.size(); ++x) by_root[find(x)].push_back(x);
    for (auto& [root, group] : by_root) {
      if (group.size() < 2 || group.size() > options.max_pieces) continue;
      // The group's frame: u along the edge direction (up to quarter turns) with the greatest
      // total length, so that the rectangles follow the walls' own axes.
      std::vector<std::pair<Vec2, double>> dirs;  // folded unit direction, length
      for (size_t x : group) {
        const Poly2& poly = pieces[x].poly;
        for (size_t k = 0; k < poly.size(); ++k) {
          Vec2 e = poly[(k + 1) % poly.size()] - poly[k];
          const double len = glm::length(e);
          if (!(len > eps)) continue;
          e /= len;
          while (!(e.x > 0 && e.y >= 0)) e = Vec2(e.y, -e.x);  // a quarter turn clockwise
          dirs.emplace_back(e, len);
        }
      }
      Vec2 dir(1, 0);
      double best_length = 0;
      for (const auto& candidate : dirs) {
        const Vec2& d = candidate.first;
        double total = 0;
        for (const auto& [e, len] : dirs) total += std::abs(Cross2(d, e)) <= 1e-9 ? len : 0;
        if (total > best_length) best_length = total, dir = d;
      }
      const auto to_group = [&](const Vec2& p) {
        return Vec2(dir.x * p.x + dir.y * p.y, -dir.y * p.x + dir.x * p.y);
      };
      std::vector<Piece2> local;
      for (size_t x : group) {
        Piece2 p = pieces[x];
        for (Vec2& q : p.poly) q = to_group(q);
        Bounds2(&p);
        local.push_back(std::move(p));
      }
      const std::vector<Rect2> rects = GroupRectangles(local, eps, options);
      if (rects.empty()) continue;
      std::vector<uint32_t> group_members;
      for (const Piece2& p : local) group_members.push_back(p.index);
      std::sort(group_members.begin(), group_members.end());
      for (const Piece2& p : local)
        for (const Rect2& r : rects)
          if (p.lo.x >= r.u0 - eps && p.hi.x <= r.u1 + eps && p.lo.y >= r.v0 - eps &&
              p.hi.y <= r.v1 + eps)
            keep[p.index] = 0;
      const auto to_world = [&](double gu, double gv) {
        const double bu = dir.x * gu - dir.y * gv, bv = dir.y * gu + dir.x * gv;
        return origin + bu * u_axis + bv * v_axis;
      };
      for (const Rect2& r : rects) {
        Fused f;
        f.first = group_members[0];
        f.vertices = {to_world(r.u0, r.v0), to_world(r.u1, r.v0), to_world(r.u1, r.v1),
                      to_world(r.u0, r.v1)};
        f.normal = n;
        f.area = (r.u1 - r.u0) * (r.v1 - r.v0);
        f.members = group_members;
        fused.push_back(std::move(f));
      }
    }
  }
  // Groups in the order of their first piece (stable: a group's rectangles stay in order).
  std::stable_sort(fused.begin(), fused.end(),
                   [](const Fused& l, const Fused& r) { return l.first < r.first; });
  std::vector<OccluderCandidate> out;
  if (groups) groups->clear();
  for (uint32_t i = 0; i < in.size(); ++i) {
    if (!keep[i]) continue;
    OccluderCandidate c = in[i];
    c.id = uint32_t(out.size());
    out.push_back(std::move(c));
    if (groups) groups->push_back({i});
  }
  for (Fused& f : fused)
    AppendCandidate(std::move(f.vertices), f.normal, f.area, std::move(f.members), &out, groups);
  return out;
}

namespace {

// Whether p lies on convex planar `poly` (unit normal n) within eps.
bool OnConvexPolygon(const std::vector<Vec3>& poly, const Vec3& n, const Vec3& p, double eps) {
  if (std::abs(Dot(n, p - poly[0])) > eps) return false;
  for (size_t k = 0; k < poly.size(); ++k) {
    const Vec3& a = poly[k];
    const Vec3 e = poly[(k + 1) % poly.size()] - a;
    const double len = Length(e);
    if (!(len > 0)) continue;
    if (Dot(Cross(e, p - a), n) < -eps * len) return false;
  }
  return true;
}

// Whether `poly` is convex about n (straight angles allowed) and counter-clockwise.
bool ConvexAbout(const std::vector<Vec3>& poly, const Vec3& n) {
  const size_t m = poly.size();
  for (size_t i = 0; i < m; ++i) {
    const Vec3& prev = poly[(i + m - 1) % m];
    const Vec3& cur = poly[i];
    const Vec3& next = poly[(i + 1) % m];
    const double scale = Length(cur - prev) * Length(next - cur);
    if (Dot(Cross(cur - prev, next - cur), n) < -1e-12 * scale) return false;
  }
  return true;
}

}  // namespace

bool ExtendIntoUmbra(std::vector<Vec3>* occluder, const std::vector<Vec3>& other,
                     const ConvexPolytope& other_umbra, double eps, double margin,
                     double max_length) {
  OccluderCandidate c, o;
  c.vertices = *occluder;
  o.vertices = other;
  Vec3 n, n_other;
  double area;
  if (!CandidateNormalArea(c, &n, &area) || !CandidateNormalArea(o, &n_other, &area)) return false;
  if (Dot(NewellNormal(other), n_other) < 0) n_other = -n_other;
  std::vector<Vec3> poly = *occluder;
  if (Dot(NewellNormal(poly), n) < 0) n = -n;  // poly counter-clockwise about n
  bool extended = false;
  for (size_t k = 0; k < poly.size(); ++k) {
    const Vec3 a = poly[k];
    const Vec3 b = poly[(k + 1) % poly.size()];
    const Vec3 e = b - a;
    const double len = Length(e);
    if (!(len > 0) || !OnConvexPolygon(other, n_other, a, eps) ||
        !OnConvexPolygon(other, n_other, b, eps))
      continue;
    const Vec3 t = Normalize(Cross(e, n));  // outward: the polygon is to the left of a→b
    for (int halving = 0; halving < 8; ++halving) {
      const double l = max_length / double(1 << halving);
      const Vec3 far_a = a + l * t + 0.02 * e, far_b = b + l * t - 0.02 * e;
      if (!(MinEval(other_umbra, far_a) > margin && MinEval(other_umbra, far_b) > margin)) continue;
      std::vector<Vec3> next(poly.begin(), poly.begin() + std::ptrdiff_t(k + 1));
      next.push_back(far_a);
      next.push_back(far_b);
      next.insert(next.end(), poly.begin() + std::ptrdiff_t(k + 1), poly.end());
      if (ConvexAbout(next, n)) {
        poly = std::move(next);
        k += 2;  // past the new edges
        extended = true;
      }
      break;
    }
  }
  if (extended) *occluder = std::move(poly);
  return extended;
}

}  // namespace beamrad
