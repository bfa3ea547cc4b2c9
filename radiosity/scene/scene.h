// radiosity/scene/scene.h — the scene as the modeller gave it.
//
// A Scene is a list of planar **surfaces** (one input polygon each, one
// material), in metres, with the up axis +Z after loading (readers apply
// --scale and --up). The surfaces are kept unmeshed: the beams use them as
// occluders (ALGORITHMS.md §3.4) and Embree traces against their triangles.
//
// Units:
//   Material::reflectance  diffuse reflectance ρ per RGB channel, in [0, 1].
//   Material::emission     emitted radiance Ke, W·sr⁻¹·m⁻² per channel (as
//                          Mitsuba and pbrt read MTL Ke). Exitance is π·Ke.
//
// Sides (#19; ALGORITHMS.md §8.3). A surface is one-sided: its front (the
// counter-clockwise side) reflects, its back is black and light reaching it is
// lost (booked as back-face power, solver.h). A surface whose material is
// `two_sided` (MGF's default `sides 2`, --two-sided for OBJ/PLY/OFF) is made into
// two by AddBackSides after loading: the surface and its **back**, the reversed
// polygon with the negated normal, the same material, name and source, appended
// after every input surface. Each side has its own patches, elements, receivers
// and radiosity; the two coplanar polygons block light together exactly as the one
// did (every visibility stage already treats a surface the same from both sides),
// and a ray starting ε in front of one side never meets the other (docs/
// VISIBILITY.md). A two-sided emitter emits from both sides (an MGF material's
// `ed` belongs to each side: "each surface must be made into two", MGF 2.0).
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "beams/math.h"
#include "util/rgb.h"

namespace beamrad {

struct Material {
  std::string name;
  Rgb reflectance{0.5};
  Rgb emission{0.0};  ///< radiance Ke, W·sr⁻¹·m⁻²
  /// Both faces of its surfaces are receivers (AddBackSides; header comment).
  bool two_sided = false;

  bool IsEmitter() const { return emission.r > 0 || emission.g > 0 || emission.b > 0; }
  /// Emitted exitance (W/m² per channel) of a Lambertian emitter: π · Ke.
  Rgb Exitance() const { return M_PI * emission; }
};

/// One planar input polygon with one material.
struct Surface {
  std::vector<Vec3> polygon;  ///< counter-clockwise seen from the front (normal side)
  Vec3 normal{0, 0, 1};       ///< unit normal from Newell's method
  double area = 0;
  uint32_t material = 0;
  std::string name;  ///< OBJ group/object name, MGF object, … (may be empty)
  /// Triangulation of `polygon` (indices into it); CGAL-constrained for concave polygons.
  std::vector<std::array<uint32_t, 3>> triangles;
  bool convex = true;
  std::string source;  ///< "file:line" of the face, for messages
  static constexpr uint32_t kNoTwin = 0xFFFFFFFFu;
  /// The other side of a two-sided surface (AddBackSides); kNoTwin for a one-sided one.
  uint32_t twin = kNoTwin;
  /// This is the generated back of surface `twin` (its polygon reversed).
  bool back = false;

  bool TwoSided() const { return twin != kNoTwin; }
};

/// A photometric luminaire placed by the scene file (MGF `ies`) or a placement
/// file (luminaires.h): where, how aimed and how scaled; the photometric file
/// is read when the solve starts (photometry.h).
struct LuminairePlacement {
  std::string file;    ///< photometric file (IES or .ldt), as resolved against its referrer
  Vec3 position{0.0};  ///< photometric centre, scene metres
  /// Where the luminaire's X, Y, Z axes point in the scene (unit vectors).
  std::array<Vec3, 3> axes{Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(0, 0, 1)};
  double multiplier = 1;  ///< on top of the file's own factors
  std::string source;     ///< "file:line" of the placement
};

struct Scene {
  std::vector<Material> materials;
  std::vector<Surface> surfaces;
  std::vector<LuminairePlacement> luminaires;  ///< MGF `ies` entities
  std::string name;  ///< scene name, e.g. file stem: used for default output names
  int warnings = 0;  ///< number of recoverable oddities dropped while loading

  AABB Bounds() const {
    AABB box;
    for (const Surface& s : surfaces)
      for (const Vec3& p : s.polygon) box.Extend(p);
    return box;
  }
  /// The side of surface s that a ray of direction `dir` meets from the front: s, or its twin
  /// when s faces away from the ray (a one-sided surface: s, met from behind).
  uint32_t FacingSide(uint32_t s, const Vec3& dir) const {
    const Surface& surface = surfaces[s];
    return surface.TwoSided() && Dot(surface.normal, dir) > 0 ? surface.twin : s;
  }
  /// "name" (or "unnamed"), " (back)" for a generated back side: for messages.
  std::string SurfaceLabel(uint32_t s) const {
    const Surface& surface = surfaces[s];
    return (surface.name.empty() ? std::string("unnamed") : surface.name) +
           (surface.back ? " (back)" : "");
  }
  /// Surfaces that are one side of a two-sided pair (both sides counted).
  size_t TwoSidedCount() const {
    size_t n = 0;
    for (const Surface& s : surfaces) n += s.TwoSided() ? 1 : 0;
    return n;
  }
  bool HasEmitters() const {
    for (const Surface& s : surfaces)
      if (materials[s.material].IsEmitter()) return true;
    return false;
  }
};

/// Calls f(surface index, vertices) for every convex piece of the scene: a convex surface whole,
/// a concave one as the triangles of its triangulation. The pieces are what the shadow pyramids
/// and the display pass test rays and shafts against.
template <typename F>
void ForEachConvexPiece(const Scene& scene, F&& f) {
  for (uint32_t s = 0; s < scene.surfaces.size(); ++s) {
    const Surface& surface = scene.surfaces[s];
    if (surface.convex) {
      f(s, surface.polygon);
    } else {
      for (const auto& t : surface.triangles)
        f(s,
          std::vector<Vec3>{surface.polygon[t[0]], surface.polygon[t[1]], surface.polygon[t[2]]});
    }
  }
}

/// Computes normal, area, convexity and triangulation of a freshly read polygon.
/// Returns false (and leaves *why filled) when the polygon must be dropped:
/// fewer than 3 distinct vertices or zero area. Throws InputError for NaN/inf.
/// Implemented in polygon_finish.cpp (concave polygons: CGAL, in polygon.cpp).
bool FinishSurface(Surface* surface, double scene_epsilon, std::string* why);

/// Makes every surface whose material is two_sided into two (header comment): a surface
/// whose reversed face is already in the scene (a sheet modelled with both faces, the same
/// vertices in the opposite order, whatever its material) is paired with it; every other
/// one gets a generated back appended after the input surfaces (so an input surface keeps
/// its index). Surfaces already paired are left alone. Returns the number of backs added.
/// Implemented in two_sided.cpp.
size_t AddBackSides(Scene* scene);

/// The back of `front`: the polygon reversed (its triangulation with it), the normal
/// negated, everything else copied; twin/back are left to the caller.
Surface ReversedSurface(const Surface& front);

}  // namespace beamrad
