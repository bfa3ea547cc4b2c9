// radiosity/pipeline/memory_budget.h — what a solve will need in memory, checked before it
// allocates.
//
// `--max-memory SIZE` (default: DefaultMaxMemory) turns a solve that cannot fit
// into one clear error (ResourceError, exit 1) instead of an out-of-memory
// kill hours later. RunSolveJob and RunBench check twice:
//   1. before meshing, from MinimumMeshCounts (mesh.h: area / size² and
//      extent / size lower bounds), so an absurd --mesh-size is refused
//      before the mesher fills the memory;
//   2. right after meshing, from the mesh's exact counts and capacities,
//      before the visibility back end, the culler and the solver allocate.
//
// The model (bytes; V vertices, E elements, P patches, G patch-gather
// entries, T scene triangles, n threads), each term read off the code that
// allocates it:
//   mesh      MeshVertex 56 V + Element 40 E + Patch (≈ 200 with its polygon) P
//             + 12 G + 4 P (gather); after meshing the vectors' capacities
//   solver    5 Rgb + 1 double per vertex (128 V) + 3 Rgb per patch (72 P)
//             (solver.cpp), as statistics key memory_bytes_per_vertex says
//   culling   --cull beams: the voxel grid's items (56 V, with growth slack
//             84 V), its CSR ids (4 V) and build scratch (25 V), the hidden
//             stamps (8 V), one mailbox per thread (4 V n), and 8 bytes per
//             voxel (N³ for --grid N, else the automatic resolution)
//   Embree    ≈ 256 bytes per scene triangle (robust, high-quality BVH)
//   outputs   ExportMesh (127 V + 49 E) plus the larger writer's copy
//             (VTK: ≈ 70 V + 60 E; OpenMesh: ≈ 100 V + 40 E), when meshes are written
//   checkpoint the state copy and its serialised bytes (112 V + 96 P)
//   render    --render (render.cpp): the image and its mask (28 per pixel with the
//             PNG copy), the element locator (16 E), the umbra cache's table
//             (12 per emitter-piece pair, at most 4 M pairs), and for
//             supersample a second Embree scene (256 T)
//   base      32 MiB: the process with its libraries, plus the scene
// Vertices before meshing: at least E / 2 (triangles) — lower bounds
// throughout, so the first check refuses only what certainly cannot fit.
// Measured (statistics keys memory_estimate_bytes, memory_peak_rss_bytes):
// the generated office floor at --mesh-size 0.05 with --cull beams, 425 000
// vertices, is estimated at 1.07× its peak resident size.
#pragma once

#include <cstdint>
#include <string>

#include "culling/culling.h"
#include "mesh/mesh.h"
#include "scene/scene.h"

namespace beamrad {

/// "8G", "512M", "1.5g", "64KiB", "123" (bytes) → bytes. Suffixes K, M, G, T
/// (optionally followed by "iB" or "B") are powers of 1024, case-insensitive.
/// Throws UsageError (naming --max-memory) for anything else, zero or overflow.
uint64_t ParseMemorySize(const std::string& text);

/// "512 MiB", "18.4 GiB", "3.2e+04 TiB": three significant digits, binary units.
std::string FormatBytes(double bytes);

/// Physical memory, or the cgroup's limit when smaller (cgroup v2
/// /sys/fs/cgroup/memory.max, v1 /sys/fs/cgroup/memory/memory.limit_in_bytes).
uint64_t AvailableMemoryLimit();

/// The default of --max-memory: 80 % of AvailableMemoryLimit().
uint64_t DefaultMaxMemory();

/// What changes the estimate besides the mesh.
struct MemoryOptions {
  CullMode cull = CullMode::kNone;
  int grid = 0;              ///< --grid (0: automatic resolution)
  int threads = 1;           ///< worker threads (one mailbox each)
  bool outputs = true;       ///< .vtp/.ply meshes are written
  bool checkpoint = false;   ///< --checkpoint / --resume
  int bench_modes = 0;       ///< beamrad bench: modes whose radiosity is kept for the comparison
  double render_pixels = 0;  ///< --render: width × height (0: no picture)
  bool render_supersample = false;  ///< --render-mode supersample: a second Embree scene
};

struct MemoryEstimate {
  bool before_meshing = false;  ///< counts are lower bounds from the surface areas
  double vertices = 0, elements = 0, patches = 0;
  double mesh = 0, solver = 0, culling = 0, visibility = 0, outputs = 0, base = 0;  ///< bytes
  double render = 0;  ///< bytes of the display pass (--render)
  double Total() const { return mesh + solver + culling + visibility + outputs + render + base; }
  /// Whether --patch-size, not --mesh-size, decides the counts (about one element a patch).
  bool patch_bound = false;
};

/// Check 1: from MinimumMeshCounts, before any meshing.
MemoryEstimate EstimateBeforeMeshing(const Scene& scene, const MeshOptions& mesh_options,
                                     const MemoryOptions& options);
/// Check 2: from the built mesh.
MemoryEstimate EstimateAfterMeshing(const Scene& scene, const Mesh& mesh,
                                    const MemoryOptions& options);

/// Throws ResourceError when estimate.Total() > max_memory:
///   "this solve needs about 5.2 TiB (at least 1.2e+10 elements, 6e+09 vertices
///    at --mesh-size 0.0001 m), more than --max-memory 18.4 GiB; use a larger
///    --mesh-size or raise --max-memory"
/// `advice` (ScaleAdvice), when not empty, is appended: "…; the scene is …".
void CheckMemory(const MemoryEstimate& estimate, uint64_t max_memory,
                 const MeshOptions& mesh_options, const std::string& advice = "");

/// A millimetre (or inch) model read as metres: when the scene's largest extent exceeds
/// kLargestPlausibleExtent, "the scene is 9,000 × 5,000 × 4,600 m; if the model is in
/// millimetres use --scale 0.001" (with " --up y" when `up` is the default z and more of
/// the area faces ±y than ±z: floors and ceilings of a Y-up model); else "".
constexpr double kLargestPlausibleExtent = 2000;  ///< metres: larger than any building
std::string ScaleAdvice(const Scene& scene, const std::string& up);

/// Peak resident set size of this process so far (getrusage), bytes.
uint64_t PeakResidentBytes();

}  // namespace beamrad
