#include "formfactor/form_factor.h"

#include <algorithm>
#include <cmath>

#include "beams/check.h"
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
// pa, pb and po are the same piece in the source's parameters (SourceFrame).
struct SourcePiece {
  Vec3 origin, a, b;
  bool triangle;
  double area;
  double po[2] = {0, 0}, pa[2] = {1, 0}, pb[2] = {0, 1};
};

struct SamplerContext {
  Vec3 source_normal, x, n;
  SourceSamplingOptions options;
  uint64_t seed;
  std::vector<SourceSample>* samples;
  const SourceRadiosity* radiosity = nullptr;
  uint64_t counter = 0;
  InsetMap inset;       ///< the edge inset: y ← inset.Apply(y)
  int extra_depth = 0;  ///< splits beyond the rule of every leaf (the penumbra's second pass)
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
  if (!(w > 0)) return;
  ctx.samples->push_back({y, w});
  if (ctx.radiosity)
    ctx.samples->back().radiosity =
        ctx.radiosity->PieceMean(piece.po, piece.pa, piece.pb, piece.triangle);
}

// The four children of a piece, in 3-D and in the parameters alike.
SourcePiece Child(const SourcePiece& p, double sa, double sb, double ka, double kb) {
  SourcePiece c;
  c.origin = p.origin + sa * p.a + sb * p.b;
  c.a = ka * p.a;
  c.b = kb * p.b;
  c.triangle = p.triangle;
  c.area = 0.25 * p.area;
  for (int i = 0; i < 2; ++i) {
    c.po[i] = p.po[i] + sa * p.pa[i] + sb * p.pb[i];
    c.pa[i] = ka * p.pa[i];
    c.pb[i] = kb * p.pb[i];
  }
  return c;
}

void Subdivide(SamplerContext& ctx, const SourcePiece& piece, int depth, int extra) {
  const Vec3 centre = piece.triangle ? piece.origin + (piece.a + piece.b) / 3.0
                                     : piece.origin + 0.5 * (piece.a + piece.b);
  const double r = Length(centre - ctx.x);
  const bool split =
      depth < ctx.options.max_depth &&
      (depth < ctx.options.min_depth || std::sqrt(piece.area) > ctx.options.kappa * r);
  if (!split && extra == 0) {
    EmitSample(ctx, piece);
    return;
  }
  // A leaf of the rule is split `extra` more times (the penumbra's second pass).
  const int next = split ? extra : extra - 1;
  if (piece.triangle) {
    // Midpoint subdivision: three corner triangles and the inverted middle one.
    Subdivide(ctx, Child(piece, 0, 0, 0.5, 0.5), depth + 1, next);
    Subdivide(ctx, Child(piece, 0.5, 0, 0.5, 0.5), depth + 1, next);
    Subdivide(ctx, Child(piece, 0, 0.5, 0.5, 0.5), depth + 1, next);
    Subdivide(ctx, Child(piece, 0.5, 0.5, -0.5, -0.5), depth + 1, next);
  } else {
    Subdivide(ctx, Child(piece, 0, 0, 0.5, 0.5), depth + 1, next);
    Subdivide(ctx, Child(piece, 0.5, 0, 0.5, 0.5), depth + 1, next);
    Subdivide(ctx, Child(piece, 0, 0.5, 0.5, 0.5), depth + 1, next);
    Subdivide(ctx, Child(piece, 0.5, 0.5, 0.5, 0.5), depth + 1, next);
  }
}

}  // namespace

namespace {
void SampleSourceDeeper(const std::vector<Vec3>& polygon, const Vec3& source_normal, const Vec3& x,
                        const Vec3& n, const SourceSamplingOptions& options, uint64_t seed,
                        std::vector<SourceSample>* samples, const SourceRadiosity* radiosity,
                        int extra_depth);

// The source's own constants (edge inset, parallelogram test: a dozen square roots) are the
// same for every receiver of a shot; each thread keeps those of the last source it sampled.
// The memo holds a copy of the vertices and is used only when they are equal: same results.
struct SourceShape {
  std::vector<Vec3> polygon;
  double inset = NAN;
  InsetMap map;
  bool parallelogram = false;
};
const SourceShape& ShapeOf(const std::vector<Vec3>& polygon, double edge_inset) {
  thread_local SourceShape shape;
  if (!(shape.inset == edge_inset) || shape.polygon != polygon) {
    shape.polygon = polygon;
    shape.inset = edge_inset;
    shape.map = MakeInsetMap(polygon, edge_inset);
    shape.parallelogram = IsParallelogram(polygon);
  }
  return shape;
}
}  // namespace

void SampleSource(const std::vector<Vec3>& polygon, const Vec3& source_normal, const Vec3& x,
                  const Vec3& n, const SourceSamplingOptions& options, uint64_t seed,
                  std::vector<SourceSample>* samples, const SourceRadiosity* radiosity) {
  SampleSourceDeeper(polygon, source_normal, x, n, options, seed, samples, radiosity, 0);
}

namespace {
// SampleSource with every leaf of the subdivision rule split `extra_depth` more times.
void SampleSourceDeeper(const std::vector<Vec3>& polygon, const Vec3& source_normal, const Vec3& x,
                        const Vec3& n, const SourceSamplingOptions& options, uint64_t seed,
                        std::vector<SourceSample>* samples, const SourceRadiosity* radiosity,
                        int extra_depth) {
  samples->clear();
  SamplerContext ctx{source_normal, x, n, options, seed, samples, radiosity, 0, InsetMap()};
  ctx.extra_depth = extra_depth;
  const SourceShape& shape = ShapeOf(polygon, options.edge_inset);
  ctx.inset = shape.map;
  BEAMRAD_CHECK(
      !radiosity || (radiosity->layout() == SourceRadiosity::Layout::kGrid ? shape.parallelogram
                                                                           : polygon.size() == 3),
      "a source radiosity's layout matches its polygon (grid: parallelogram, lattice: "
      "triangle)");
  if (shape.parallelogram) {
    const Vec3 a = polygon[1] - polygon[0], b = polygon[3] - polygon[0];
    Subdivide(ctx, {polygon[0], a, b, false, Length(Cross(a, b))}, 0, ctx.extra_depth);
    return;
  }
  for (size_t i = 1; i + 1 < polygon.size(); ++i) {
    const Vec3 a = polygon[i] - polygon[0], b = polygon[i + 1] - polygon[0];
    const double area = 0.5 * Length(Cross(a, b));
    if (area > 0) Subdivide(ctx, {polygon[0], a, b, true, area}, 0, ctx.extra_depth);
  }
}

// The seed of the penumbra's second pass (SourceSamplingOptions::penumbra_depth).
uint64_t PenumbraSeed(uint64_t seed) {
  return HashCombine(seed, 0x9e4b7a5eull);
}

// The penumbra test of SourceSamplingOptions::penumbra_depth (ALGORITHMS.md §1.1): rays to the
// corners and the centre of the sampled region (the source less its edge inset), fixed points,
// no jitter. True where some get through and some do not. The choice of pass depends on the
// geometry only, never on the jittered samples that then estimate V̂, so neither pass is biased;
// deciding on those samples themselves (the first pass's own disagreement) read a receiver
// that sees a sliver of the source as dark whenever its few samples all missed the sliver.
bool PilotSeesPenumbra(const std::vector<Vec3>& source, const Vec3& source_normal,
                       const Vec3& position, const Vec3& ray_origin, const Vec3& normal,
                       const SourceSamplingOptions& options, const Visibility& visibility,
                       uint32_t source_surface, uint64_t* rays) {
  const InsetMap& map = ShapeOf(source, options.edge_inset).map;
  Vec3 centre(0.0);
  for (const Vec3& y : source) centre += y;
  centre /= double(source.size());
  bool seen = false, hidden = false;
  auto probe = [&](const Vec3& corner) {
    const Vec3 y = map.Apply(corner);
    if (!(Dot(normal, y - position) > 0) || !(Dot(source_normal, position - y) > 0)) return;
    ++*rays;
    (visibility.Occluded(ray_origin, y, source_surface) ? hidden : seen) = true;
  };
  probe(centre);
  for (size_t i = 0; i < source.size() && !(seen && hidden); ++i) probe(source[i]);
  return seen && hidden;
}
}  // namespace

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

namespace {
// What one (receiver, source) estimate traced: the weights of the samples that got through and
// of all, and (kRadiosity) the same sums weighted by the samples' radiosity.
struct TracedSamples {
  double visible = 0, total = 0;
  Rgb shot{0.0}, shot_total{0.0};
};

// The sampling step of SampledVisibleFraction and EstimateShot, written once so that their F are
// bit-identical: the penumbra's pass choice (SourceSamplingOptions::penumbra_depth: a finer set
// where the fixed pilot rays disagree, or, penumbra_pilot false, where the first set's own rays
// do), the samples, and their rays. With `visibility` null every sample is visible (no pilot, no
// rays). kRadiosity: the samples carry `radiosity` (null otherwise) and the radiosity-weighted
// sums are kept; `fallback` is the radiosity of the one centroid sample of a source whose
// jittered samples all fell behind the receiver's plane.
template <bool kRadiosity>
TracedSamples SampleAndTrace(const std::vector<Vec3>& source, const Vec3& source_normal,
                             const Vec3& position, const Vec3& ray_origin, const Vec3& normal,
                             const SourceSamplingOptions& options, uint64_t seed,
                             const Visibility* visibility, uint32_t source_surface,
                             const SourceRadiosity* radiosity, const Rgb& fallback,
                             std::vector<SourceSample>* samples, uint64_t* rays) {
  const bool pilot = visibility && options.penumbra_depth > 0 && options.penumbra_pilot;
  if (pilot && PilotSeesPenumbra(source, source_normal, position, ray_origin, normal, options,
                                 *visibility, source_surface, rays))
    SampleSourceDeeper(source, source_normal, position, normal, options, PenumbraSeed(seed),
                       samples, radiosity, options.penumbra_depth);
  else
    SampleSource(source, source_normal, position, normal, options, seed, samples, radiosity);
  if (samples->empty()) {
    // Every jittered sample fell behind the receiver's plane (a source cut by
    // it): aim one ray at the centroid of the visible part instead.
    const std::vector<Vec3> clipped = ClipPolygonToHalfSpace(source, position, normal);
    samples->push_back({PolygonCentroidOfVertices(clipped), 1.0, fallback});
  }
  TracedSamples t;
  auto trace = [&] {
    t = TracedSamples();
    for (const SourceSample& s : *samples) {
      t.total += s.weight;
      Rgb weighted(0.0);
      if constexpr (kRadiosity) {
        weighted = s.radiosity * s.weight;
        t.shot_total += weighted;
      }
      if (!visibility || !visibility->Occluded(ray_origin, s.position, source_surface)) {
        t.visible += s.weight;
        if constexpr (kRadiosity) t.shot += weighted;
      }
    }
    if (visibility) *rays += samples->size();
  };
  trace();
  if (!pilot && visibility && options.penumbra_depth > 0 && t.visible > 0 && t.visible < t.total) {
    SampleSourceDeeper(source, source_normal, position, normal, options, PenumbraSeed(seed),
                       samples, radiosity, options.penumbra_depth);
    trace();
  }
  return t;
}
}  // namespace

double SampledVisibleFraction(const std::vector<Vec3>& source, const Vec3& source_normal,
                              const Vec3& position, const Vec3& ray_origin, const Vec3& normal,
                              const SourceSamplingOptions& options, uint64_t seed,
                              const Visibility& visibility, uint32_t source_surface,
                              std::vector<SourceSample>* samples, uint64_t* rays) {
  const TracedSamples t =
      SampleAndTrace<false>(source, source_normal, position, ray_origin, normal, options, seed,
                            &visibility, source_surface, nullptr, Rgb(0.0), samples, rays);
  return t.visible > 0 ? t.visible / t.total : 0.0;
}

double EstimateFormFactor(const Vec3& position, const Vec3& ray_origin, const Vec3& normal,
                          const std::vector<Vec3>& source, const Vec3& source_centroid,
                          const Vec3& source_normal, const SourceSamplingOptions& options,
                          uint64_t seed, const Visibility& visibility, uint32_t source_surface,
                          std::vector<SourceSample>* samples, uint64_t* rays) {
  if (!SourceFacesReceiver(position, normal, source, source_centroid, source_normal)) return 0.0;
  const double fraction =
      SampledVisibleFraction(source, source_normal, position, ray_origin, normal, options, seed,
                             visibility, source_surface, samples, rays);
  // Lambert's exact unoccluded value (an atan2 per source edge) only when some ray got through:
  // in shadow-heavy scenes most vertex-shots are wholly blocked, and F = 0 needs no more work.
  if (!(fraction > 0)) return 0.0;
  const double unoccluded = PointToPolygonFormFactor(position, normal, source);
  if (!(unoccluded > 0)) return 0.0;
  return unoccluded * fraction;
}

bool SourceFrame(const std::vector<Vec3>& polygon, Vec3* origin, Vec3* a, Vec3* b, bool* triangle) {
  if (polygon.size() == 3) {
    *triangle = true;
  } else if (IsParallelogram(polygon)) {
    *triangle = false;
  } else {
    return false;
  }
  *origin = polygon[0];
  *a = polygon[1] - polygon[0];
  *b = (*triangle ? polygon[2] : polygon[3]) - polygon[0];
  return true;
}

SourceRadiosity::SourceRadiosity(Layout layout, int na, int nb, std::vector<Rgb> cells)
    : layout_(layout), na_(na), nb_(nb), cells_(std::move(cells)) {
  BEAMRAD_CHECK(na > 0 && nb > 0, "a source radiosity has cells");
  if (layout_ == Layout::kTriangle) {
    BEAMRAD_CHECK(na == nb && cells_.size() == size_t(2 * na * na),
                  "a triangle source radiosity has 2 k² slots");
    return;
  }
  BEAMRAD_CHECK(cells_.size() == size_t(na) * size_t(nb),
                "a grid source radiosity has na·nb cells");
  // prefix_[j (na+1) + i] = Σ of the cells (i', j') with i' < i and j' < j.
  prefix_.assign(size_t(na + 1) * size_t(nb + 1), Rgb(0.0));
  for (int j = 0; j < nb; ++j) {
    Rgb row(0.0);
    for (int i = 0; i < na; ++i) {
      row += cells_[size_t(j) * na + i];
      prefix_[size_t(j + 1) * (na + 1) + (i + 1)] = prefix_[size_t(j) * (na + 1) + (i + 1)] + row;
    }
  }
}

int SourceRadiosity::GridCellAt(int na, int nb, double alpha, double beta) {
  const int i = std::clamp(int(std::floor(alpha * na)), 0, na - 1);
  const int j = std::clamp(int(std::floor(beta * nb)), 0, nb - 1);
  return j * na + i;
}

int SourceRadiosity::TriangleCellAt(int k, double alpha, double beta) {
  const double x = alpha * k, y = beta * k;
  const int i = std::clamp(int(std::floor(x)), 0, k - 1);
  int j = std::clamp(int(std::floor(y)), 0, k - 1);
  if (i + j > k - 1) j = k - 1 - i;  // rounding put the point just outside the triangle
  const bool down = i + j + 1 < k && (x - i) + (y - j) > 1;
  return TriangleCell(k, i, j, down);
}

Rgb SourceRadiosity::GridIntegral(double x, double y) const {
  x = std::clamp(x, 0.0, double(na_));
  y = std::clamp(y, 0.0, double(nb_));
  const int i = std::min(int(x), na_ - 1), j = std::min(int(y), nb_ - 1);
  const double fx = x - i, fy = y - j;
  const size_t row = size_t(na_ + 1);
  const Rgb& p00 = prefix_[j * row + i];
  const Rgb& p10 = prefix_[j * row + i + 1];
  const Rgb& p01 = prefix_[(j + 1) * row + i];
  return p00 + (p10 - p00) * fx + (p01 - p00) * fy + cells_[size_t(j) * na_ + i] * (fx * fy);
}

Rgb SourceRadiosity::PieceMean(const double o[2], const double a[2], const double b[2],
                               bool triangle) const {
  Rgb mean(0.0);
  if (layout_ == Layout::kGrid) {
    // The grid's pieces are the parameter rectangle's dyadic cells: exact from the table.
    const double x0 = std::min(o[0], o[0] + a[0] + b[0]) * na_;
    const double x1 = std::max(o[0], o[0] + a[0] + b[0]) * na_;
    const double y0 = std::min(o[1], o[1] + a[1] + b[1]) * nb_;
    const double y1 = std::max(o[1], o[1] + a[1] + b[1]) * nb_;
    const double area = (x1 - x0) * (y1 - y0);
    if (!(area > 0))
      return cells_[size_t(GridCellAt(na_, nb_, 0.5 * (x0 + x1) / na_, 0.5 * (y0 + y1) / nb_))];
    mean = (GridIntegral(x1, y1) - GridIntegral(x0, y1) - GridIntegral(x1, y0) +
            GridIntegral(x0, y0)) /
           area;
  } else {
    // The mean of the centroids of the piece's own m-lattice, m ≥ 2 k × the piece's size.
    const double size = std::max(std::hypot(a[0], a[1]), std::hypot(b[0], b[1]));
    const int m = std::clamp(int(std::ceil(2 * na_ * size - 1e-9)), 1, 64);
    int count = 0;
    auto add = [&](double s, double t) {
      const double alpha = o[0] + (s * a[0] + t * b[0]) / m;
      const double beta = o[1] + (s * a[1] + t * b[1]) / m;
      mean += cells_[size_t(TriangleCellAt(na_, alpha, beta))];
      ++count;
    };
    for (int j = 0; j < m; ++j) {
      for (int i = 0; i < m; ++i) {
        if (triangle && i + j >= m) break;
        add(i + 1.0 / 3, j + 1.0 / 3);
        if (triangle && i + j + 1 < m) add(i + 2.0 / 3, j + 2.0 / 3);
        if (!triangle) add(i + 2.0 / 3, j + 2.0 / 3);
      }
    }
    mean /= double(count);
  }
  return Rgb(std::max(mean.r, 0.0), std::max(mean.g, 0.0), std::max(mean.b, 0.0));
}

Rgb UnoccludedShot(const Vec3& position, const Vec3& normal, double unoccluded,
                   const SourceRadiosity& radiosity) {
  Rgb sum = radiosity.mean * unoccluded;
  for (size_t e = 0; e < radiosity.element_polygons.size(); ++e) {
    const Rgb deviation = radiosity.element_radiosity[e] - radiosity.mean;
    if (deviation.r == 0 && deviation.g == 0 && deviation.b == 0) continue;
    const Vec3 d = radiosity.element_centroid[e] - position;
    const double r2 = LengthSquared(d), area = radiosity.element_area[e];
    double f = 0;
    if (area > kNearElement * kNearElement * r2) {
      f = PointToPolygonFormFactor(position, normal, radiosity.element_polygons[e]);
    } else {
      const double r = std::sqrt(r2);
      const double cos_x = Dot(normal, d) / r, cos_e = -Dot(radiosity.normal, d) / r;
      if (cos_x > 0 && cos_e > 0) f = cos_x * cos_e * area / (M_PI * r2 + area);
    }
    sum += deviation * f;
  }
  return Rgb(std::max(sum.r, 0.0), std::max(sum.g, 0.0), std::max(sum.b, 0.0));
}

double EstimateShot(const Vec3& position, const Vec3& ray_origin, const Vec3& normal,
                    const std::vector<Vec3>& source, const Vec3& source_centroid,
                    const Vec3& source_normal, const SourceSamplingOptions& options, uint64_t seed,
                    const Visibility* visibility, uint32_t source_surface,
                    const SourceRadiosity& radiosity, const Rgb& fallback,
                    std::vector<SourceSample>* samples, uint64_t* rays, Rgb* irradiance) {
  *irradiance = Rgb(0.0);
  if (!SourceFacesReceiver(position, normal, source, source_centroid, source_normal)) return 0.0;
  // The same passes, sums and order as EstimateFormFactor (SampleAndTrace: F is bit-identical
  // to it); with `visibility` null every sample is visible and no pilot is needed (no penumbra).
  const TracedSamples t =
      SampleAndTrace<true>(source, source_normal, position, ray_origin, normal, options, seed,
                           visibility, source_surface, &radiosity, fallback, samples, rays);
  const double visible = t.visible, total = t.total;
  const Rgb &shot = t.shot, &shot_total = t.shot_total;
  if (!(visible > 0)) return 0.0;
  const double unoccluded = PointToPolygonFormFactor(position, normal, source);
  if (!(unoccluded > 0)) return 0.0;
  const double fraction = visible / total;
  const Rgb exact = UnoccludedShot(position, normal, unoccluded, radiosity);
  for (int c = 0; c < 3; ++c)
    (*irradiance)[c] = exact[c] * (shot_total[c] > 0 ? shot[c] / shot_total[c] : fraction);
  return unoccluded * fraction;
}

bool ElementVertexShares(const Vec3& x, const Vec3& n, const Vec3* polygon, int count, int m,
                         double shares[4]) {
  double sum[4] = {0, 0, 0, 0}, total = 0;
  Vec3 clipped[8], u[8];
  auto cell = [&](const Vec3* corners, size_t corner_count, const double phi[4]) {
    const size_t k = ClipToHalfSpace(corners, corner_count, x, n, clipped);
    const double f = k >= 3 ? LambertFormFactor(x, n, clipped, k, u) : 0.0;
    if (!(f > 0)) return;
    total += f;
    for (int v = 0; v < count; ++v) sum[v] += f * phi[v];
  };
  const Vec3 o = polygon[0];
  if (count == 4) {
    // Parallelogram o + s a + t b; φ = (1−s)(1−t), s(1−t), s t, (1−s) t at the cell's centre.
    const Vec3 a = polygon[1] - o, b = polygon[3] - o;
    for (int j = 0; j < m; ++j)
      for (int i = 0; i < m; ++i) {
        const double s0 = double(i) / m, s1 = double(i + 1) / m;
        const double t0 = double(j) / m, t1 = double(j + 1) / m;
        const Vec3 corners[4] = {o + s0 * a + t0 * b, o + s1 * a + t0 * b, o + s1 * a + t1 * b,
                                 o + s0 * a + t1 * b};
        const double s = 0.5 * (s0 + s1), t = 0.5 * (t0 + t1);
        const double phi[4] = {(1 - s) * (1 - t), s * (1 - t), s * t, (1 - s) * t};
        cell(corners, 4, phi);
      }
  } else {
    // Triangle o + s a + t b (s + t ≤ 1); φ = 1 − s − t, s, t at the cell's centroid.
    const Vec3 a = polygon[1] - o, b = polygon[2] - o;
    auto point = [&](double s, double t) { return o + s * a + t * b; };
    for (int j = 0; j < m; ++j)
      for (int i = 0; i + j < m; ++i) {
        for (int down = 0; down < 2; ++down) {
          if (down && i + j + 1 >= m) continue;
          double s[3], t[3];
          if (!down) {
            s[0] = i, t[0] = j, s[1] = i + 1, t[1] = j, s[2] = i, t[2] = j + 1;
          } else {
            s[0] = i + 1, t[0] = j, s[1] = i + 1, t[1] = j + 1, s[2] = i, t[2] = j + 1;
          }
          const Vec3 corners[3] = {point(s[0] / m, t[0] / m), point(s[1] / m, t[1] / m),
                                   point(s[2] / m, t[2] / m)};
          const double sc = (s[0] + s[1] + s[2]) / (3.0 * m), tc = (t[0] + t[1] + t[2]) / (3.0 * m);
          const double phi[4] = {1 - sc - tc, sc, tc, 0};
          cell(corners, 3, phi);
        }
      }
  }
  if (!(total > 0)) return false;
  for (int v = 0; v < count; ++v) shares[v] = sum[v] / total;
  return true;
}

}  // namespace beamrad
