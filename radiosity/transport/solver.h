// radiosity/transport/solver.h — Wallace-style progressive refinement radiosity.
//
// ALGORITHMS.md §1 (Wallace, Elmquist & Haines 1989; Cohen et al. 1988).
// Each shot takes the patch with the largest unshot power (Rec.709 luminance
// of ΔB·A), computes for every element vertex the vertex-to-source form factor
// F_v = F_unoccluded · V̂ (form_factor.h), and distributes
//     ΔH_v = ΔB_s F_v            (irradiance, W/m²; B_v = E_v + ρ_v H_v)
//     ΔB_p += ρ_p Σ_k w_pk ΔH_k  (patch gather, mesh.h)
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
// + escaped holds at every step by construction; `escaped` is what the form
// factors of a shot did not deliver to any patch (open scenes, estimator error).
#pragma once

#include <cstdint>
#include <vector>

#include "culling/culling.h"
#include "formfactor/form_factor.h"
#include "mesh/mesh.h"
#include "photometry/photometry.h"
#include "scene/scene.h"
#include "visibility/visibility.h"

namespace beamrad {

struct SolverOptions {
  double converge = 0.01;  ///< stop when unshot / emitted power < converge
  uint64_t max_shots = 0;  ///< 0 = until converged
  uint64_t seed = 1;
  SourceSamplingOptions sampling;
};

struct EnergyBalance {
  Vec3 emitted{0.0}, absorbed{0.0}, unshot{0.0}, escaped{0.0};  ///< watts per channel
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
};

/// Everything a shot changes (checkpoint.h saves it). Restoring it into a
/// solver built from the same scene, mesh and options continues the solve
/// bitwise: a shot depends only on this state and its index (stats.shots).
struct SolverState {
  std::vector<Vec3> unshot_emitted, unshot_reflected;  ///< per patch, W/m²
  std::vector<Vec3> direct, indirect;                  ///< per vertex, W/m²
  std::vector<double> form_factor;                     ///< per vertex, last shot
  Vec3 absorbed{0.0}, escaped{0.0};                    ///< watts per channel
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
  /// says which are done), with plain shadow rays (no culler). The vertex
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

  const std::vector<Vec3>& DirectIrradiance() const { return direct_; }
  const std::vector<Vec3>& IndirectIrradiance() const { return indirect_; }
  /// B_v = E_v + ρ_v (H_direct + H_indirect), W/m² (no ambient term).
  Vec3 VertexRadiosity(uint32_t v) const;
  /// Reflected part ρ_v (H_direct + H_indirect): what a vertex re-emits.
  Vec3 VertexReflected(uint32_t v) const;
  /// Cohen's ambient radiosity (§1.3), W/m² per channel: display only.
  Vec3 Ambient() const;
  /// Unshot radiosity per patch (emitted part + reflected part), W/m².
  Vec3 PatchUnshot(uint32_t p) const { return unshot_emitted_[p] + unshot_reflected_[p]; }

  EnergyBalance Energy() const;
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
                      uint64_t* rays, const Visibility* visibility = nullptr) const;
  uint32_t SelectShooter() const;
  void ShootLuminaire(size_t k);
  Vec3 LuminairesUnshot() const;  ///< W per channel of the luminaires not yet shot

  const Scene& scene_;
  const Mesh& mesh_;
  const Visibility& visibility_;
  SolverOptions options_;
  ShotCuller* culler_ = nullptr;
  const std::vector<PlacedLuminaire>* luminaires_ = nullptr;

  std::vector<Vec3> vertex_reflectance_, vertex_emission_, vertex_normal_;
  std::vector<Vec3> patch_reflectance_;
  std::vector<Vec3> unshot_emitted_, unshot_reflected_;  ///< per patch, W/m²
  std::vector<Vec3> direct_, indirect_;                  ///< per vertex, W/m²
  std::vector<double> form_factor_;                      ///< per vertex, last shot
  Vec3 emitted_power_{0.0}, absorbed_{0.0}, escaped_{0.0};
  double emitted_luminance_ = 0;
  SolverStatistics stats_;
};

}  // namespace beamrad
