#include "formfactor/form_factor.h"

#include <algorithm>
#include <cmath>

#include "visibility/visibility.h"

namespace beamrad {

namespace {

// Sutherland–Hodgman against {y : n·(y − x) ≥ 0}; writes at most 2·count
// (count + 1 for a convex polygon)
// points to `out` and returns how many.
size_t ClipToHalfSpace(const Vec3* polygon, size_t count, const Vec3& x, const Vec3& n, Vec3* out) {
  size_t m = 0;
  for (size_t i = 0; i < count; ++i) {
    const Vec3& a = polygon[i];
    const Vec3& b = polygon[(i + 1) % count];
    const double da = Dot(n, a - x);
    const double db = Dot(n, b - x);
    if (da >= 0) out[m++] = a;
    if ((da >= 0) != (db >= 0)) {
      const double t = da / (da - db);
      out[m++] = a + t * (b - a);
    }
  }
  return m;
}

// §6a on an already clipped polygon: F = (1/2π) Σ β_i n·(u_i × u_{i+1}) / |u_i × u_{i+1}|.
double LambertFormFactor(const Vec3& x, const Vec3& n, const Vec3* clipped, size_t count, Vec3* u) {
  if (count < 3) return 0.0;
  for (size_t i = 0; i < count; ++i) {
    const Vec3 d = clipped[i] - x;
    const double len = Length(d);
    if (!(len > 0)) return 0.0;  // x on the polygon's boundary: measure-zero case
    u[i] = d / len;
  }
  double sum = 0;
  for (size_t i = 0; i < count; ++i) {
    const Vec3& a = u[i];
    const Vec3& b = u[(i + 1) % count];
    const Vec3 c = Cross(a, b);
    const double s = Length(c);
    if (s < 1e-15) continue;  // collinear directions: this edge subtends no angle
    const double beta = std::atan2(s, Dot(a, b));
    sum += beta * Dot(n, c) / s;
  }
  const double f = std::fabs(sum) / (2.0 * M_PI);
  return std::min(f, 1.0);
}

// Patches have 3 or 4 vertices: clip on the stack, no allocation per call.
constexpr size_t kStackVertices = 30;

}  // namespace

std::vector<Vec3> ClipPolygonToHalfSpace(const std::vector<Vec3>& polygon, const Vec3& x,
                                         const Vec3& n) {
  std::vector<Vec3> out(2 * polygon.size());
  out.resize(ClipToHalfSpace(polygon.data(), polygon.size(), x, n, out.data()));
  return out;
}

double PointToPolygonFormFactor(const Vec3& x, const Vec3& n, const std::vector<Vec3>& polygon) {
  const size_t count = polygon.size();
  if (2 * count <= kStackVertices) {
    Vec3 clipped[kStackVertices], u[kStackVertices];
    const size_t m = ClipToHalfSpace(polygon.data(), count, x, n, clipped);
    return LambertFormFactor(x, n, clipped, m, u);
  }
  std::vector<Vec3> clipped(2 * count), u(2 * count);
  const size_t m = ClipToHalfSpace(polygon.data(), count, x, n, clipped.data());
  return LambertFormFactor(x, n, clipped.data(), m, u.data());
}

namespace {

// A piece of the source: a parallelogram origin + s·a + t·b (s, t ∈ [0,1]) or
// the triangle origin + s·a + t·b (s + t ≤ 1).
struct SourcePiece {
  Vec3 origin, a, b;
  bool triangle;
  double area;
};

struct SamplerContext {
  Vec3 source_normal, x, n;
  SourceSamplingOptions options;
  uint64_t seed;
  std::vector<SourceSample>* samples;
  uint64_t counter = 0;
  InsetMap inset;  ///< the edge inset: y ← inset.Apply(y)
};

bool IsParallelogram(const std::vector<Vec3>& p) {
  if (p.size() != 4) return false;
  const Vec3 diag = (p[0] + p[2]) - (p[1] + p[3]);
  const double scale = Length(p[2] - p[0]) + Length(p[3] - p[1]);
  return Length(diag) <= 1e-9 * scale;
}

}  // namespace

// The inset of form_factor.h: each edge moved inwards by `inset` where the shape allows it
// exactly with an affine map (a parallelogram: each pair of opposite edges, along its own
// height; a triangle: a homothety about the incentre), otherwise the uniform shrink about the
// vertex centroid by the nearest edge's distance. Never more than half of a height (slivers).
InsetMap MakeInsetMap(const std::vector<Vec3>& polygon, double inset) {
  InsetMap map;
  if (!(inset > 0) || polygon.size() < 3) return map;
  for (const Vec3& p : polygon) map.centre += p;
  map.centre /= double(polygon.size());
  if (IsParallelogram(polygon)) {
    const Vec3 a = polygon[1] - polygon[0], b = polygon[3] - polygon[0];
    const Vec3 normal = Cross(a, b);
    const double area = Length(normal), la = Length(a), lb = Length(b);
    if (!(area > 0) || !(la > 0) || !(lb > 0) || !std::isfinite(area)) return map;
    // Heights across the a-direction edges (between the two edges parallel to b) and across
    // the b-direction edges.
    const double height_a = area / lb, height_b = area / la;
    const double scale_a = std::max(0.5, 1.0 - 2.0 * inset / height_a);
    const double scale_b = std::max(0.5, 1.0 - 2.0 * inset / height_b);
    const glm::dmat3 basis(a, b, normal / area);
    map.linear = basis * glm::dmat3(Vec3(scale_a, 0, 0), Vec3(0, scale_b, 0), Vec3(0, 0, 1)) *
                 glm::inverse(basis);
    map.identity = false;
    return map;
  }
  if (polygon.size() == 3) {
    const double la = Length(polygon[1] - polygon[2]), lb = Length(polygon[2] - polygon[0]),
                 lc = Length(polygon[0] - polygon[1]);
    const double perimeter = la + lb + lc;
    const double area = Length(Cross(polygon[1] - polygon[0], polygon[2] - polygon[0]));
    if (!(area > 0) || !(perimeter > 0) || !std::isfinite(area)) return map;
    const double inradius = area / perimeter;
    map.centre = (la * polygon[0] + lb * polygon[1] + lc * polygon[2]) / perimeter;  // incentre
    map.linear = glm::dmat3(std::max(0.5, 1.0 - inset / inradius));
    map.identity = false;
    return map;
  }
  double nearest = INFINITY;
  for (size_t i = 0; i < polygon.size(); ++i) {
    const Vec3 e = polygon[(i + 1) % polygon.size()] - polygon[i];
    const double len = Length(e);
    if (!(len > 0)) continue;
    nearest = std::min(nearest, Length(Cross(e, map.centre - polygon[i])) / len);
  }
  if (!(nearest > 0) || !std::isfinite(nearest)) return map;
  map.linear = glm::dmat3(1.0 - std::min(0.5, inset / nearest));
  map.identity = false;
  return map;
}

std::vector<Vec3> SampledRegion(const std::vector<Vec3>& polygon, double edge_inset) {
  const InsetMap map = MakeInsetMap(polygon, edge_inset);
  std::vector<Vec3> out = polygon;
  for (Vec3& v : out) v = map.Apply(v);
  return out;
}

namespace {

void EmitSample(SamplerContext& ctx, const SourcePiece& piece) {
  const uint64_t h = HashCombine(ctx.seed, ctx.counter++);
  double s = HashToUnit(HashMix(h));
  double t = HashToUnit(HashMix(h + 0x632be59bd9b4e019ull));
  if (piece.triangle && s + t > 1.0) {  // fold the square onto the triangle
    s = 1.0 - s;
    t = 1.0 - t;
  }
  Vec3 y = piece.origin + s * piece.a + t * piece.b;
  y = ctx.inset.Apply(y);
  const Vec3 d = y - ctx.x;
  const double r2 = LengthSquared(d);
  if (!(r2 > 0)) return;
  const double r = std::sqrt(r2);
  const double cos_v = Dot(ctx.n, d) / r;
  const double cos_s = -Dot(ctx.source_normal, d) / r;
  if (cos_v <= 0 || cos_s <= 0) return;
  const double w = cos_v * cos_s * piece.area / (M_PI * r2 + piece.area);
  if (w > 0) ctx.samples->push_back({y, w});
}

void Subdivide(SamplerContext& ctx, const SourcePiece& piece, int depth) {
  const Vec3 centre = piece.triangle ? piece.origin + (piece.a + piece.b) / 3.0
                                     : piece.origin + 0.5 * (piece.a + piece.b);
  const double r = Length(centre - ctx.x);
  const bool split =
      depth < ctx.options.max_depth &&
      (depth < ctx.options.min_depth || std::sqrt(piece.area) > ctx.options.kappa * r);
  if (!split) {
    EmitSample(ctx, piece);
    return;
  }
  const Vec3 ha = 0.5 * piece.a, hb = 0.5 * piece.b;
  const double qa = 0.25 * piece.area;
  if (piece.triangle) {
    // Midpoint subdivision: three corner triangles and the inverted middle one.
    Subdivide(ctx, {piece.origin, ha, hb, true, qa}, depth + 1);
    Subdivide(ctx, {piece.origin + ha, ha, hb, true, qa}, depth + 1);
    Subdivide(ctx, {piece.origin + hb, ha, hb, true, qa}, depth + 1);
    Subdivide(ctx, {piece.origin + ha + hb, -ha, -hb, true, qa}, depth + 1);
  } else {
    Subdivide(ctx, {piece.origin, ha, hb, false, qa}, depth + 1);
    Subdivide(ctx, {piece.origin + ha, ha, hb, false, qa}, depth + 1);
    Subdivide(ctx, {piece.origin + hb, ha, hb, false, qa}, depth + 1);
    Subdivide(ctx, {piece.origin + ha + hb, ha, hb, false, qa}, depth + 1);
  }
}

}  // namespace

void SampleSource(const std::vector<Vec3>& polygon, const Vec3& source_normal, const Vec3& x,
                  const Vec3& n, const SourceSamplingOptions& options, uint64_t seed,
                  std::vector<SourceSample>* samples) {
  samples->clear();
  SamplerContext ctx{source_normal, x, n, options, seed, samples, 0, InsetMap()};
  // The source's own constants (edge inset, parallelogram test: a dozen square roots) are the
  // same for every receiver of a shot; each thread keeps those of the last source it sampled.
  // The memo holds a copy of the vertices and is used only when they are equal: same results.
  struct SourceShape {
    std::vector<Vec3> polygon;
    double inset = NAN;
    InsetMap map;
    bool parallelogram = false;
  };
  thread_local SourceShape shape;
  if (!(shape.inset == options.edge_inset) || shape.polygon != polygon) {
    shape.polygon = polygon;
    shape.inset = options.edge_inset;
    shape.map = MakeInsetMap(polygon, options.edge_inset);
    shape.parallelogram = IsParallelogram(polygon);
  }
  ctx.inset = shape.map;
  if (shape.parallelogram) {
    const Vec3 a = polygon[1] - polygon[0], b = polygon[3] - polygon[0];
    Subdivide(ctx, {polygon[0], a, b, false, Length(Cross(a, b))}, 0);
    return;
  }
  for (size_t i = 1; i + 1 < polygon.size(); ++i) {
    const Vec3 a = polygon[i] - polygon[0], b = polygon[i + 1] - polygon[0];
    const double area = 0.5 * Length(Cross(a, b));
    if (area > 0) Subdivide(ctx, {polygon[0], a, b, true, area}, 0);
  }
}

double DiskApproximationFormFactor(const std::vector<Vec3>& polygon, const Vec3& source_normal,
                                   const Vec3& x, const Vec3& n,
                                   const SourceSamplingOptions& options, uint64_t seed) {
  std::vector<SourceSample> samples;
  SampleSource(polygon, source_normal, x, n, options, seed, &samples);
  double f = 0;
  for (const SourceSample& s : samples) f += s.weight;
  return f;
}

bool SourceFacesReceiver(const Vec3& position, const Vec3& normal, const std::vector<Vec3>& source,
                         const Vec3& source_centroid, const Vec3& source_normal) {
  if (Dot(source_normal, position - source_centroid) <= 0) return false;
  for (const Vec3& y : source)
    if (Dot(normal, y - position) > 0) return true;
  return false;
}

double EstimateFormFactor(const Vec3& position, const Vec3& ray_origin, const Vec3& normal,
                          const std::vector<Vec3>& source, const Vec3& source_centroid,
                          const Vec3& source_normal, const SourceSamplingOptions& options,
                          uint64_t seed, const Visibility& visibility, uint32_t source_surface,
                          std::vector<SourceSample>* samples, uint64_t* rays) {
  if (!SourceFacesReceiver(position, normal, source, source_centroid, source_normal)) return 0.0;

  SampleSource(source, source_normal, position, normal, options, seed, samples);
  if (samples->empty()) {
    // Every jittered sample fell behind the receiver's plane (a source cut by
    // it): aim one ray at the centroid of the visible part instead.
    const std::vector<Vec3> clipped = ClipPolygonToHalfSpace(source, position, normal);
    samples->push_back({PolygonCentroidOfVertices(clipped), 1.0});
  }
  double visible = 0, total = 0;
  for (const SourceSample& s : *samples) {
    total += s.weight;
    if (!visibility.Occluded(ray_origin, s.position, source_surface)) visible += s.weight;
  }
  *rays += samples->size();
  // Lambert's exact unoccluded value (an atan2 per source edge) only when some ray got through:
  // in shadow-heavy scenes most vertex-shots are wholly blocked, and F = 0 needs no more work.
  if (!(visible > 0)) return 0.0;
  const double unoccluded = PointToPolygonFormFactor(position, normal, source);
  if (!(unoccluded > 0)) return 0.0;
  return unoccluded * (visible / total);
}

}  // namespace beamrad
