#include "transport/solver.h"

#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

#include "beams/check.h"
#include "scene/polygon.h"
#include "transport/luminaires.h"
#include "util/timer.h"

namespace beamrad {
namespace {

Rgb Multiply(const Rgb& a, const Rgb& b) {
  return a * b;
}

}  // namespace

ProgressiveSolver::ProgressiveSolver(const Scene& scene, const Mesh& mesh,
                                     const Visibility& visibility, const SolverOptions& options)
    : scene_(scene), mesh_(mesh), visibility_(visibility), options_(options) {
  const size_t vertex_count = mesh.vertices.size();
  vertex_reflectance_.resize(vertex_count);
  vertex_emission_.resize(vertex_count);
  vertex_normal_.resize(vertex_count);
  for (size_t v = 0; v < vertex_count; ++v) {
    const Surface& s = scene.surfaces[mesh.vertices[v].surface];
    const Material& m = scene.materials[s.material];
    vertex_reflectance_[v] = m.reflectance;
    vertex_emission_[v] = m.Exitance();
    vertex_normal_[v] = s.normal;
  }
  vertex_area_.assign(vertex_count, 0.0);
  for (const Element& e : mesh.elements)
    for (int k = 0; k < e.count; ++k) vertex_area_[e.v[k]] += e.area / e.count;
  direct_.assign(vertex_count, Rgb(0.0));
  indirect_.assign(vertex_count, Rgb(0.0));
  form_factor_.assign(vertex_count, 0.0);

  shot_reflected_.assign(vertex_count, Rgb(0.0));
  shot_irradiance_.assign(vertex_count, Rgb(0.0));
  element_unshot_.assign(mesh.elements.size(), Rgb(0.0));
  element_gathered_.assign(mesh.elements.size(), Rgb(0.0));
  centroid_irradiance_.assign(mesh.elements.size(), Rgb(-1.0));
  element_offset_.assign(mesh.elements.size(), Rgb(0.0));
  centroid_origin_.resize(mesh.elements.size());
  {
    // The centroid (the vertex mean, for triangles and parallelograms alike), nudged by the ray
    // epsilon along the normal as the vertices are; it lies inside its element, so no nudge
    // along the surface is needed.
    const double nudge = RayEpsilon(scene);
    for (size_t e = 0; e < mesh.elements.size(); ++e) {
      const Element& el = mesh.elements[e];
      Vec3 c(0.0);
      for (int k = 0; k < el.count; ++k) c += mesh.vertices[el.v[k]].position;
      centroid_origin_[e] = c / double(el.count) + nudge * scene.surfaces[el.surface].normal;
    }
  }

  const size_t patch_count = mesh.patches.size();
  patch_reflectance_.resize(patch_count);
  unshot_emitted_.resize(patch_count);
  patch_reflected_power_.assign(patch_count, Rgb(0.0));
  BuildPatchLayouts();
  for (size_t p = 0; p < patch_count; ++p) {
    const Material& m = scene.materials[scene.surfaces[mesh.patches[p].surface].material];
    patch_reflectance_[p] = m.reflectance;
    unshot_emitted_[p] = m.Exitance();
    emitted_power_ += m.Exitance() * mesh.patches[p].area;
  }
  emitted_luminance_ = Luminance709(emitted_power_);
  back_face_surface_.assign(scene.surfaces.size(), Rgb(0.0));
  probe_offset_ = RayEpsilon(scene);
  probe_length_ = 4 * scene.Bounds().Diagonal() + 1;
}

void ProgressiveSolver::BuildPatchLayouts() {
  // Each element's cell in its patch's SourceRadiosity layout, from the parameters of its
  // vertex centroid; a patch whose elements do not fill the layout's cells one to one is shot
  // uniformly (none such comes out of mesh.cpp: it is a guard, not a case).
  patch_layout_.assign(mesh_.patches.size(), PatchLayout());
  element_cell_.assign(mesh_.elements.size(), -1);
  for (size_t p = 0; p < mesh_.patches.size(); ++p) {
    const Patch& patch = mesh_.patches[p];
    Vec3 origin, a, b;
    bool triangle = false;
    if (patch.element_count < 2 || !SourceFrame(patch.polygon, &origin, &a, &b, &triangle))
      continue;
    const double aa = Dot(a, a), ab = Dot(a, b), bb = Dot(b, b), det = aa * bb - ab * ab;
    if (!(det > 0)) continue;
    auto params = [&](const Vec3& y, double* alpha, double* beta) {
      const Vec3 d = y - origin;
      const double da = Dot(d, a), db = Dot(d, b);
      *alpha = (bb * da - ab * db) / det;
      *beta = (aa * db - ab * da) / det;
    };
    PatchLayout layout;
    const uint32_t first = patch.first_element, count = patch.element_count;
    if (triangle) {
      const int k = int(std::lround(std::sqrt(double(count))));
      if (size_t(k) * size_t(k) != count) continue;
      layout = {1, k, k};
    } else {
      const Element& e = mesh_.elements[first];
      double lo[2] = {INFINITY, INFINITY}, hi[2] = {-INFINITY, -INFINITY};
      for (int i = 0; i < e.count; ++i) {
        double ab_[2];
        params(mesh_.vertices[e.v[i]].position, &ab_[0], &ab_[1]);
        for (int c = 0; c < 2; ++c) {
          lo[c] = std::min(lo[c], ab_[c]);
          hi[c] = std::max(hi[c], ab_[c]);
        }
      }
      if (!(hi[0] > lo[0] && hi[1] > lo[1])) continue;
      const long na = std::lround(1 / (hi[0] - lo[0])), nb = std::lround(1 / (hi[1] - lo[1]));
      if (na < 1 || nb < 1 || size_t(na) * size_t(nb) != count) continue;
      layout = {0, int(na), int(nb)};
    }
    std::vector<char> used(layout.kind == 1 ? 2 * count : count, 0);
    bool ok = true;
    for (uint32_t e = first; e < first + count && ok; ++e) {
      const Element& el = mesh_.elements[e];
      Vec3 c(0.0);
      for (int i = 0; i < el.count; ++i) c += mesh_.vertices[el.v[i]].position;
      double alpha, beta;
      params(c / double(el.count), &alpha, &beta);
      const int cell = layout.kind == 1
                           ? SourceRadiosity::TriangleCellAt(layout.na, alpha, beta)
                           : SourceRadiosity::GridCellAt(layout.na, layout.nb, alpha, beta);
      ok = !used[size_t(cell)];
      used[size_t(cell)] = 1;
      element_cell_[e] = cell;
    }
    if (ok) {
      patch_layout_[p] = layout;
    } else {
      for (uint32_t e = first; e < first + count; ++e) element_cell_[e] = -1;
    }
  }
}

void ProgressiveSolver::ProbeRay(const Vec3& from, const Vec3& dir, double weight,
                                 Probe* probe) const {
  Visibility::RayHit hit;
  if (!visibility_.FirstHit(from, dir, probe_length_, &hit)) {
    probe->escaped += weight;
  } else if (hit.surface != Visibility::kNoSurface && hit.back) {
    probe->back += weight;
    probe->backs.emplace_back(hit.surface, weight);
  } else {
    probe->front += weight;  // a front, or a back end that cannot tell (as if a front)
  }
}

ProgressiveSolver::Probe ProgressiveSolver::ProbeShooter(uint32_t shooter, uint64_t shot_seed,
                                                         uint64_t* rays) const {
  Probe probe;
  const Patch& patch = mesh_.patches[shooter];
  const Vec3 n = scene_.surfaces[patch.surface].normal;
  Vec3 u, w;
  PlaneFrame(n, &u, &w);
  const std::vector<Vec3>& poly = patch.polygon;
  const size_t triangles = poly.size() - 2;  // a fan (patches are convex)
  std::vector<double> cumulative(triangles);
  double total = 0;
  for (size_t t = 0; t < triangles; ++t) {
    total += 0.5 * Length(Cross(poly[t + 1] - poly[0], poly[t + 2] - poly[0]));
    cumulative[t] = total;
  }
  if (!(total > 0)) return probe;
  const uint64_t seed = HashCombine(shot_seed, 0xc105edull);
  for (int k = 0; k < kClosureProbes; ++k) {
    const uint64_t h = HashCombine(seed, uint64_t(k));
    // A stratified point on the shooter (pulled 1e-3 towards its centroid, so
    // it never starts on a neighbour's edge) and a cosine-distributed direction.
    const double pick = HashToUnit(HashMix(h ^ 1)) * total;
    size_t t = 0;
    while (t + 1 < triangles && cumulative[t] < pick) ++t;
    double a = HashToUnit(HashMix(h ^ 2)), b = HashToUnit(HashMix(h ^ 3));
    if (a + b > 1) {
      a = 1 - a;
      b = 1 - b;
    }
    Vec3 y = poly[0] + a * (poly[t + 1] - poly[0]) + b * (poly[t + 2] - poly[0]);
    y = patch.centroid + (1 - 1e-3) * (y - patch.centroid);
    const double u1 = (k + HashToUnit(HashMix(h ^ 4))) / kClosureProbes;  // stratified in cos²θ
    const double phi = 2 * M_PI * HashToUnit(HashMix(h ^ 5));
    const double sin_theta = std::sqrt(u1), cos_theta = std::sqrt(std::max(0.0, 1 - u1));
    const Vec3 dir = sin_theta * (std::cos(phi) * u + std::sin(phi) * w) + cos_theta * n;
    ++*rays;
    ProbeRay(y + probe_offset_ * n, dir, 1.0, &probe);
  }
  return probe;
}

ProgressiveSolver::Probe ProgressiveSolver::ProbeLuminaire(size_t k, uint64_t* rays) const {
  Probe probe;
  const PlacedLuminaire& luminaire = (*luminaires_)[k];
  const uint64_t seed = HashCombine(HashCombine(options_.seed, uint64_t(k)), 0x1a3b17ull);
  for (int i = 0; i < kLuminaireProbes; ++i) {
    const uint64_t h = HashCombine(seed, uint64_t(i));
    // Uniform over the sphere, stratified in z; each ray weighted by the intensity I(ω).
    const double z = 1 - 2 * (i + HashToUnit(HashMix(h ^ 1))) / kLuminaireProbes;
    const double phi = 2 * M_PI * HashToUnit(HashMix(h ^ 2));
    const double r = std::sqrt(std::max(0.0, 1 - z * z));
    const Vec3 dir(r * std::cos(phi), r * std::sin(phi), z);
    const double weight = luminaire.Intensity(dir);
    if (!(weight > 0)) continue;
    ++*rays;
    ProbeRay(luminaire.position + probe_offset_ * dir, dir, weight, &probe);
  }
  return probe;
}

void ProgressiveSolver::BookLost(const Rgb& lost, const Probe& probe) {
  const double lost_weight = probe.back + probe.escaped;
  for (int c = 0; c < 3; ++c) {
    if (!(lost[c] > 0 && probe.back > 0)) {
      escaped_[c] += lost[c];  // nothing met from behind (or rounding): escaped, as ever
      continue;
    }
    const double back = lost[c] * (probe.back / lost_weight);
    back_face_[c] += back;
    escaped_[c] += lost[c] - back;
    for (const auto& [surface, weight] : probe.backs)
      back_face_surface_[surface][c] += back * (weight / probe.back);
  }
}

void ProgressiveSolver::SetLuminaires(const std::vector<PlacedLuminaire>* luminaires) {
  if (stats_.shots > 0) throw std::logic_error("SetLuminaires after the first shot");
  if (luminaires_)
    for (const PlacedLuminaire& l : *luminaires_) emitted_power_ -= l.Power();
  luminaires_ = luminaires;
  if (luminaires_)
    for (const PlacedLuminaire& l : *luminaires_) emitted_power_ += l.Power();
  emitted_luminance_ = Luminance709(emitted_power_);
}

Rgb ProgressiveSolver::LuminairesUnshot() const {
  Rgb unshot(0.0);
  if (luminaires_)
    for (size_t k = size_t(stats_.shots); k < luminaires_->size(); ++k)
      unshot += (*luminaires_)[k].Power();
  return unshot;
}

double ProgressiveSolver::UnshotFraction() const {
  if (!(emitted_luminance_ > 0)) return 0.0;
  double unshot = Luminance709(LuminairesUnshot());
  for (size_t p = 0; p < mesh_.patches.size(); ++p)
    unshot += Luminance709(PatchUnshot(uint32_t(p))) * mesh_.patches[p].area;
  return unshot / emitted_luminance_;
}

uint32_t ProgressiveSolver::SelectShooter() const {
  uint32_t best = 0;
  double best_power = -1;
  for (uint32_t p = 0; p < mesh_.patches.size(); ++p) {
    const double power = Luminance709(PatchUnshot(p)) * mesh_.patches[p].area;
    if (power > best_power) {  // strict: ties go to the lowest index (deterministic)
      best_power = power;
      best = p;
    }
  }
  return best_power > 0 ? best : UINT32_MAX;
}

double ProgressiveSolver::FormFactorAt(const Vec3& position, const Vec3& ray_origin,
                                       const Vec3& normal, uint32_t patch_index,
                                       uint64_t sample_seed, std::vector<SourceSample>* samples,
                                       uint64_t* rays, const Visibility* visibility,
                                       const SourceSamplingOptions* sampling) const {
  const Patch& patch = mesh_.patches[patch_index];
  return EstimateFormFactor(position, ray_origin, normal, patch.polygon, patch.centroid,
                            scene_.surfaces[patch.surface].normal,
                            sampling ? *sampling : options_.sampling, sample_seed,
                            visibility ? *visibility : visibility_, patch.surface, samples, rays);
}

double ProgressiveSolver::VertexFormFactor(uint32_t vertex, uint32_t patch,
                                           uint64_t sample_seed) const {
  std::vector<SourceSample> samples;
  uint64_t rays = 0;
  const MeshVertex& v = mesh_.vertices[vertex];
  if (mesh_.patches[patch].surface == v.surface) return 0.0;
  return FormFactorAt(v.ray_origin, v.ray_origin, vertex_normal_[vertex], patch, sample_seed,
                      &samples, &rays);
}

bool ProgressiveSolver::Shoot() {
  if (Converged()) return false;
  if (options_.max_shots > 0 && stats_.shots >= options_.max_shots) return false;
  if (luminaires_ && stats_.shots < luminaires_->size()) {
    ShootLuminaire(size_t(stats_.shots));
    return true;
  }
  const uint32_t shooter = SelectShooter();
  if (shooter == UINT32_MAX) return false;
  const uint64_t shot = stats_.shots;

  if (culler_) {
    const auto start = std::chrono::steady_clock::now();
    culler_->BeginShot(shooter, shot);
    stats_.time_culling_s += SecondsSince(start);
  }
  const uint64_t shot_seed = HashCombine(options_.seed, shot);
  const Rgb shot_power =
      unshot_emitted_[shooter] * mesh_.patches[shooter].area + patch_reflected_power_[shooter];
  ShotFormFactors(shooter, shot, shot_seed);
  DistributeToVertices(shooter);
  const Rgb booked = GatherToElements();
  Probe probe;
  const Rgb scale = CloseShot(shooter, shot_power, shot_seed, booked, &probe);
  const Rgb received = ReceiveShot(scale);
  BookLost(shot_power - received, probe);  // closed shots: rounding only
  ++stats_.shots;
  return true;
}

std::unique_ptr<SourceRadiosity> ProgressiveSolver::ShooterRadiosity(uint32_t shooter,
                                                                     Rgb* uniform) const {
  // Uniform (the patch mean, shot as F · ΔB): a patch without a layout, or whose elements all
  // carry the same bits (one element, nothing received yet, a furnace).
  const Patch& patch = mesh_.patches[shooter];
  const uint32_t first = patch.first_element, count = patch.element_count;
  *uniform = patch_reflected_power_[shooter] / patch.area;
  const PatchLayout& layout = patch_layout_[shooter];
  if (layout.kind < 0) return nullptr;
  bool same = true;
  for (uint32_t e = first + 1; e < first + count && same; ++e) {
    const Rgb& a = element_unshot_[e];
    const Rgb& b = element_unshot_[first];
    same = a.r == b.r && a.g == b.g && a.b == b.b;
  }
  if (same) {
    *uniform = element_unshot_[first];
    return nullptr;
  }
  std::vector<Rgb> cells(layout.kind == 1 ? 2 * count : count, Rgb(0.0));
  for (uint32_t e = first; e < first + count; ++e)
    cells[size_t(element_cell_[e])] = element_unshot_[e];
  auto radiosity = std::make_unique<SourceRadiosity>(
      layout.kind == 1 ? SourceRadiosity::Layout::kTriangle : SourceRadiosity::Layout::kGrid,
      layout.na, layout.nb, std::move(cells));
  for (uint32_t e = first; e < first + count; ++e) {
    const Element& el = mesh_.elements[e];
    std::vector<Vec3> polygon(el.count);
    for (int k = 0; k < el.count; ++k) polygon[k] = mesh_.vertices[el.v[k]].position;
    radiosity->element_centroid.push_back(PolygonCentroidOfVertices(polygon));
    radiosity->element_polygons.push_back(std::move(polygon));
    radiosity->element_area.push_back(el.area);
    radiosity->element_radiosity.push_back(element_unshot_[e]);
  }
  radiosity->normal = scene_.surfaces[patch.surface].normal;
  radiosity->mean = *uniform;
  return radiosity;
}

void ProgressiveSolver::ShotFormFactors(uint32_t shooter, uint64_t shot, uint64_t shot_seed) {
  // Per-vertex form factors, in parallel; each task writes only its own slots.
  const Patch& patch = mesh_.patches[shooter];
  const auto start = std::chrono::steady_clock::now();
  const Vec3 shooter_normal = scene_.surfaces[patch.surface].normal;
  Rgb uniform(0.0);
  const std::unique_ptr<SourceRadiosity> radiosity = ShooterRadiosity(shooter, &uniform);
  // A shot of emitted light samples the penumbra more finely (kEmitterPenumbraDepth).
  const Rgb emitted = unshot_emitted_[shooter];
  const bool emits = emitted.r > 0 || emitted.g > 0 || emitted.b > 0;
  SourceSamplingOptions sampling = options_.sampling;
  if (emits) sampling.penumbra_depth = std::max(sampling.penumbra_depth, kEmitterPenumbraDepth);
  std::atomic<uint64_t> rays{0}, rejected{0}, hidden{0}, visible{0}, blocked{0};
  tbb::enumerable_thread_specific<std::vector<SourceSample>> scratch;
  const size_t vertex_count = mesh_.vertices.size();
  tbb::parallel_for(
      tbb::blocked_range<size_t>(0, vertex_count, 256),
      [&](const tbb::blocked_range<size_t>& range) {
        std::vector<SourceSample>& samples = scratch.local();
        uint64_t local_rays = 0, local_rejected = 0, local_hidden = 0, local_visible = 0,
                 local_blocked = 0;
        for (size_t v = range.begin(); v != range.end(); ++v) {
          double f = 0;
          Rgb reflected(0.0);
          const MeshVertex& vertex = mesh_.vertices[v];
          if (vertex.surface == patch.surface ||
              !SourceFacesReceiver(vertex.ray_origin, vertex_normal_[v], patch.polygon,
                                   patch.centroid, shooter_normal)) {
            ++local_rejected;  // coplanar with or behind the shooter, or the shooter behind it
          } else {
            const Verdict verdict = culler_ ? culler_->Classify(uint32_t(v)) : Verdict::kUnknown;
            if (verdict == Verdict::kHidden) {
              ++local_hidden;
            } else if (verdict == Verdict::kVisible) {
              ++local_visible;
              // Every ray would get through: V̂ = V̂_ΔB = 1 exactly (EstimateShot).
              f = PointToPolygonFormFactor(vertex.ray_origin, vertex_normal_[v], patch.polygon);
              if (radiosity && f > 0)
                reflected = UnoccludedShot(vertex.ray_origin, vertex_normal_[v], f, *radiosity);
            } else {
              // Evaluated at the nudged point: a vertex exactly on a wall/floor edge
              // would see the adjacent wall edge-on (F = 0); the nudge gives the
              // limit from inside the element, which is what the element represents.
              const uint64_t rays_before = local_rays;
              const Visibility* rays_with = culler_ ? culler_->RayVisibility(uint32_t(v)) : nullptr;
              if (radiosity)
                f = EstimateShot(vertex.ray_origin, vertex.ray_origin, vertex_normal_[v],
                                 patch.polygon, patch.centroid, shooter_normal, sampling,
                                 HashCombine(shot_seed, v), rays_with ? rays_with : &visibility_,
                                 patch.surface, *radiosity, uniform, &samples, &local_rays,
                                 &reflected);
              else
                f = FormFactorAt(vertex.ray_origin, vertex.ray_origin, vertex_normal_[v], shooter,
                                 HashCombine(shot_seed, v), &samples, &local_rays, rays_with,
                                 &sampling);
              if (f == 0 && local_rays > rays_before) ++local_blocked;
            }
          }
          form_factor_[v] = f;
          shot_reflected_[v] = radiosity ? reflected : uniform * f;
        }
        rays += local_rays;
        rejected += local_rejected;
        hidden += local_hidden;
        visible += local_visible;
        blocked += local_blocked;
      });
  stats_.rays_cast += rays;
  stats_.vertex_shots += vertex_count;
  stats_.vertex_shots_rejected += rejected;
  stats_.vertex_shots_hidden += hidden;
  stats_.vertex_shots_visible += visible;
  stats_.vertex_shots_blocked += blocked;

  // §1.1b: a shot of emitted light is also received at the centroids (header comment).
  if (emits) {
    const uint64_t centroid_seed = HashCombine(shot_seed, 0xce177e0dull);
    ShotCentroids([&](size_t e, std::vector<SourceSample>* samples, uint64_t* local_rays) {
      const Element& el = mesh_.elements[e];
      const Vec3& x = centroid_origin_[e];
      const Vec3& n = scene_.surfaces[el.surface].normal;
      if (el.surface == patch.surface ||
          !SourceFacesReceiver(x, n, patch.polygon, patch.centroid, shooter_normal))
        return Rgb(0.0);
      Rgb reflected(0.0);
      const double f =
          radiosity ? EstimateShot(x, x, n, patch.polygon, patch.centroid, shooter_normal, sampling,
                                   HashCombine(centroid_seed, e), &visibility_, patch.surface,
                                   *radiosity, uniform, samples, local_rays, &reflected)
                    : FormFactorAt(x, x, n, shooter, HashCombine(centroid_seed, e), samples,
                                   local_rays, nullptr, &sampling);
      if (!radiosity) reflected = uniform * f;
      return emitted * f + reflected;
    });
  }
  stats_.time_visibility_s += SecondsSince(start);
}

template <typename PointIrradiance>
void ProgressiveSolver::ShotCentroids(PointIrradiance&& point) {
  // Only elements some vertex of which received the shot: the vertex form factors are the same
  // in every cull mode (the culling is exact), so is this choice; the centroids themselves use
  // the scene's rays, never the culler's.
  std::atomic<uint64_t> rays{0}, evaluated{0};
  tbb::enumerable_thread_specific<std::vector<SourceSample>> scratch;
  tbb::parallel_for(tbb::blocked_range<size_t>(0, mesh_.elements.size(), 256),
                    [&](const tbb::blocked_range<size_t>& range) {
                      std::vector<SourceSample>& samples = scratch.local();
                      uint64_t local_rays = 0, local_evaluated = 0;
                      for (size_t e = range.begin(); e != range.end(); ++e) {
                        const Element& el = mesh_.elements[e];
                        bool received = false;
                        for (int k = 0; k < el.count && !received; ++k)
                          received = form_factor_[el.v[k]] > 0;
                        if (!received) {
                          centroid_irradiance_[e] = Rgb(-1.0);
                          continue;
                        }
                        ++local_evaluated;
                        centroid_irradiance_[e] = point(e, &samples, &local_rays);
                      }
                      rays += local_rays;
                      evaluated += local_evaluated;
                    });
  stats_.centroid_rays += rays;  // not in rays_cast: those are the rays the culling decides on
  stats_.centroid_shots += evaluated;
}

Rgb ProgressiveSolver::DistributeToVertices(uint32_t shooter) {
  // Vertex irradiance keeps the emitted (direct) and reflected (indirect) parts of the
  // shooter's unshot radiosity apart; shot_irradiance_ gets their sum (the patch gather).
  const Rgb shot_emitted = unshot_emitted_[shooter];
  const bool has_direct = shot_emitted.r > 0 || shot_emitted.g > 0 || shot_emitted.b > 0;
  for (size_t v = 0; v < mesh_.vertices.size(); ++v) {
    const double f = form_factor_[v];
    BEAMRAD_DCHECK(f >= 0 && std::isfinite(f), "a vertex-to-source form factor is finite and >= 0");
    if (f == 0) {
      shot_irradiance_[v] = Rgb(0.0);
      continue;
    }
    const Rgb& reflected = shot_reflected_[v];
    const Rgb direct = has_direct ? shot_emitted * f : Rgb(0.0);
    if (has_direct) direct_[v] += direct;
    if (reflected.r > 0 || reflected.g > 0 || reflected.b > 0) indirect_[v] += reflected;
    shot_irradiance_[v] = direct + reflected;
  }
  const Patch& patch = mesh_.patches[shooter];
  for (uint32_t e = patch.first_element; e < patch.first_element + patch.element_count; ++e)
    element_unshot_[e] = Rgb(0.0);
  unshot_emitted_[shooter] = Rgb(0.0);
  patch_reflected_power_[shooter] = Rgb(0.0);
  return shot_emitted;
}

Rgb ProgressiveSolver::GatherToElements() {
  // ALGORITHMS.md §1: an element receives the mean of its vertices' irradiance (the exact area
  // mean of the linear / bilinear interpolant), and where an emitter shot reached its centroid
  // (§1.1b) the centroid's part w_c (ΔH_c − mean_v ΔH_v), which stays in element_offset_; a
  // convex combination of values >= 0, so never negative. Fixed order, so any thread count books
  // alike.
  Rgb booked(0.0);
  for (size_t e = 0; e < mesh_.elements.size(); ++e) {
    const Element& el = mesh_.elements[e];
    Rgb sum(0.0);
    for (int k = 0; k < el.count; ++k) sum += shot_irradiance_[el.v[k]];
    Rgb irradiance = sum / double(el.count);
    Rgb& centroid = centroid_irradiance_[e];
    if (centroid.r >= 0) {
      const double weight = el.count == 4 ? 2.0 / 3.0 : 3.0 / 4.0;
      const Rgb part = weight * (centroid - irradiance);
      irradiance += part;
      element_offset_[e] += part;
      centroid = Rgb(-1.0);  // consumed: the next shot evaluates its own
    }
    element_gathered_[e] = irradiance;
    booked += irradiance * el.area;
  }
  return booked;
}

Rgb ProgressiveSolver::CloseShot(uint32_t shooter, const Rgb& shot_power, uint64_t shot_seed,
                                 const Rgb& booked, Probe* probe) {
  // Closure (header comment): a shooter none of whose probes leaves the model delivers all its
  // power, less the share its probes lose on back faces — per channel, since a patch's elements
  // need not carry the same colour.
  uint64_t probe_rays = 0;
  *probe = ProbeShooter(shooter, shot_seed, &probe_rays);
  stats_.closure_rays += probe_rays;
  return ClosureScale(shot_power, booked, *probe);
}

Rgb ProgressiveSolver::ClosureScale(const Rgb& shot_power, const Rgb& booked, const Probe& probe) {
  Rgb scale(1.0);
  const double hits = probe.front + probe.back;
  if (probe.escaped != 0 || !(hits > 0)) return scale;
  const double share = probe.back == 0 ? 1.0 : probe.front / hits;
  bool closes = false;
  for (int c = 0; c < 3; ++c) {
    const double target = shot_power[c] * share;
    if (!(target > 0)) continue;
    if (!(booked[c] > 0) || !(std::fabs(booked[c] / target - 1) < kClosureTolerance))
      return Rgb(1.0);
    scale[c] = target / booked[c];
    closes = true;
  }
  if (!closes) return Rgb(1.0);
  ++stats_.shots_closed;
  for (int c = 0; c < 3; ++c) {
    if (!(shot_power[c] * share > 0)) continue;
    stats_.closure_scale_min = std::min(stats_.closure_scale_min, scale[c]);
    stats_.closure_scale_max = std::max(stats_.closure_scale_max, scale[c]);
  }
  return scale;
}

Rgb ProgressiveSolver::ReceiveShot(const Rgb& scale) {
  // ρ_e E_e becomes the element's unshot radiosity, (1 − ρ_e) E_e A_e is absorbed.
  Rgb received_total(0.0), absorbed_now(0.0);
  for (size_t p = 0; p < mesh_.patches.size(); ++p) {
    const Patch& patch = mesh_.patches[p];
    bool any = false;
    for (uint32_t e = patch.first_element; e < patch.first_element + patch.element_count; ++e) {
      const Rgb& gathered = element_gathered_[e];
      if (gathered.r == 0 && gathered.g == 0 && gathered.b == 0) continue;
      any = true;
      const Rgb irradiance = gathered * scale;
      const Rgb received = irradiance * mesh_.elements[e].area;
      element_unshot_[e] += Multiply(patch_reflectance_[p], irradiance);
      received_total += received;
      absorbed_now += Multiply(Rgb(1.0) - patch_reflectance_[p], received);
    }
    if (any) UpdatePatchPower(uint32_t(p));
  }
  // Energy is never negative: received and absorbed power, per channel.
  for (int c = 0; c < 3; ++c)
    BEAMRAD_CHECK(
        received_total[c] >= 0 && absorbed_now[c] >= 0 && std::isfinite(received_total[c]),
        "received and absorbed power of a shot are finite and >= 0");
  absorbed_ += absorbed_now;
  return received_total;
}

void ProgressiveSolver::UpdatePatchPower(uint32_t p) {
  const Patch& patch = mesh_.patches[p];
  Rgb power(0.0);
  for (uint32_t e = patch.first_element; e < patch.first_element + patch.element_count; ++e)
    power += element_unshot_[e] * mesh_.elements[e].area;
  patch_reflected_power_[p] = power;
}

void ProgressiveSolver::ShootLuminaire(size_t k) {
  // ALGORITHMS.md §8.4: ΔE_v = Σ_k (I(ω_k)/n) cosθ_v,k / r_k² · V(v, y_k), white light of
  // I / kLumensPerWatt W/sr per channel; form_factor_ holds ΔE_v (W/m² per channel).
  // The culler sees the shot through the source volume of the opening (culling.h): kHidden is
  // E = 0 (every sample's ray blocked), kVisible the unoccluded sum, the same arithmetic.
  const PlacedLuminaire& luminaire = (*luminaires_)[k];
  if (culler_) {
    const auto cull_start = std::chrono::steady_clock::now();
    std::vector<Vec3> source;
    LuminaireSourceHull(luminaire, probe_offset_, &source);
    culler_->BeginLuminaireShot(source, stats_.shots);
    stats_.time_culling_s += SecondsSince(cull_start);
  }
  const auto start = std::chrono::steady_clock::now();
  std::atomic<uint64_t> rays{0}, rejected{0}, hidden{0}, visible{0};
  const size_t vertex_count = mesh_.vertices.size();
  tbb::parallel_for(
      tbb::blocked_range<size_t>(0, vertex_count, 256),
      [&](const tbb::blocked_range<size_t>& range) {
        uint64_t local_rays = 0, local_rejected = 0, local_hidden = 0, local_visible = 0;
        for (size_t v = range.begin(); v != range.end(); ++v) {
          const Vec3& x = mesh_.vertices[v].ray_origin;
          const Verdict verdict = culler_ ? culler_->Classify(uint32_t(v)) : Verdict::kUnknown;
          double lux = 0;
          if (verdict == Verdict::kHidden) {
            ++local_hidden;
          } else if (verdict == Verdict::kVisible) {
            ++local_visible;
            uint64_t no_rays = 0;
            lux = LuminaireIlluminance(luminaire, x, x, vertex_normal_[v], options_.sampling.kappa,
                                       nullptr, &no_rays);
          } else {
            const Visibility* rays_with = culler_ ? culler_->RayVisibility(uint32_t(v)) : nullptr;
            const uint64_t before = local_rays;
            lux = LuminaireIlluminance(luminaire, x, x, vertex_normal_[v], options_.sampling.kappa,
                                       rays_with ? rays_with : &visibility_, &local_rays);
            if (local_rays == before) ++local_rejected;
          }
          form_factor_[v] = lux / kLumensPerWatt;
        }
        rays += local_rays;
        rejected += local_rejected;
        hidden += local_hidden;
        visible += local_visible;
      });
  stats_.time_visibility_s += SecondsSince(start);
  stats_.rays_cast += rays;
  stats_.vertex_shots += vertex_count;
  stats_.vertex_shots_rejected += rejected;
  stats_.vertex_shots_hidden += hidden;
  stats_.vertex_shots_visible += visible;
  for (size_t v = 0; v < vertex_count; ++v) {
    if (form_factor_[v] != 0) direct_[v] += Rgb(form_factor_[v]);
    shot_irradiance_[v] = Rgb(form_factor_[v]);
  }
  // §1.1b: the luminaire's light also at the centroids of the elements it reached.
  ShotCentroids([&](size_t e, std::vector<SourceSample>*, uint64_t* local_rays) {
    const Vec3& x = centroid_origin_[e];
    const Vec3& n = scene_.surfaces[mesh_.elements[e].surface].normal;
    return Rgb(LuminaireIlluminance(luminaire, x, x, n, options_.sampling.kappa, &visibility_,
                                    local_rays) /
               kLumensPerWatt);
  });

  // Element gather as in Shoot(), with the irradiance itself in form_factor_, closed as a patch's
  // shot is (header comment): a luminaire inside a closed room loses nothing. (Unscaled, the
  // quadrature of a luminaire 10 cm under a ceiling fell 1.2 % short in a closed box, booked as
  // escaped.)
  const Rgb booked = GatherToElements();
  uint64_t probe_rays = 0;
  const Probe probe = ProbeLuminaire(k, &probe_rays);
  stats_.closure_rays += probe_rays;
  const Rgb received_total = ReceiveShot(ClosureScale(luminaire.Power(), booked, probe));
  BookLost(luminaire.Power() - received_total, probe);
  ++stats_.shots;
}

Rgb ProgressiveSolver::ElementIrradiance(uint32_t e) const {
  const Element& el = mesh_.elements[e];
  Rgb sum(0.0);
  for (int k = 0; k < el.count; ++k) sum += direct_[el.v[k]] + indirect_[el.v[k]];
  return sum / double(el.count) + element_offset_[e];
}

Rgb ProgressiveSolver::ElementReflected(uint32_t e) const {
  return Multiply(patch_reflectance_[mesh_.elements[e].patch], ElementIrradiance(e));
}

Rgb ProgressiveSolver::VertexReflected(uint32_t v) const {
  return Multiply(vertex_reflectance_[v], direct_[v] + indirect_[v]);
}

Rgb ProgressiveSolver::VertexRadiosity(uint32_t v) const {
  return vertex_emission_[v] + VertexReflected(v);
}

Rgb ProgressiveSolver::Ambient() const {
  // §1.3: ambient = Σ ΔB_p A_p / Σ A_p (1 − ρ_p), per channel.
  Rgb unshot_power(0.0), absorbing_area(0.0);
  for (size_t p = 0; p < mesh_.patches.size(); ++p) {
    const double area = mesh_.patches[p].area;
    unshot_power += PatchUnshot(uint32_t(p)) * area;
    absorbing_area += (Rgb(1.0) - patch_reflectance_[p]) * area;
  }
  unshot_power += LuminairesUnshot();
  Rgb ambient(0.0);
  for (int c = 0; c < 3; ++c)
    ambient[c] = absorbing_area[c] > 0 ? unshot_power[c] / absorbing_area[c] : 0.0;
  return ambient;
}

SolverState ProgressiveSolver::State() const {
  SolverState state;
  state.unshot_emitted = unshot_emitted_;
  state.unshot_reflected = element_unshot_;
  state.element_offset = element_offset_;
  state.direct = direct_;
  state.indirect = indirect_;
  state.form_factor = form_factor_;
  state.absorbed = absorbed_;
  state.escaped = escaped_;
  state.back_face = back_face_;
  state.back_face_surface = back_face_surface_;
  state.stats = stats_;
  return state;
}

void ProgressiveSolver::RestoreState(SolverState state) {
  const size_t patches = mesh_.patches.size(), vertices = mesh_.vertices.size();
  if (state.unshot_emitted.size() != patches ||
      state.unshot_reflected.size() != mesh_.elements.size() ||
      state.element_offset.size() != mesh_.elements.size() || state.direct.size() != vertices ||
      state.indirect.size() != vertices || state.form_factor.size() != vertices ||
      state.back_face_surface.size() != scene_.surfaces.size())
    throw std::invalid_argument("solver state does not match the mesh (" + std::to_string(patches) +
                                " patches, " + std::to_string(mesh_.elements.size()) +
                                " elements, " + std::to_string(vertices) + " vertices, " +
                                std::to_string(scene_.surfaces.size()) + " surfaces)");
  unshot_emitted_ = std::move(state.unshot_emitted);
  element_unshot_ = std::move(state.unshot_reflected);
  element_offset_ = std::move(state.element_offset);
  for (uint32_t p = 0; p < patches; ++p) UpdatePatchPower(p);
  direct_ = std::move(state.direct);
  indirect_ = std::move(state.indirect);
  form_factor_ = std::move(state.form_factor);
  absorbed_ = state.absorbed;
  escaped_ = state.escaped;
  back_face_ = state.back_face;
  back_face_surface_ = std::move(state.back_face_surface);
  stats_ = state.stats;
  estimate_shot_ = UINT64_MAX;  // the estimate of the restored state is made afresh
}

EnergyBalance ProgressiveSolver::Energy() const {
  EnergyBalance e;
  e.emitted = emitted_power_;
  e.absorbed = absorbed_;
  e.escaped = escaped_;
  e.back_face = back_face_;
  for (size_t p = 0; p < mesh_.patches.size(); ++p)
    e.unshot += unshot_emitted_[p] * mesh_.patches[p].area + patch_reflected_power_[p];
  e.unshot += LuminairesUnshot();
  return e;
}

}  // namespace beamrad
