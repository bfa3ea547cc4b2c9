#include "mesh/mesh.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <set>
#include <string>
#include <tuple>

#include "beams/check.h"
#include "mesh/surface_cuts.h"
#include "scene/coplanar_covers.h"
#include "scene/polygon.h"
#include "util/error.h"

namespace beamrad {

double SceneEpsilon(const Scene& scene) {
  return std::max(1e-9, 1e-6 * scene.Bounds().Diagonal());
}

double RayEpsilon(const Scene& scene) {
  return RayEpsilonForDiagonal(scene.Bounds().Diagonal());
}

double ListRayMargin(const Scene& scene) {
  const AABB bounds = scene.Bounds();
  const double largest =
      std::max({std::fabs(bounds.lo.x), std::fabs(bounds.lo.y), std::fabs(bounds.lo.z),
                std::fabs(bounds.hi.x), std::fabs(bounds.hi.y), std::fabs(bounds.hi.z)});
  return 2e-6 * (largest + bounds.Diagonal()) + 1e-12;
}

namespace {

bool IsParallelogram(const std::vector<Vec3>& p) {
  if (p.size() != 4) return false;
  const double scale = Length(p[2] - p[0]) + Length(p[3] - p[1]);
  if (Length((p[0] + p[2]) - (p[1] + p[3])) > 1e-9 * scale) return false;
  return true;
}

std::string Metres(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g m", x);
  return buf;
}

int Divisions(double length, double size) {
  return std::max(1, int(std::ceil(length / size - 1e-9)));
}

// The shares of the bar at the end of each phase of MeshBuilder::Build, from the MGF office
// (scenes/mgf/office.mgf --up y, 18373 surfaces, 7 to 11 s on 2 busy cores): the cuts 1 %, the
// triangulations about 80 %, the surfaces' meshing 18 %, the ray origins and the gather < 1 %.
constexpr double kCutsShare = 0.01, kTriangulatedShare = 0.8, kMeshedShare = 0.99;

class MeshBuilder {
 public:
  MeshBuilder(const Scene& scene, const MeshOptions& options, double ray_epsilon,
              size_t max_elements)
      : scene_(scene),
        options_(options),
        eps_(ray_epsilon),
        cut_epsilon_(SceneEpsilon(scene)),
        max_elements_(max_elements) {}

  // Progress (MeshOptions::progress): the phases' shares of the bar are their shares of the time
  // on the MGF office (kCutsShare, …).
  Mesh Build() {
    const ProgressCallback* progress = &options_.progress;
    const size_t n = scene_.surfaces.size();
    if (*progress) (*progress)(0, "surface cuts");
    mesh_.surface_first_patch.push_back(0);
    const SurfaceCuts surface_cuts = ComputeSurfaceCuts(scene_, cut_epsilon_);
    const std::vector<std::vector<CutSegment>>& cuts = surface_cuts.cuts;
    ProgressCounter triangulated(progress, n, "surfaces triangulated", kCutsShare,
                                 kTriangulatedShare);
    TriangulateGeneralSurfaces(cuts, &triangulated);
    triangulated.Finish();
    ProgressCounter meshed(progress, n, "surfaces meshed", kTriangulatedShare, kMeshedShare);
    for (uint32_t s = 0; s < n; ++s) {
      const Surface& surface = scene_.surfaces[s];
      const size_t first_element = mesh_.elements.size();
      const size_t first_patch = mesh_.patches.size(), first_vertex = mesh_.vertices.size();
      if (!IsParallelogram(surface.polygon) || !MeshParallelogram(s, surface, cuts[s]))
        MeshGeneral(s, surface);
      if (!surface_cuts.covers[s].empty())
        DropCoveredPatches(surface_cuts.covers[s], first_patch, first_element, first_vertex);
      SplitVerticesOnCuts(surface, cuts[s], first_element);
      mesh_.surface_first_patch.push_back(uint32_t(mesh_.patches.size()));
      meshed.Add();
    }
    meshed.Finish();
    mesh_.surface_covers = surface_cuts.covers;
    FinishRayOrigins();
    BuildGather();
    if (*progress)
      (*progress)(1, std::to_string(mesh_.elements.size()) + " elements, " +
                         std::to_string(mesh_.patches.size()) + " patches");
    return std::move(mesh_);
  }

 private:
  void CheckBudget(size_t extra) const {
    if (mesh_.elements.size() + extra > max_elements_)
      throw UsageError("--mesh-size " + Metres(options_.mesh_size) + " would create more than " +
                       std::to_string(max_elements_) + " elements; choose a larger mesh size");
  }

  uint32_t AddVertex(const Vec3& p, uint32_t surface) {
    mesh_.vertices.push_back({p, p, surface});
    return uint32_t(mesh_.vertices.size() - 1);
  }

  void AddElement(const Element& e) { mesh_.elements.push_back(e); }

  void StartPatch(uint32_t surface, std::vector<Vec3> polygon) {
    Patch patch;
    patch.polygon = std::move(polygon);
    patch.area = PolygonArea(patch.polygon);
    patch.centroid = PolygonCentroidOfVertices(patch.polygon);
    patch.surface = surface;
    patch.first_element = uint32_t(mesh_.elements.size());
    mesh_.patches.push_back(std::move(patch));
  }
  void EndPatch() {
    Patch& patch = mesh_.patches.back();
    patch.element_count = uint32_t(mesh_.elements.size()) - patch.first_element;
  }

  // Rectangles and parallelograms: a patch grid refined uniformly into an
  // element grid, so patch borders are element borders and no T-junctions
  // arise. Cuts parallel to the sides (walls standing on a floor) add grid
  // lines; returns false when a cut is oblique, for the general mesher.
  // The parameters along the sides a = p1 − p0 and b = p3 − p0 at which the
  // cuts cross the parallelogram; false when a cut is oblique.
  bool ParallelogramBreaks(const Surface& surface, const std::vector<CutSegment>& cuts,
                           std::vector<double>* breaks_a, std::vector<double>* breaks_b) const {
    const Vec3 origin = surface.polygon[0];
    const Vec3 a = surface.polygon[1] - origin, b = surface.polygon[3] - origin;
    // Parameters (α, β) of a point origin + α a + β b.
    const double aa = Dot(a, a), ab = Dot(a, b), bb = Dot(b, b), det = aa * bb - ab * ab;
    auto params = [&](const Vec3& p, double* alpha, double* beta) {
      const Vec3 d = p - origin;
      const double da = Dot(d, a), db = Dot(d, b);
      *alpha = (bb * da - ab * db) / det;
      *beta = (aa * db - ab * da) / det;
    };
    *breaks_a = {0.0, 1.0};
    *breaks_b = {0.0, 1.0};
    const double tol_a = cut_epsilon_ / Length(a), tol_b = cut_epsilon_ / Length(b);
    for (const CutSegment& cut : cuts) {
      double a0, b0, a1, b1;
      params(cut.a, &a0, &b0);
      params(cut.b, &a1, &b1);
      if (std::fabs(a1 - a0) <= tol_a)
        breaks_a->push_back(0.5 * (a0 + a1));
      else if (std::fabs(b1 - b0) <= tol_b)
        breaks_b->push_back(0.5 * (b0 + b1));
      else
        return false;
    }
    return true;
  }

  bool MeshParallelogram(uint32_t s, const Surface& surface, const std::vector<CutSegment>& cuts) {
    std::vector<double> breaks_a, breaks_b;
    if (!ParallelogramBreaks(surface, cuts, &breaks_a, &breaks_b)) return false;
    const Vec3 origin = surface.polygon[0];
    const Vec3 a = surface.polygon[1] - origin, b = surface.polygon[3] - origin;
    const double tol_a = cut_epsilon_ / Length(a), tol_b = cut_epsilon_ / Length(b);
    const std::vector<double> lines_a = GridLines(breaks_a, Length(a), tol_a);
    const std::vector<double> lines_b = GridLines(breaks_b, Length(b), tol_b);
    // lines_* hold element grid lines; patch_* the indices of the patch lines among them.
    const std::vector<int> patch_a = PatchLines(lines_a, Length(a), tol_a, breaks_a);
    const std::vector<int> patch_b = PatchLines(lines_b, Length(b), tol_b, breaks_b);
    const int nu = int(lines_a.size()) - 1, nv = int(lines_b.size()) - 1;
    CheckBudget(size_t(nu) * size_t(nv));
    const uint32_t base = uint32_t(mesh_.vertices.size());
    for (int j = 0; j <= nv; ++j)
      for (int i = 0; i <= nu; ++i) AddVertex(origin + lines_a[i] * a + lines_b[j] * b, s);
    auto vid = [&](int i, int j) { return base + uint32_t(j * (nu + 1) + i); };
    const double full_area = Length(Cross(a, b));
    for (size_t qj = 0; qj + 1 < patch_b.size(); ++qj) {
      for (size_t qi = 0; qi + 1 < patch_a.size(); ++qi) {
        const int i0 = patch_a[qi], i1 = patch_a[qi + 1], j0 = patch_b[qj], j1 = patch_b[qj + 1];
        const Vec3 p0 = origin + lines_a[i0] * a + lines_b[j0] * b;
        const Vec3 da = (lines_a[i1] - lines_a[i0]) * a, db = (lines_b[j1] - lines_b[j0]) * b;
        StartPatch(s, {p0, p0 + da, p0 + da + db, p0 + db});
        const uint32_t patch = uint32_t(mesh_.patches.size() - 1);
        for (int j = j0; j < j1; ++j) {
          for (int i = i0; i < i1; ++i) {
            Element e;
            e.v = {vid(i, j), vid(i + 1, j), vid(i + 1, j + 1), vid(i, j + 1)};
            e.count = 4;
            e.patch = patch;
            e.surface = s;
            e.area = full_area * (lines_a[i + 1] - lines_a[i]) * (lines_b[j + 1] - lines_b[j]);
            AddElement(e);
          }
        }
        EndPatch();
      }
    }
    return true;
  }

  // Sorted, merged break parameters in [0, 1].
  static std::vector<double> MergeBreaks(std::vector<double> breaks, double tol) {
    for (double& t : breaks) t = std::clamp(t, 0.0, 1.0);
    std::sort(breaks.begin(), breaks.end());
    std::vector<double> merged;
    for (double t : breaks)
      if (merged.empty() || t - merged.back() > tol) merged.push_back(t);
    if (merged.back() < 1.0) merged.back() = 1.0;  // keep the far edge exact
    merged.front() = 0.0;
    return merged;
  }

  // Element grid lines: each interval between breaks is cut into patches of at
  // most patch_size, each patch into elements of at most mesh_size.
  std::vector<double> GridLines(const std::vector<double>& breaks, double length,
                                double tol) const {
    const std::vector<double> merged = MergeBreaks(breaks, tol);
    std::vector<double> lines = {0.0};
    for (size_t k = 0; k + 1 < merged.size(); ++k) {
      const double span = (merged[k + 1] - merged[k]) * length;
      const int patches = Divisions(span, options_.patch_size);
      const int per_patch = Divisions(span / patches, options_.mesh_size);
      const int n = patches * per_patch;
      for (int i = 1; i <= n; ++i)
        lines.push_back(i == n ? merged[k + 1] : merged[k] + (merged[k + 1] - merged[k]) * i / n);
    }
    return lines;
  }

  std::vector<int> PatchLines(const std::vector<double>& lines, double length, double tol,
                              const std::vector<double>& breaks) const {
    const std::vector<double> merged = MergeBreaks(breaks, tol);
    std::vector<int> patch_lines = {0};
    int index = 0;
    for (size_t k = 0; k + 1 < merged.size(); ++k) {
      const double span = (merged[k + 1] - merged[k]) * length;
      const int patches = Divisions(span, options_.patch_size);
      const int per_patch = Divisions(span / patches, options_.mesh_size);
      for (int p = 0; p < patches; ++p) {
        index += per_patch;
        patch_lines.push_back(index);
      }
    }
    (void)lines;
    return patch_lines;
  }

  // The constrained-Delaunay patches of one surface (MeshPolygonCDTWithCuts).
  struct PatchTriangulation {
    bool done = false;
    std::string error;  // an InputError's message, rethrown in surface order
    std::vector<Vec3> points;
    std::vector<std::array<uint32_t, 3>> triangles;
  };

  void Triangulate(const Surface& surface, const std::vector<CutSegment>& cuts,
                   PatchTriangulation* out) const {
    std::vector<std::pair<Vec3, Vec3>> constraints;
    for (const CutSegment& c : cuts) constraints.push_back({c.a, c.b});
    try {
      MeshPolygonCDTWithCuts(surface.polygon, surface.normal, options_.patch_size, constraints,
                             &out->points, &out->triangles);
    } catch (const InputError& e) {
      out->error = surface.source + ": " + e.what();
    }
    out->done = true;
  }

  // The CGAL triangulations (most of the meshing time on models of many small
  // polygons, such as tessellated spheres) are independent per surface: they
  // run in parallel, each into its own slot, and the mesh is assembled from
  // them in surface order afterwards, so it does not depend on the threads.
  void TriangulateGeneralSurfaces(const std::vector<std::vector<CutSegment>>& cuts,
                                  ProgressCounter* progress) {
    triangulations_.assign(scene_.surfaces.size(), {});
    tbb::parallel_for(size_t(0), scene_.surfaces.size(), [&](size_t s) {
      const Surface& surface = scene_.surfaces[s];
      std::vector<double> breaks_a, breaks_b;
      if (!IsParallelogram(surface.polygon) ||
          !ParallelogramBreaks(surface, cuts[s], &breaks_a, &breaks_b))
        Triangulate(surface, cuts[s], &triangulations_[s]);
      progress->Add();
    });
  }

  // Other polygons: CGAL constrained-Delaunay patches of size ≤ patch_size,
  // each split into k² triangles with one k per surface. Lattice points on a
  // patch edge are keyed by the edge's end points, so neighbours share them.
  void MeshGeneral(uint32_t s, const Surface& surface) {
    PatchTriangulation& cdt = triangulations_[s];
    BEAMRAD_CHECK(cdt.done, "every surface the general mesher takes was triangulated");
    if (!cdt.error.empty()) throw InputError(cdt.error);
    const std::vector<Vec3> points = std::move(cdt.points);
    const std::vector<std::array<uint32_t, 3>> triangles = std::move(cdt.triangles);
    double longest = 0;
    for (const auto& t : triangles)
      for (int k = 0; k < 3; ++k)
        longest = std::max(longest, Length(points[t[k]] - points[t[(k + 1) % 3]]));
    const int k = Divisions(longest, options_.mesh_size);
    CheckBudget(triangles.size() * size_t(k) * size_t(k));

    // Key: (lo, hi, step) for a lattice point on the edge lo→hi (corners: (v, v, 0));
    // interior points are never shared and get (kInterior, triangle, i·(k+1)+j).
    constexpr uint32_t kInterior = 0xFFFFFFFFu;
    std::map<std::tuple<uint32_t, uint32_t, uint32_t>, uint32_t> lattice;
    auto lattice_vertex = [&](uint32_t tri, const std::array<uint32_t, 3>& t, int i, int j) {
      // Barycentric lattice point (i, j, l = k − i − j) weights corners t0, t1, t2.
      const int l = k - i - j;
      std::tuple<uint32_t, uint32_t, uint32_t> key;
      auto on_edge = [&](uint32_t va, uint32_t vb, int steps_from_a) {
        if (va < vb) return std::make_tuple(va, vb, uint32_t(steps_from_a));
        return std::make_tuple(vb, va, uint32_t(k - steps_from_a));
      };
      if (i == k)
        key = {t[1], t[1], 0};
      else if (j == k)
        key = {t[2], t[2], 0};
      else if (l == k)
        key = {t[0], t[0], 0};
      else if (j == 0)
        key = on_edge(t[0], t[1], i);
      else if (i == 0)
        key = on_edge(t[0], t[2], j);
      else if (l == 0)
        key = on_edge(t[1], t[2], j);
      else
        key = {kInterior, tri, uint32_t(i * (k + 1) + j)};
      auto it = lattice.find(key);
      if (it != lattice.end()) return it->second;
      const Vec3 p =
          (double(l) * points[t[0]] + double(i) * points[t[1]] + double(j) * points[t[2]]) /
          double(k);
      const uint32_t id = AddVertex(p, s);
      lattice.emplace(key, id);
      return id;
    };

    for (uint32_t tri = 0; tri < triangles.size(); ++tri) {
      const auto& t = triangles[tri];
      StartPatch(s, {points[t[0]], points[t[1]], points[t[2]]});
      const uint32_t patch = uint32_t(mesh_.patches.size() - 1);
      const double area = mesh_.patches.back().area / double(k * k);
      for (int j = 0; j < k; ++j) {
        for (int i = 0; i + j < k; ++i) {
          Element up;
          up.v = {lattice_vertex(tri, t, i, j), lattice_vertex(tri, t, i + 1, j),
                  lattice_vertex(tri, t, i, j + 1), 0};
          up.count = 3;
          up.patch = patch;
          up.surface = s;
          up.area = area;
          AddElement(up);
          if (i + j + 1 < k) {
            Element down = up;
            down.v = {lattice_vertex(tri, t, i + 1, j), lattice_vertex(tri, t, i + 1, j + 1),
                      lattice_vertex(tri, t, i, j + 1), 0};
            AddElement(down);
          }
        }
      }
      EndPatch();
    }
  }

  // Coplanar covers (scene/coplanar_covers.h): the surface's patches whose centroid lies under a
  // cover go, with their elements and the vertices no other element of the surface uses. The
  // cover's edges are cuts of the surface, so each patch lies wholly under a cover or wholly beside
  // it.
  void DropCoveredPatches(const std::vector<uint32_t>& covers, size_t first_patch,
                          size_t first_element, size_t first_vertex) {
    std::vector<Patch> patches;
    std::vector<Element> elements;
    for (size_t p = first_patch; p < mesh_.patches.size(); ++p) {
      const Patch& patch = mesh_.patches[p];
      bool covered = false;
      for (uint32_t t : covers) covered |= PointUnderCover(scene_.surfaces[t], patch.centroid);
      if (covered) continue;
      patches.push_back(patch);
      patches.back().first_element = uint32_t(first_element + elements.size());
      for (uint32_t e = patch.first_element; e < patch.first_element + patch.element_count; ++e) {
        elements.push_back(mesh_.elements[e]);
        elements.back().patch = uint32_t(first_patch + patches.size() - 1);
      }
    }
    // (Never every patch: a cover is smaller than the surface. Should its patches all lie under
    // covers, it keeps them, as before covers.)
    if (patches.empty()) return;
    // The vertices still used, renumbered in their order.
    constexpr uint32_t kUnused = UINT32_MAX, kUsed = UINT32_MAX - 1;
    std::vector<uint32_t> renumber(mesh_.vertices.size() - first_vertex, kUnused);
    for (const Element& el : elements)
      for (int k = 0; k < el.count; ++k) renumber[el.v[k] - first_vertex] = kUsed;
    uint32_t next = uint32_t(first_vertex);
    for (size_t v = 0; v < renumber.size(); ++v)
      if (renumber[v] == kUsed) {
        mesh_.vertices[next] = mesh_.vertices[first_vertex + v];
        renumber[v] = next++;
      }
    mesh_.vertices.resize(next);
    for (Element& el : elements)
      for (int k = 0; k < el.count; ++k) el.v[k] = renumber[el.v[k] - first_vertex];
    mesh_.patches.resize(first_patch);
    mesh_.patches.insert(mesh_.patches.end(), patches.begin(), patches.end());
    mesh_.elements.resize(first_element);
    mesh_.elements.insert(mesh_.elements.end(), elements.begin(), elements.end());
  }

  // Radiosity is discontinuous across a cut (lit on one side of a wall's
  // foot, dark on the other): a vertex on a cut gets one copy per side, each
  // used by the elements on that side only and nudged into them, so neither
  // the vertex values nor the patch gather carry light across the wall.
  void SplitVerticesOnCuts(const Surface& surface, const std::vector<CutSegment>& cuts,
                           size_t first_element) {
    if (cuts.empty()) return;
    const double tol = 10 * cut_epsilon_;
    std::map<std::pair<uint32_t, std::vector<int8_t>>, uint32_t> copies;
    std::set<uint32_t> original_used;
    std::vector<int8_t> signature;
    for (size_t e = first_element; e < mesh_.elements.size(); ++e) {
      Element& el = mesh_.elements[e];
      Vec3 centre(0.0);
      for (int k = 0; k < el.count; ++k) centre += mesh_.vertices[el.v[k]].position;
      centre /= double(el.count);
      for (int k = 0; k < el.count; ++k) {
        const Vec3 p = mesh_.vertices[el.v[k]].position;
        signature.clear();
        bool on_cut = false;
        for (const CutSegment& cut : cuts) {
          const Vec3 d = cut.b - cut.a;
          const double t = std::clamp(Dot(p - cut.a, d) / LengthSquared(d), 0.0, 1.0);
          if (Length(p - (cut.a + t * d)) > tol) {
            signature.push_back(0);
            continue;
          }
          on_cut = true;
          const double side = Dot(Cross(surface.normal, d), centre - cut.a);
          signature.push_back(side > 0 ? 1 : -1);
        }
        if (!on_cut) continue;
        auto [it, inserted] = copies.emplace(std::make_pair(el.v[k], signature), 0u);
        if (inserted) {
          // The first side seen keeps the original vertex; others get a copy.
          const bool original_taken = !original_used.insert(el.v[k]).second;
          it->second = original_taken ? AddVertex(p, el.surface) : el.v[k];
        }
        el.v[k] = it->second;
      }
    }
  }

  // Shadow rays leave from just above the surface and just inside one adjacent
  // element, so that a vertex on a wall/floor junction does not start on the
  // wall's plane (the classic light leak, ALGORITHMS.md §1.1 and §7).
  void FinishRayOrigins() {
    std::vector<char> done(mesh_.vertices.size(), 0);
    for (const Element& e : mesh_.elements) {
      Vec3 centre(0.0);
      for (int k = 0; k < e.count; ++k) centre += mesh_.vertices[e.v[k]].position;
      centre /= double(e.count);
      const Vec3& normal = scene_.surfaces[e.surface].normal;
      for (int k = 0; k < e.count; ++k) {
        MeshVertex& v = mesh_.vertices[e.v[k]];
        if (done[e.v[k]]) continue;
        done[e.v[k]] = 1;
        Vec3 inward = centre - v.position;
        const double len = Length(inward);
        const double step = std::min(eps_, 0.25 * len);
        v.ray_origin = v.position + eps_ * normal + (len > 0 ? (step / len) * inward : Vec3(0.0));
      }
    }
  }

  void BuildGather() {
    mesh_.patch_gather_offset.push_back(0);
    for (const Patch& patch : mesh_.patches) {
      // A degenerate patch would spread NaN through the whole solution.
      if (!(patch.area > 0) || !std::isfinite(patch.area))
        throw InputError(scene_.surfaces[patch.surface].source +
                         ": the mesher produced a patch of zero area on this surface "
                         "(degenerate or self-touching polygon?)");
      std::map<uint32_t, double> weights;
      for (uint32_t e = patch.first_element; e < patch.first_element + patch.element_count; ++e) {
        const Element& el = mesh_.elements[e];
        for (int k = 0; k < el.count; ++k) weights[el.v[k]] += el.area / (el.count * patch.area);
      }
      for (const auto& [vertex, weight] : weights) {
        mesh_.patch_gather_vertex.push_back(vertex);
        mesh_.patch_gather_weight.push_back(weight);
      }
      mesh_.patch_gather_offset.push_back(uint32_t(mesh_.patch_gather_vertex.size()));
    }
  }

  const Scene& scene_;
  MeshOptions options_;
  double eps_;
  double cut_epsilon_;
  size_t max_elements_;
  std::vector<PatchTriangulation> triangulations_;
  Mesh mesh_;
};

}  // namespace

MeshCounts MinimumMeshCounts(const Scene& scene, const MeshOptions& options) {
  MeshCounts counts;
  for (const Surface& s : scene.surfaces) {
    AABB box;
    for (const Vec3& p : s.polygon) box.Extend(p);
    const double extent = box.Diagonal() / std::sqrt(3.0);
    const auto at_least = [&](double size) {
      return std::max({1.0, s.area / (size * size), extent / size});
    };
    counts.area += s.area;
    counts.elements += at_least(options.mesh_size);
    counts.patches += at_least(options.patch_size);
  }
  counts.elements = std::max(counts.elements, counts.patches);
  return counts;
}

Mesh BuildMesh(const Scene& scene, const MeshOptions& options, double ray_epsilon,
               size_t max_elements) {
  if (!(options.patch_size > 0) || !std::isfinite(options.patch_size))
    throw UsageError("--patch-size must be a positive number of metres");
  if (!(options.mesh_size > 0) || !std::isfinite(options.mesh_size))
    throw UsageError("--mesh-size must be a positive number of metres");
  // Before any meshing (--mesh-size 1e-9 would otherwise fill the memory first).
  const MeshCounts least = MinimumMeshCounts(scene, options);
  for (const auto& [name, size, count] :
       {std::tuple<const char*, double, double>{"--patch-size", options.patch_size, least.patches},
        std::tuple<const char*, double, double>{"--mesh-size", options.mesh_size,
                                                least.elements}}) {
    if (count > double(max_elements)) {
      char buf[256];
      std::snprintf(buf, sizeof buf,
                    "%s %g m would create more than %zu elements (%.3g m² of surfaces); choose a "
                    "larger size",
                    name, size, max_elements, least.area);
      throw UsageError(buf);
    }
  }
  Mesh mesh = MeshBuilder(scene, options, ray_epsilon, max_elements).Build();
  // Invariants every later stage indexes by without checking.
  for (const Element& e : mesh.elements) {
    BEAMRAD_CHECK(e.count == 3 || e.count == 4, "an element is a triangle or a quad");
    BEAMRAD_CHECK(e.patch < mesh.patches.size(), "element patch index in range");
    for (int k = 0; k < e.count; ++k)
      BEAMRAD_CHECK(e.v[k] < mesh.vertices.size(), "element vertex index in range");
  }
  for (uint32_t v : mesh.patch_gather_vertex)
    BEAMRAD_CHECK(v < mesh.vertices.size(), "patch gather vertex index in range");
  return mesh;
}

}  // namespace beamrad
