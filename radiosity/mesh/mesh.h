// radiosity/mesh/mesh.h — surfaces → patches (shooters) → elements (receivers).
//
// Wallace 1989 / ALGORITHMS.md §1: radiosity lives at element **vertices**.
// Each surface is meshed on its own, so vertices are split wherever the normal
// or the material changes (surface borders); inside a surface the elements
// share vertices and there are no T-junctions:
//   - rectangles (parallelograms) become a regular grid of patches, each patch
//     a regular grid of elements, the element grid being a uniform refinement
//     of the patch grid;
//   - other polygons get a size-bounded CGAL constrained-Delaunay mesh at the
//     patch size, each patch triangle split uniformly into k² element triangles
//     with the same k on the whole surface (shared patch edges split alike).
// A surface lying on a larger coplanar one, facing the same way (a flush luminaire in a ceiling
// polygon, a rug on a floor), covers it: the larger surface's patches under it are dropped
// (mesh/surface_cuts.h, coplanar covers).
// The scene's surfaces stay unmeshed beside this mesh; they are the occluders.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "beams/epsilon.h"
#include "beams/math.h"
#include "scene/scene.h"
#include "util/progress.h"

namespace beamrad {

struct MeshVertex {
  Vec3 position;
  /// Where shadow rays start and form factors are evaluated: nudged by the ray
  /// epsilon along the surface normal and into one adjacent element, so that a
  /// vertex on a wall junction never starts its rays on (or behind) the
  /// neighbouring wall and sees that wall as the element's interior does.
  Vec3 ray_origin;
  uint32_t surface = 0;
};

/// A receiver element: a triangle (count 3) or a parallelogram (count 4),
/// vertices counter-clockwise seen from the surface's front.
struct Element {
  std::array<uint32_t, 4> v{};
  uint8_t count = 3;
  uint32_t patch = 0;
  uint32_t surface = 0;
  double area = 0;
};

/// A shooter: a convex triangle or parallelogram, a union of whole elements.
struct Patch {
  std::vector<Vec3> polygon;
  Vec3 centroid{0.0};
  double area = 0;
  uint32_t surface = 0;
  uint32_t first_element = 0;
  uint32_t element_count = 0;
};

struct MeshOptions {
  double patch_size = 1.0;  ///< metres, longest patch edge (about)
  double mesh_size = 0.25;  ///< metres, longest element edge (about)
  /// Told how far BuildMesh is (empty: nothing): the surface cuts, then the surfaces
  /// triangulated (in parallel) and meshed, then the ray origins and the patches' gather; the
  /// fraction rises to 1. It cannot change the mesh.
  ProgressCallback progress;
};

struct Mesh {
  std::vector<MeshVertex> vertices;
  std::vector<Element> elements;  ///< grouped by patch: patch p owns [first_element, +count)
  std::vector<Patch> patches;
  /// Area-weighted gather of vertex values onto patches (ALGORITHMS.md §1):
  /// value_p = Σ_k weight[k] · value[vertex[k]] for k in [offset[p], offset[p+1]).
  /// Weight = Σ over the patch's elements e containing the vertex of A_e / (n_e · A_p).
  std::vector<uint32_t> patch_gather_offset;
  std::vector<uint32_t> patch_gather_vertex;
  std::vector<double> patch_gather_weight;
  /// Per surface, the range of its patches [surface_first_patch[s], surface_first_patch[s+1]).
  std::vector<uint32_t> surface_first_patch;
  /// Per surface, the surfaces covering it (mesh/surface_cuts.h, coplanar covers): where a
  /// point of s lies under one of them, that one is what is there (the display pass shows it).
  std::vector<std::vector<uint32_t>> surface_covers;
};

/// Lower bounds on what BuildMesh makes, from the surfaces alone (no meshing):
/// a surface of area A and extent L (its bounding box's diagonal / √3) gets at
/// least max(1, A/s², L/s) elements of --mesh-size s and as many patches of
/// --patch-size; every patch has at least one element. memory_budget.h uses
/// them to refuse an absurd size before the mesher fills the memory.
struct MeshCounts {
  double elements = 0, patches = 0;
  double area = 0;  ///< m², all surfaces
};
MeshCounts MinimumMeshCounts(const Scene& scene, const MeshOptions& options);

/// Meshes every surface. `ray_epsilon` (metres) is the scene-scale offset used
/// for ray origins. Throws UsageError for absurd sizes (≤ 0, NaN, or a mesh
/// that would exceed `max_elements`: estimated from the surface areas and
/// extents before any meshing, then checked surface by surface), and
/// InputError naming the surface when its polygon cannot be meshed.
Mesh BuildMesh(const Scene& scene, const MeshOptions& options, double ray_epsilon,
               size_t max_elements = 50'000'000);

/// The scene-relative epsilon of strict plane tests (umbra, shafts, planarity):
/// 1e-6 × the scene's bounding-box diagonal, at least 1e-9 m.
double SceneEpsilon(const Scene& scene);

/// The shadow-ray offset ε of docs/VISIBILITY.md (origin nudge and shortening at
/// the source end): RayEpsilonForDiagonal of the scene's diagonal (beams/epsilon.h,
/// 2e-5 × the diagonal, at least 1e-6 m: 0.2 mm for a 10 m building).
double RayEpsilon(const Scene& scene);

/// The margin of the list ray test (beams/shaft.h SegmentHitsPiece) for this scene: about 30
/// float ulps of its largest coordinate, 2e-6 × (largest |coordinate| + diagonal). A list test
/// decides only beyond it and hands anything nearer to Embree, whose float rounding it covers.
double ListRayMargin(const Scene& scene);

}  // namespace beamrad
