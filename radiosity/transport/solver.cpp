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

  const size_t patch_count = mesh.patches.size();
  patch_reflectance_.resize(patch_count);
  unshot_emitted_.resize(patch_count);
  unshot_reflected_.assign(patch_count, Rgb(0.0));
  for (size_t p = 0; p < patch_count; ++p) {
    const Material& m = scene.materials[scene.surfaces[mesh.patches[p].surface].material];
    patch_reflectance_[p] = m.reflectance;
    unshot_emitted_[p] = m.Exitance();
    emitted_power_ += m.Exitance() * mesh.patches[p].area;
  }
  emitted_luminance_ = Luminance709(emitted_power_);
  gathered_.assign(patch_count, 0.0);
  back_face_surface_.assign(scene.surfaces.size(), Rgb(0.0));
  probe_offset_ = RayEpsilon(scene);
  probe_length_ = 4 * scene.Bounds().Diagonal() + 1;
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
                                       uint64_t* rays, const Visibility* visibility) const {
  const Patch& patch = mesh_.patches[patch_index];
  return EstimateFormFactor(position, ray_origin, normal, patch.polygon, patch.centroid,
                            scene_.surfaces[patch.surface].normal, options_.sampling, sample_seed,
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
  ShotFormFactors(shooter, shot, shot_seed);
  const Rgb shot_radiosity = DistributeToVertices(shooter);
  Probe probe;
  const double scale = GatherToPatches(shooter, shot_seed, &probe);
  ReceiveShot(shooter, shot_radiosity, scale, probe);
  ++stats_.shots;
  return true;
}

void ProgressiveSolver::ShotFormFactors(uint32_t shooter, uint64_t shot, uint64_t shot_seed) {
  // Per-vertex form factors, in parallel; each task writes only its own slots.
  const Patch& patch = mesh_.patches[shooter];
  const auto start = std::chrono::steady_clock::now();
  const Vec3 shooter_normal = scene_.surfaces[patch.surface].normal;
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
              f = PointToPolygonFormFactor(vertex.ray_origin, vertex_normal_[v], patch.polygon);
            } else {
              // Evaluated at the nudged point: a vertex exactly on a wall/floor edge
              // would see the adjacent wall edge-on (F = 0); the nudge gives the
              // limit from inside the element, which is what the element represents.
              const uint64_t rays_before = local_rays;
              const Visibility* rays_with = culler_ ? culler_->RayVisibility(uint32_t(v)) : nullptr;
              f = FormFactorAt(vertex.ray_origin, vertex.ray_origin, vertex_normal_[v], shooter,
                               HashCombine(shot_seed, v), &samples, &local_rays, rays_with);
              if (f == 0 && local_rays > rays_before) ++local_blocked;
            }
          }
          form_factor_[v] = f;
        }
        rays += local_rays;
        rejected += local_rejected;
        hidden += local_hidden;
        visible += local_visible;
        blocked += local_blocked;
      });
  stats_.time_visibility_s += SecondsSince(start);
  stats_.rays_cast += rays;
  stats_.vertex_shots += vertex_count;
  stats_.vertex_shots_rejected += rejected;
  stats_.vertex_shots_hidden += hidden;
  stats_.vertex_shots_visible += visible;
  stats_.vertex_shots_blocked += blocked;
}

Rgb ProgressiveSolver::DistributeToVertices(uint32_t shooter) {
  // Vertex irradiance keeps the emitted (direct) and reflected (indirect) parts of the
  // shooter's unshot radiosity apart.
  const Rgb shot_emitted = unshot_emitted_[shooter];
  const Rgb shot_reflected = unshot_reflected_[shooter];
  const Rgb shot_radiosity = shot_emitted + shot_reflected;
  const bool has_direct = shot_emitted.r > 0 || shot_emitted.g > 0 || shot_emitted.b > 0;
  const bool has_indirect = shot_reflected.r > 0 || shot_reflected.g > 0 || shot_reflected.b > 0;
  for (size_t v = 0; v < mesh_.vertices.size(); ++v) {
    const double f = form_factor_[v];
    BEAMRAD_DCHECK(f >= 0 && std::isfinite(f), "a vertex-to-source form factor is finite and >= 0");
    if (f == 0) continue;
    if (has_direct) direct_[v] += shot_emitted * f;
    if (has_indirect) indirect_[v] += shot_reflected * f;
  }
  unshot_emitted_[shooter] = Rgb(0.0);
  unshot_reflected_[shooter] = Rgb(0.0);
  return shot_radiosity;
}

double ProgressiveSolver::GatherToPatches(uint32_t shooter, uint64_t shot_seed, Probe* probe) {
  // Patch gather in a fixed order (ALGORITHMS.md §1): received irradiance
  // power R_p = A_p ΔB_s Σ_k w_pk F_k; ρ R_p becomes unshot, (1 − ρ) R_p is absorbed.
  const Patch& patch = mesh_.patches[shooter];
  double booked_area = 0;  // Σ_p A_p F̄_p: A_s when the booking closes
  for (size_t p = 0; p < mesh_.patches.size(); ++p) {
    double gathered = 0;
    for (uint32_t k = mesh_.patch_gather_offset[p]; k < mesh_.patch_gather_offset[p + 1]; ++k)
      gathered += mesh_.patch_gather_weight[k] * form_factor_[mesh_.patch_gather_vertex[k]];
    gathered_[p] = gathered;
    booked_area += gathered * mesh_.patches[p].area;
  }
  // Closure (header comment): a shooter none of whose probes leaves the model delivers all its
  // power, less the share its probes lose on back faces.
  uint64_t probe_rays = 0;
  *probe = ProbeShooter(shooter, shot_seed, &probe_rays);
  stats_.closure_rays += probe_rays;
  double scale = 1;
  const double hits = probe->front + probe->back;
  if (booked_area > 0 && probe->escaped == 0 && hits > 0) {
    const double target = probe->back == 0 ? patch.area : patch.area * (probe->front / hits);
    if (std::fabs(booked_area / target - 1) < kClosureTolerance) {
      scale = target / booked_area;
      ++stats_.shots_closed;
      stats_.closure_scale_min = std::min(stats_.closure_scale_min, scale);
      stats_.closure_scale_max = std::max(stats_.closure_scale_max, scale);
    }
  }
  return scale;
}

void ProgressiveSolver::ReceiveShot(uint32_t shooter, const Rgb& shot_radiosity, double scale,
                                    const Probe& probe) {
  const Patch& patch = mesh_.patches[shooter];
  Rgb received_total(0.0), absorbed_now(0.0);
  for (size_t p = 0; p < mesh_.patches.size(); ++p) {
    const double gathered = gathered_[p] * scale;
    if (gathered == 0) continue;
    const Rgb irradiance = shot_radiosity * gathered;
    const Rgb received = irradiance * mesh_.patches[p].area;
    unshot_reflected_[p] += Multiply(patch_reflectance_[p], irradiance);
    received_total += received;
    absorbed_now += Multiply(Rgb(1.0) - patch_reflectance_[p], received);
  }
  // Energy is never negative: received and absorbed power, per channel.
  for (int c = 0; c < 3; ++c)
    BEAMRAD_CHECK(
        received_total[c] >= 0 && absorbed_now[c] >= 0 && std::isfinite(received_total[c]),
        "received and absorbed power of a shot are finite and >= 0");
  absorbed_ += absorbed_now;
  BookLost(shot_radiosity * patch.area - received_total, probe);  // closed shots: rounding only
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
  for (size_t v = 0; v < vertex_count; ++v)
    if (form_factor_[v] != 0) direct_[v] += Rgb(form_factor_[v]);

  // Patch gather as in Shoot(), with the irradiance itself in form_factor_.
  Rgb received_total(0.0), absorbed_now(0.0);
  for (size_t p = 0; p < mesh_.patches.size(); ++p) {
    double gathered = 0;
    for (uint32_t i = mesh_.patch_gather_offset[p]; i < mesh_.patch_gather_offset[p + 1]; ++i)
      gathered += mesh_.patch_gather_weight[i] * form_factor_[mesh_.patch_gather_vertex[i]];
    if (gathered == 0) continue;
    const Rgb irradiance(gathered);
    const Rgb received = irradiance * mesh_.patches[p].area;
    unshot_reflected_[p] += Multiply(patch_reflectance_[p], irradiance);
    received_total += received;
    absorbed_now += Multiply(Rgb(1.0) - patch_reflectance_[p], received);
  }
  absorbed_ += absorbed_now;
  uint64_t probe_rays = 0;
  const Probe probe = ProbeLuminaire(k, &probe_rays);
  stats_.closure_rays += probe_rays;
  BookLost(luminaire.Power() - received_total, probe);
  ++stats_.shots;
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
  state.unshot_reflected = unshot_reflected_;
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
  if (state.unshot_emitted.size() != patches || state.unshot_reflected.size() != patches ||
      state.direct.size() != vertices || state.indirect.size() != vertices ||
      state.form_factor.size() != vertices ||
      state.back_face_surface.size() != scene_.surfaces.size())
    throw std::invalid_argument("solver state does not match the mesh (" + std::to_string(patches) +
                                " patches, " + std::to_string(vertices) + " vertices, " +
                                std::to_string(scene_.surfaces.size()) + " surfaces)");
  unshot_emitted_ = std::move(state.unshot_emitted);
  unshot_reflected_ = std::move(state.unshot_reflected);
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
    e.unshot += PatchUnshot(uint32_t(p)) * mesh_.patches[p].area;
  e.unshot += LuminairesUnshot();
  return e;
}

}  // namespace beamrad
