// radiosity/transport/solver.h — Wallace-style progressive refinement radiosity.
//
// ALGORITHMS.md §1 (Wallace, Elmquist & Haines 1989; Cohen et al. 1988).
// Each shot takes the patch with the largest unshot power (Rec.709 luminance
// of ΔB·A), computes for every element vertex the vertex-to-source form factor
// F_v = F_unoccluded · V̂ (form_factor.h), and distributes
//     ΔH_v = E_s F_v + F_unoccluded Σ_k w_k δ_k ΔB_e(k) / Σ_k w_k   (irradiance, W/m²;
//                                                  B_v = E_v + ρ_v H_v)
//     ΔB_e += ρ_e mean_e ΔH           (every receiving element)
// where mean_e is the area mean of the vertices' linear (triangle) or bilinear
// (parallelogram) interpolant, and, for a shot of emitted light (an emitting
// patch or a photometric luminaire: the direct light, whose profile bends most),
// a quadrature that also reads the element's centroid c (ALGORITHMS.md §1.1b):
//     mean_e ΔH = mean_v ΔH_v + w_c (ΔH_c − mean_v ΔH_v),
// w_c = 2/3 for a parallelogram (corners 1/12 each: exact to cubics), 3/4 for a
// triangle (vertices 1/12 each: exact to quadratics). The vertex mean alone is
// the trapezoid rule: on a wall lit by a flush ceiling luminaire, whose light
// falls to 0 at the ceiling and is concave there, it read the top 0.25 m
// elements 1–2.4 % low. The centroid's part, w_c (ΔH_c − mean_v ΔH_v), is kept
// per element (ElementIrradianceOffset) so that the element's radiosity reads
// the same mean wherever it is used (shooting, bookkeeping, sensors); vertex
// values stay point values. A centroid is evaluated, without the culler and
// with the scene's own rays (so every cull mode computes the same), only on
// elements some vertex of which receives the shot.
// The unshot reflected radiosity is kept per element (ALGORITHMS.md §1): the
// shooter's emission E_s is uniform, but the light it received is not, so each
// source sample k of the shot (EstimateShot) carries the mean unshot radiosity of
// the shooter's elements over its piece of the source (SourceRadiosity), not the
// patch mean — next to a room corner the part of a wall a point sees most is
// darker than the wall patch's mean. A patch's unshot power (selection, stop
// rule, energy) is the sum over its elements.
// Trivial rejection (receiver behind the shooter's plane, or the shooter wholly
// behind the receiver's plane) is part of the plain solver. Everything else
// that avoids rays lives behind ShotCuller (culling.h) and must be exact.
//
// State per vertex: direct irradiance (first bounce from emitters) and indirect
// irradiance, RGB double: 48 bytes, plus the mesh (~100 bytes/vertex) and one
// double of per-shot form factor. No N² form-factor storage.
//
// Determinism: every vertex's samples come from a counter hash of (seed, shot,
// vertex), the per-vertex loop writes only its own slot and the patch gather
// runs in a fixed order, so results are bitwise identical for any thread count.
//
// Energy bookkeeping (double, per channel, watts): emitted = absorbed + unshot
// + escaped + back_face holds at every step by construction. The patch gather books a shot's
// power with the vertex form factors averaged over each element (the trapezoid
// rule of the element's corners): in a closed room Σ_p A_p F̄_p falls short of
// A_s by the quadrature error, O(h²) in the element size (0.1–0.3 % of the shot
// at 0.25 m elements, every shot, mostly where F bends most: under the source
// and along the junctions next to it) — it is not light crossing any surface.
// So before booking, each shot probes its own hemisphere with kClosureProbes
// cosine-distributed rays from points on the shooter: when every ray hits a
// surface (the shooter is enclosed) and the booked sum is within
// kClosureTolerance of A_s (of A_s·f, f the share of the probes that met a front,
// when some met a back), the element receipts are scaled, channel by channel (the
// shooter's elements need not share a colour; each channel's booked power is
// compared with that channel's shot power), to deliver exactly the
// shot power less that back-face share (`shots_closed`), and nothing escapes. (Measured shortfalls:
// 0.5–2 % on 1 m patches, up to 11 % on 0.1 m sliver patches meeting a floor at a coarse mesh. A
// hole covering a share f of the hemisphere escapes all the probes with probability (1 − f)^256:
// what a closed shot can wrongly keep is at most about 0.15 % of that shot's power, at f ≈ 0.4 %.)
// Otherwise (a ray got out, or met the back of a surface) the receipts are booked as estimated, and
// what they did not deliver is lost: light that left the model (`escaped`) or that reached the back
// of a one-sided surface (`back_face`: such a back neither reflects nor absorbs). Every shot is
// probed, and the probes tell the two apart: each ray's first hit is a front, a back
// (Visibility::FirstHit; the side of a two-sided surface facing the ray is a front) or nothing; the
// undelivered power of each channel is split between back_face and escaped in the ratio of the
// probes that met a back and that met nothing, and the back-face part goes to the surfaces met from
// behind in the ratio of their probes (BackFacePower). With no such probe (a booking shortfall
// beyond the tolerance in an enclosure) it stays escaped. A luminaire's shot is probed the same way
// by kLuminaireProbes directions, uniform over the sphere from its centre and weighted by its
// intensity, and closed alike. The vertex irradiances are point values and are never scaled.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "culling/culling.h"
#include "formfactor/form_factor.h"
#include "mesh/mesh.h"
#include "photometry/photometry.h"
#include "scene/scene.h"
#include "visibility/visibility.h"

namespace beamrad {

/// The most nodes the unshot estimate's transport carries (UnshotEstimate; P² floats: 64 MB).
constexpr size_t kUnshotTransportMaxPatches = 4096;

struct SolverOptions {
  double converge = 0.01;  ///< stop when unshot / emitted power < converge
  uint64_t max_shots = 0;  ///< 0 = until converged
  uint64_t seed = 1;
  SourceSamplingOptions sampling;
  /// The unshot estimate's transport carries at most this many nodes (UnshotEstimate): one per
  /// patch up to it, clusters of neighbouring patches beyond (tests lower it).
  size_t unshot_transport_max_nodes = kUnshotTransportMaxPatches;
};

/// The light still unshot, spread over the vertices (ALGORITHMS.md §8.2;
/// radiosity/unshot_estimate.cpp): X_v, the irradiance each vertex is estimated
/// to receive from every shot still to come. The unshot radiosity ΔB_q of every
/// patch is carried through the bounces still to come at patch level,
///     G = Σ_k (F ρ)^k F ΔB,   F_pq ≈ F(centroid_p → patch q) · V̂_pq
/// (Lambert's exact point-to-polygon factor times the visible fraction of four
/// rays, computed once per solver and kept, P² floats), until less than 1e-6 of
/// the unshot power is left in flight; G_p is the future irradiance of patch p.
/// A vertex gets the mean G of the patches it belongs to, shaped inside them like
/// the indirect light already received (X_v = G_p · H_ind,v / mean_p H_ind). The
/// total is then scaled so that the surfaces absorb exactly the unshot power that
/// will not be lost (escape or reach a back face), Σ_v a_v (1 − ρ_v) X_v = (1 − f_lost) U:
/// energy-consistent by construction. Scenes with more than kUnshotTransportMaxPatches patches (the
/// matrix would pass 64 MB) carry the same transport over clusters of patches instead (method
/// "cluster transport"): the patches of each surface binned by their centroids into square cells
/// of the surface's plane, the cell grown (×1.2) until at most 1024 clusters
/// (unshot_estimate.cpp, kClusterMaxNodes; a scene with more surfaces than that keeps Cohen's
/// ambient below); a cluster's polygon is the convex hull of its patches, its factor F(centroid_C →
/// hull_D) × area_D / area(hull_D) × V̂, its unshot radiosity its patches' area mean, and each
/// patch gets its cluster's G. (Cohen's ambient shaped by the indirect light, X_v = α H_ind,v + β,
/// which it replaces, put the unshot light where the light already was: with 0.25 m patches
/// (4,437) in the partitioned validation room the tolerance rule stopped at 1.8 % unshot with
/// side-bay sensors up to 20 % low; now 0.80 % at most. The method "indirect-shaped ambient" is
/// left for a scene with more surfaces than clusters and a solve with no unshot light.)
struct UnshotEstimate {
  std::vector<Rgb> irradiance;  ///< X_v, per vertex, W/m²
  std::string method;  ///< "patch transport", "cluster transport" (or, with no unshot light,
                       ///< "indirect-shaped ambient")
  Rgb scale{0.0};      ///< the energy scale applied to the shape (transport: ≈ 1)
  Rgb ambient{0.0};    ///< a uniform part (only when no shape carries light), W/m²
  Rgb power{0.0};      ///< Σ_v a_v (1 − ρ_v) X_v, W per channel
  double escaped_fraction = 0;  ///< f_lost: (escaped + back_face) / (absorbed + both) so far
  int generations = 0;          ///< bounces carried (transport)
};

struct EnergyBalance {
  Rgb emitted{0.0}, absorbed{0.0}, unshot{0.0}, escaped{0.0};  ///< watts per channel
  Rgb back_face{0.0};  ///< lost on the backs of one-sided surfaces, watts per channel
};

struct SolverStatistics {
  uint64_t shots = 0;
  uint64_t rays_cast = 0;
  uint64_t vertex_shots = 0;           ///< (vertex, shot) pairs considered
  uint64_t vertex_shots_rejected = 0;  ///< trivially rejected (behind a plane)
  uint64_t vertex_shots_hidden = 0;    ///< culler said kHidden
  uint64_t vertex_shots_visible = 0;   ///< culler said kVisible
  uint64_t vertex_shots_blocked =
      0;  ///< rays cast and every one blocked (what a perfect culler would have culled)
  double time_visibility_s = 0;  ///< wall time of the per-vertex form-factor and ray loop
  double time_culling_s = 0;     ///< wall time in ShotCuller::BeginShot
  // Closure counters (informational; a checkpoint does not keep them, a resumed
  // solve counts from its resume).
  uint64_t shots_closed = 0;  ///< shots whose hemisphere probes all hit (receipts scaled to close)
  uint64_t centroid_shots = 0;  ///< (element centroid, emitter shot) pairs evaluated (§1.1b)
  uint64_t centroid_rays = 0;   ///< their shadow rays (not in rays_cast: no culler sees them)
  uint64_t closure_rays = 0;    ///< hemisphere probe rays
  double closure_scale_min = 1, closure_scale_max = 1;  ///< A_s / Σ A_p F̄_p over the closed shots
};

/// Hemisphere probe rays per shot and the largest relative booking error the
/// closure corrects (solver.h header comment).
constexpr int kClosureProbes = 256;
constexpr double kClosureTolerance = 0.25;
/// Directions a luminaire's shot is probed with (header comment).
constexpr int kLuminaireProbes = 1024;
/// The penumbra's finer set in a shot of emitted light (SourceSamplingOptions::penumbra_depth:
/// 4² times the samples where the pilot rays disagree). The direct light's penumbra is sharp and
/// its 4-sample estimate read ±25 %: in the partitioned validation room, one solve seed in four
/// put a floor corner in the partitions' penumbra 2.3 % low.
constexpr int kEmitterPenumbraDepth = 2;

/// Everything a shot changes (checkpoint.h saves it). Restoring it into a
/// solver built from the same scene, mesh and options continues the solve
/// bitwise: a shot depends only on this state and its index (stats.shots).
struct SolverState {
  std::vector<Rgb> unshot_emitted;                  ///< per patch, W/m²
  std::vector<Rgb> unshot_reflected;                ///< per element, W/m²
  std::vector<Rgb> element_offset;                  ///< per element, W/m² (centroid quadrature)
  std::vector<Rgb> direct, indirect;                ///< per vertex, W/m²
  std::vector<double> form_factor;                  ///< per vertex, last shot
  Rgb absorbed{0.0}, escaped{0.0}, back_face{0.0};  ///< watts per channel
  std::vector<Rgb> back_face_surface;               ///< per surface, W: back_face's parts
  SolverStatistics stats;
};

class ProgressiveSolver {
 public:
  ProgressiveSolver(const Scene& scene, const Mesh& mesh, const Visibility& visibility,
                    const SolverOptions& options);

  /// Optional; not owned. Must outlive the solver's use.
  void SetCuller(ShotCuller* culler) { culler_ = culler; }
  /// Photometric luminaires (luminaires.h, ALGORITHMS.md §8.4); optional, not
  /// owned, set before the first shot. They have no area: shot k < count
  /// shoots luminaire k, once, before any patch (so a checkpoint's shot count
  /// says which are done), through the culler as a patch shot is (culling.h
  /// BeginLuminaireShot, with the opening's LuminaireSourceHull). The vertex
  /// irradiance is LuminaireIlluminance / kLumensPerWatt per channel; their
  /// power ∮ I dΩ / kLumensPerWatt counts as emitted, and until shot as unshot.
  void SetLuminaires(const std::vector<PlacedLuminaire>* luminaires);
  const std::vector<PlacedLuminaire>* Luminaires() const { return luminaires_; }

  /// Shoots once. Returns false (and shoots nothing) when converged, when the
  /// shot limit is reached, or when no patch has unshot power.
  bool Shoot();
  /// Shoots until Shoot() returns false; `progress` is called after each shot.
  template <typename Progress>
  void Run(Progress&& progress) {
    while (Shoot()) progress(*this);
  }

  double UnshotFraction() const;
  bool Converged() const { return UnshotFraction() < options_.converge; }
  uint64_t Shots() const { return stats_.shots; }
  const SolverOptions& Options() const { return options_; }

  const std::vector<Rgb>& DirectIrradiance() const { return direct_; }
  const std::vector<Rgb>& IndirectIrradiance() const { return indirect_; }
  /// B_v = E_v + ρ_v (H_direct + H_indirect), W/m² (no ambient term).
  Rgb VertexRadiosity(uint32_t v) const;
  /// Reflected part ρ_v (H_direct + H_indirect): what a vertex re-emits.
  Rgb VertexReflected(uint32_t v) const;
  /// Cohen's ambient radiosity (§1.3), W/m² per channel.
  Rgb Ambient() const;
  /// The per-vertex estimate of the light still unshot (UnshotEstimate above).
  /// Cached until the next shot; the first call builds the patch matrix.
  const UnshotEstimate& EstimateUnshot() const;
  /// The area each vertex stands for (Σ over its elements of A_e / n_e), m².
  const std::vector<double>& VertexArea() const { return vertex_area_; }
  const Rgb& VertexReflectance(uint32_t v) const { return vertex_reflectance_[v]; }
  /// Unshot radiosity per patch (emitted part + the area mean of its elements' reflected part),
  /// W/m².
  Rgb PatchUnshot(uint32_t p) const {
    return unshot_emitted_[p] + patch_reflected_power_[p] / mesh_.patches[p].area;
  }
  /// The unshot reflected radiosity of one element, W/m².
  const Rgb& ElementUnshot(uint32_t e) const { return element_unshot_[e]; }
  /// What the centroid quadrature of the emitter shots adds to an element's mean irradiance
  /// over its vertices' mean (header comment), W/m²; zero where no emitter shot reached it.
  const Rgb& ElementIrradianceOffset(uint32_t e) const { return element_offset_[e]; }
  /// An element's mean irradiance, shot so far: its vertices' mean of H_direct + H_indirect
  /// plus ElementIrradianceOffset, W/m².
  Rgb ElementIrradiance(uint32_t e) const;
  /// Its mean reflected radiosity ρ_e · ElementIrradiance(e), W/m² (what it re-emits).
  Rgb ElementReflected(uint32_t e) const;

  EnergyBalance Energy() const;
  /// Per surface (scene index), the power lost on its back so far, W per channel; the sum is
  /// Energy().back_face. Zero for the sides of a two-sided surface.
  const std::vector<Rgb>& BackFacePower() const { return back_face_surface_; }
  const SolverStatistics& Statistics() const { return stats_; }

  /// A copy of the state after the last shot (checkpoints).
  SolverState State() const;
  /// Replaces the state; throws std::invalid_argument when its sizes do not
  /// match this solver's mesh.
  void RestoreState(SolverState state);

  /// The per-vertex form factors of the most recent shot (tests).
  const std::vector<double>& LastFormFactors() const { return form_factor_; }
  /// Computes F(dA_v → patch) for one vertex with the solver's estimator (tests, sensors).
  double VertexFormFactor(uint32_t vertex, uint32_t patch, uint64_t sample_seed) const;

 private:
  double FormFactorAt(const Vec3& position, const Vec3& ray_origin, const Vec3& normal,
                      uint32_t patch, uint64_t sample_seed, std::vector<SourceSample>* samples,
                      uint64_t* rays, const Visibility* visibility = nullptr,
                      const SourceSamplingOptions* sampling = nullptr) const;
  uint32_t SelectShooter() const;
  /// What a shot's probe rays met (header comment): weights of the rays that met a front, a
  /// back, nothing; the back weight per surface met from behind.
  struct Probe {
    double front = 0, back = 0, escaped = 0;
    std::vector<std::pair<uint32_t, double>> backs;  ///< (surface, weight), in ray order
  };
  void ProbeRay(const Vec3& from, const Vec3& dir, double weight, Probe* probe) const;
  /// kClosureProbes cosine-distributed rays from points on the shooter.
  Probe ProbeShooter(uint32_t shooter, uint64_t shot_seed, uint64_t* rays) const;
  /// kLuminaireProbes directions from luminaire k, weighted by its intensity.
  Probe ProbeLuminaire(size_t k, uint64_t* rays) const;
  /// Books a shot's undelivered power (`lost`, W per channel) as back-face and escaped.
  void BookLost(const Rgb& lost, const Probe& probe);
  void ShootLuminaire(size_t k);
  // The steps of a patch's shot (Shoot): the per-vertex form factors into form_factor_; the
  // vertex irradiance (returns the shot's radiosity ΔB_s, and clears the shooter's unshot); the
  // patch gather into gathered_ (returns the closure scale); the patches' received power.
  // The shooter's reflected unshot radiosity over its elements (null: uniform, `*uniform`).
  std::unique_ptr<SourceRadiosity> ShooterRadiosity(uint32_t shooter, Rgb* uniform) const;
  void ShotFormFactors(uint32_t shooter, uint64_t shot, uint64_t shot_seed);
  /// The emitter shot's irradiance at the centroids of the elements some vertex of which received
  /// it (header comment), into centroid_irradiance_ (−1 in .r: not evaluated). `point` computes
  /// one centroid's irradiance (W/m² per channel) and counts its rays.
  template <typename PointIrradiance>
  void ShotCentroids(PointIrradiance&& point);
  Rgb DistributeToVertices(uint32_t shooter);
  /// Σ_e A_e mean_e of the shot's irradiance into element_gathered_ (the vertices' mean, with
  /// the centroid's part where centroid_irradiance_ holds one; that part is also added to
  /// element_offset_); returns the booked power.
  Rgb GatherToElements();
  Rgb CloseShot(uint32_t shooter, const Rgb& shot_power, uint64_t shot_seed, const Rgb& booked,
                Probe* probe);
  /// The closure's scale (header comment) of a shot of `shot_power` that booked `booked`, from
  /// what its probes met; counts a closed shot in the statistics.
  Rgb ClosureScale(const Rgb& shot_power, const Rgb& booked, const Probe& probe);
  /// Books element_gathered_ · scale as received (ρ unshot, 1 − ρ absorbed); returns the total.
  Rgb ReceiveShot(const Rgb& scale);
  void UpdatePatchPower(uint32_t p);  ///< patch_reflected_power_[p] from its elements
  void BuildPatchLayouts();           ///< patch_layout_ and element_cell_ (constructor)
  Rgb LuminairesUnshot() const;       ///< W per channel of the luminaires not yet shot

  const Scene& scene_;
  const Mesh& mesh_;
  const Visibility& visibility_;
  SolverOptions options_;
  ShotCuller* culler_ = nullptr;
  const std::vector<PlacedLuminaire>* luminaires_ = nullptr;

  std::vector<Rgb> vertex_reflectance_, vertex_emission_;
  std::vector<Vec3> vertex_normal_;
  std::vector<double> vertex_area_;
  std::vector<Rgb> patch_reflectance_;
  std::vector<Rgb> unshot_emitted_;         ///< per patch, W/m²
  std::vector<Rgb> element_unshot_;         ///< per element, reflected unshot radiosity, W/m²
  std::vector<Rgb> patch_reflected_power_;  ///< per patch, Σ_e A_e element_unshot_, W
  std::vector<Rgb> direct_, indirect_;      ///< per vertex, W/m²
  std::vector<double> form_factor_;         ///< per vertex, last shot
  // Scratch of a shot: per vertex the irradiance of the reflected part (EstimateShot), then the
  // whole shot's; per element its vertices' mean.
  std::vector<Rgb> shot_reflected_, shot_irradiance_, element_gathered_;
  std::vector<Rgb> centroid_irradiance_;  ///< per element, this shot (ShotCentroids)
  std::vector<Vec3> centroid_origin_;     ///< per element: centroid + ε n (constructor)
  std::vector<Rgb> element_offset_;       ///< per element, W/m² (ElementIrradianceOffset)
  // Where each element lies in its patch's SourceRadiosity layout (constructor; −1: no layout).
  struct PatchLayout {
    int kind = -1;  ///< −1 none (shot uniform), 0 grid, 1 triangle lattice
    int na = 0, nb = 0;
  };
  std::vector<PatchLayout> patch_layout_;
  std::vector<int32_t> element_cell_;
  // Unshot estimate caches (unshot_estimate.cpp): the patch matrix (geometry
  // only) and the estimate of shot `estimate_shot_`.
  // The transport's nodes: the patches, or clusters of them (UnshotEstimate).
  struct TransportNode {
    std::vector<Vec3> polygon;  ///< the patch's, or the hull of the cluster's patches
    Vec3 centroid{0.0};         ///< the patch's, or the cluster's area-weighted one
    double area = 0;            ///< m² (the patches')
    double coverage = 1;        ///< area / the polygon's area (1 for a patch)
    uint32_t surface = 0;
    uint32_t first_patch = 0;  ///< a patch of the node (its reflectance)
  };
  mutable std::vector<TransportNode> transport_nodes_;
  mutable std::vector<uint32_t> patch_node_;  ///< per patch, its node
  mutable std::vector<float> patch_factor_;   ///< N × N over the nodes, row = receiver
  mutable bool patch_factor_built_ = false;
  void BuildTransportNodes() const;
  mutable UnshotEstimate estimate_;
  mutable uint64_t estimate_shot_ = UINT64_MAX;
  void BuildPatchFactors() const;
  // The steps of EstimateUnshot: the generations of the unshot light over the patch matrix
  // (returns their count; `future`: per patch, the irradiance still to come), the patch values
  // spread to the vertices shaped by the indirect light, the energy scaling to `target`.
  int TransportUnshot(const Rgb& unshot_power, std::vector<Rgb>* future) const;
  void SpreadToVertices(const std::vector<Rgb>& future, std::vector<Rgb>* irradiance) const;
  void ScaleToTarget(const Rgb& target, UnshotEstimate* out) const;
  double probe_offset_ = 0, probe_length_ = 0;  ///< metres
  Rgb emitted_power_{0.0}, absorbed_{0.0}, escaped_{0.0}, back_face_{0.0};
  std::vector<Rgb> back_face_surface_;  ///< per surface, W
  double emitted_luminance_ = 0;
  SolverStatistics stats_;
};

}  // namespace beamrad
