#include "pipeline/memory_budget.h"

#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>

#include "beams/voxel_grid.h"
#include "transport/solver.h"
#include "util/error.h"
#include "util/parse.h"
#include "util/rgb.h"

namespace beamrad {
namespace {

constexpr double kMiB = 1024.0 * 1024.0;

// Per-item bytes of the model in the header comment.
constexpr double kBaseBytes = 32 * kMiB;  // measured: the bundled office peaks at 39 MB
constexpr double kPatchPolygonBytes = 4 * sizeof(Vec3) + 16;  // a quad's polygon on the heap
constexpr double kGatherEntryBytes = sizeof(uint32_t) + sizeof(double);
constexpr double kSolverVertexBytes = 5 * sizeof(Rgb) + sizeof(double);
constexpr double kSolverPatchBytes = 3 * sizeof(Rgb);
constexpr double kBeamItemBytes = 1.5 * (sizeof(uint32_t) + sizeof(AABB));  // with growth slack
constexpr double kBeamVertexBytes = kBeamItemBytes + 4 + 25 + 8;  // ids, build scratch, stamp
constexpr double kMailboxBytes = sizeof(uint32_t);
constexpr double kVoxelBytes = 2 * sizeof(uint32_t);  // CSR offsets + fill
constexpr double kEmbreeTriangleBytes = 256;
constexpr double kExportVertexBytes = 5 * sizeof(Vec3) + sizeof(float) + 3 + 100;  // + writer copy
constexpr double kExportElementBytes = 16 + 1 + 4 + 4 + sizeof(Vec3) + 60;
constexpr double kCheckpointVertexBytes = 2 * (2 * sizeof(Rgb) + sizeof(double));
constexpr double kCheckpointPatchBytes = 2 * 2 * sizeof(Rgb);
constexpr double kBenchSegmentBytes = 2 * 2 * sizeof(Vec3);  // recorded, then gathered
constexpr double kBenchMaxSegments = double(size_t(4) << 20);

double SceneBytes(const Scene& scene, double* triangles) {
  double bytes = 0;
  *triangles = 0;
  for (const Surface& s : scene.surfaces) {
    bytes += sizeof(Surface) + s.polygon.capacity() * sizeof(Vec3) +
             s.triangles.capacity() * sizeof(s.triangles[0]) + s.name.capacity() +
             s.source.capacity();
    *triangles += double(s.triangles.size());
  }
  return bytes + scene.materials.size() * sizeof(Material);
}

// Everything but the mesh, from the counts.
void AddSolveTerms(const Scene& scene, const MemoryOptions& options, MemoryEstimate* e) {
  const double v = e->vertices, p = e->patches, el = e->elements;
  double triangles = 0;
  e->base = kBaseBytes + SceneBytes(scene, &triangles);
  e->visibility = kEmbreeTriangleBytes * triangles;
  e->solver = kSolverVertexBytes * v + kSolverPatchBytes * p;
  // The unshot estimate (solver.h): the patch matrix and the per-vertex estimate.
  // Above kUnshotTransportMaxPatches the transport runs over at most 1024 clusters of patches
  // (unshot_estimate.cpp, kClusterMaxNodes): a 4 MB matrix.
  if (p <= double(kUnshotTransportMaxPatches))
    e->solver += sizeof(float) * p * p;
  else
    e->solver += sizeof(float) * 1024.0 * 1024.0;
  e->solver += (sizeof(Vec3) + sizeof(double)) * v + 3 * sizeof(Vec3) * p;
  if (options.checkpoint) e->solver += kCheckpointVertexBytes * v + kCheckpointPatchBytes * p;
  if (options.bench_modes > 0)
    e->solver += options.bench_modes * sizeof(Vec3) * v +
                 kBenchSegmentBytes * std::min(kBenchMaxSegments, 200 * v);
  if (options.cull == CullMode::kBeams || options.cull == CullMode::kAll) {
    // MakeShotCuller refuses a grid above 512 with its own message (--grid must be in [0, 512]).
    const double n = options.grid > 0 ? double(std::min(options.grid, 512))
                                      : double(VoxelGrid::AutoResolution(size_t(std::min(v, 4e9))));
    e->culling = kBeamVertexBytes * v + kMailboxBytes * v * std::max(1, options.threads) +
                 kVoxelBytes * n * n * n;
  }
  if (options.outputs) e->outputs = kExportVertexBytes * v + kExportElementBytes * el;
  if (options.render_pixels > 0) {
    double pieces = 0, emitter_pieces = 0;
    for (const Surface& s : scene.surfaces) {
      const double n = s.convex ? 1.0 : double(s.triangles.size());
      pieces += n;
      if (scene.materials[s.material].IsEmitter()) emitter_pieces += n;
    }
    e->render =
        28 * options.render_pixels + 16 * el + 12 * std::min(pieces * emitter_pieces, 4194304.0);
    if (options.render_supersample) e->render += kEmbreeTriangleBytes * triangles;
  }
}

std::string Count(double n) {
  char buf[32];
  if (n < 1e7)
    std::snprintf(buf, sizeof buf, "%.0f", n);
  else
    std::snprintf(buf, sizeof buf, "%.2g", n);
  return buf;
}

// A whole-number read of a /sys or /proc file; 0 when absent or "max".
uint64_t ReadLimit(const char* path) {
  std::ifstream in(path);
  std::string text;
  if (!(in >> text) || text.empty() || !std::isdigit(static_cast<unsigned char>(text[0]))) return 0;
  errno = 0;
  const unsigned long long v = std::strtoull(text.c_str(), nullptr, 10);
  return errno == ERANGE ? 0 : uint64_t(v);
}

}  // namespace

uint64_t ParseMemorySize(const std::string& text) {
  const auto bad = [&](const std::string& why) {
    return UsageError("--max-memory '" + text + "': " + why +
                      " (expected a size like 8G, 512M, 64K or a number of bytes)");
  };
  size_t end = 0;
  while (end < text.size() &&
         (std::isdigit(static_cast<unsigned char>(text[end])) || text[end] == '.'))
    ++end;
  const std::string number = text.substr(0, end);
  std::string unit = text.substr(end);
  for (char& c : unit) c = char(std::toupper(static_cast<unsigned char>(c)));
  if (number.empty() || number.find('.') != number.rfind('.') || number == ".")
    throw bad("not a size");
  double scale = 1;
  if (!unit.empty()) {
    const std::string prefixes = "KMGT";
    const size_t k = prefixes.find(unit[0]);
    if (k != std::string::npos) {
      scale = std::pow(1024.0, double(k + 1));
      unit.erase(0, 1);
      if (unit == "IB" || unit == "B") unit.clear();
    } else if (unit == "B") {
      unit.clear();
    }
    if (!unit.empty()) throw bad("unknown unit");
  }
  double value = 0;
  if (!ParseDecimal(number, &value)) throw bad("not a size");
  const double bytes = value * scale;
  if (!(bytes >= 1)) throw bad("must be at least 1 byte");
  if (!(bytes < 9.2e18)) throw bad("too large");
  return uint64_t(bytes);
}

std::string FormatBytes(double bytes) {
  const char* units[] = {"bytes", "KiB", "MiB", "GiB", "TiB"};
  int u = 0;
  while (u < 4 && bytes >= 1024) bytes /= 1024, ++u;
  char buf[48];
  if (u == 0)
    std::snprintf(buf, sizeof buf, "%.0f bytes", bytes);
  else
    std::snprintf(buf, sizeof buf, "%.3g %s", bytes, units[u]);
  return buf;
}

uint64_t AvailableMemoryLimit() {
  const long pages = sysconf(_SC_PHYS_PAGES), page = sysconf(_SC_PAGESIZE);
  uint64_t limit = pages > 0 && page > 0 ? uint64_t(pages) * uint64_t(page) : 0;
  for (const char* cgroup :
       {"/sys/fs/cgroup/memory.max", "/sys/fs/cgroup/memory/memory.limit_in_bytes"}) {
    const uint64_t c = ReadLimit(cgroup);  // v1 says "no limit" with a huge number: min() keeps RAM
    if (c > 0 && (limit == 0 || c < limit)) limit = c;
  }
  return limit > 0 ? limit : uint64_t(4) << 30;  // unknown: assume a small machine, 4 GiB
}

uint64_t DefaultMaxMemory() {
  return uint64_t(0.8 * double(AvailableMemoryLimit()));
}

MemoryEstimate EstimateBeforeMeshing(const Scene& scene, const MeshOptions& mesh_options,
                                     const MemoryOptions& options) {
  MemoryEstimate e;
  e.before_meshing = true;
  if (!(mesh_options.mesh_size > 0) || !(mesh_options.patch_size > 0))
    return e;  // BuildMesh says why
  const MeshCounts least = MinimumMeshCounts(scene, mesh_options);
  e.elements = least.elements;
  e.patches = least.patches;
  e.vertices = 0.5 * least.elements;  // triangles; a grid of quads has about as many as elements
  const double gather = e.vertices;   // each vertex is gathered by at least one patch
  const double element_part = sizeof(MeshVertex) * e.vertices + sizeof(Element) * e.elements;
  const double patch_part = (sizeof(Patch) + kPatchPolygonBytes + sizeof(uint32_t)) * e.patches;
  e.mesh = element_part + patch_part + kGatherEntryBytes * gather;
  e.patch_bound = mesh_options.patch_size < mesh_options.mesh_size;  // then one element a patch
  AddSolveTerms(scene, options, &e);
  return e;
}

MemoryEstimate EstimateAfterMeshing(const Scene& scene, const Mesh& mesh,
                                    const MemoryOptions& options) {
  MemoryEstimate e;
  e.vertices = double(mesh.vertices.size());
  e.elements = double(mesh.elements.size());
  e.patches = double(mesh.patches.size());
  double patch_heap = 0;
  for (const Patch& p : mesh.patches)
    patch_heap += double(p.polygon.capacity() * sizeof(Vec3) + 16);
  e.mesh =
      double(mesh.vertices.capacity() * sizeof(MeshVertex) +
             mesh.elements.capacity() * sizeof(Element) + mesh.patches.capacity() * sizeof(Patch) +
             mesh.patch_gather_offset.capacity() * sizeof(uint32_t) +
             mesh.patch_gather_vertex.capacity() * sizeof(uint32_t) +
             mesh.patch_gather_weight.capacity() * sizeof(double) +
             mesh.surface_first_patch.capacity() * sizeof(uint32_t)) +
      patch_heap;
  e.patch_bound = e.patches * 2 > e.elements;  // about one element a patch: the patch size decides
  AddSolveTerms(scene, options, &e);
  return e;
}

namespace {
// 9000 → "9,000"; 0.5 → "0.5".
std::string Metres(double m) {
  char buffer[64];
  if (!(std::fabs(m) >= 1000 && std::fabs(m) < 1e15)) {
    std::snprintf(buffer, sizeof buffer, "%.3g", m);
    return buffer;
  }
  std::snprintf(buffer, sizeof buffer, "%.0f", std::round(m));
  std::string digits = buffer, out;
  for (size_t i = 0; i < digits.size(); ++i) {
    if (i > 0 && (digits.size() - i) % 3 == 0) out += ',';
    out += digits[i];
  }
  return out;
}
}  // namespace

std::string ScaleAdvice(const Scene& scene, const std::string& up) {
  const AABB box = scene.Bounds();
  if (box.Empty()) return "";
  const Vec3 size = box.hi - box.lo;
  if (!(std::max({size.x, size.y, size.z}) > kLargestPlausibleExtent)) return "";
  double faces_y = 0, faces_z = 0;
  for (const Surface& s : scene.surfaces) {
    faces_y += s.area * std::fabs(s.normal.y);
    faces_z += s.area * std::fabs(s.normal.z);
  }
  const bool y_up = (up.empty() || up == "z") && faces_y > faces_z;
  return "the scene is " + Metres(size.x) + " × " + Metres(size.y) + " × " + Metres(size.z) +
         " m; if the model is in millimetres use --scale 0.001" + (y_up ? " --up y" : "") +
         (y_up ? " (most of its area faces ±y: floors and ceilings of a Y-up model)" : "");
}

void CheckMemory(const MemoryEstimate& e, uint64_t max_memory, const MeshOptions& mesh_options,
                 const std::string& advice) {
  if (e.Total() <= double(max_memory)) return;
  char sizes[96];
  std::snprintf(sizes, sizeof sizes, " at --mesh-size %g m, --patch-size %g m",
                mesh_options.mesh_size, mesh_options.patch_size);
  const std::string least = e.before_meshing ? "at least " : "";
  throw ResourceError(
      "this solve needs about " + FormatBytes(e.Total()) + " (" + least + Count(e.vertices) +
      " vertices, " + Count(e.elements) + " elements, " + Count(e.patches) + " patches" + sizes +
      "), more than --max-memory " + FormatBytes(double(max_memory)) + "; use a larger " +
      (e.patch_bound ? "--patch-size" : "--mesh-size") +
      (e.render > 0.5 * e.Total()
           ? ", a smaller --size (the picture alone needs " + FormatBytes(e.render) + ")"
           : std::string()) +
      " or raise --max-memory" + (advice.empty() ? std::string() : "; " + advice));
}

uint64_t PeakResidentBytes() {
  struct rusage usage {};
  if (getrusage(RUSAGE_SELF, &usage) != 0) return 0;
  return uint64_t(usage.ru_maxrss) * 1024;  // Linux: kilobytes
}

}  // namespace beamrad
