// radiosity/generators/scene_generators.h — deterministic test scenes written as OBJ + MTL.
//
// `beamrad gen KIND -o FILE.obj` calls GenerateScene, which writes FILE.obj
// (with `mtllib FILE.mtl`) and FILE.mtl next to it, both through
// WriteStringAtomically. The output depends only on the kind and the
// options: the random numbers come from std::mt19937_64 (fully specified by
// the standard) mapped to [0, 1) as (rng() >> 11) · 2⁻⁵³ — never through
// std::uniform_*_distribution, whose results differ between standard
// libraries — and numbers are printed with std::to_chars (6 decimals, no
// locale), so a seed gives byte-identical files on every platform.
//
// Conventions, as in scenes/office.obj: metres, +Z up, every face an
// axis-aligned (hence planar, convex) rectangle, counter-clockwise seen from
// its front, the front towards the air: faces of solids point out of the
// solid, faces of rooms point into the room. Closed shells are modelled by
// their inner faces only (nothing outside emits or is seen). Ke is radiance,
// W·sr⁻¹·m⁻² (scene.h); 179 lm/W converts neutral W/m² to lux.
//
// KINDS
//
// office-floor — an office floor of rooms_x × rooms_y rooms (default 4 × 3).
//   Rooms: interior 4.0 (x) × 3.5 (y) × 2.8 m, room (ix, iy) at
//   x ∈ [4.15 ix, 4.15 ix + 4], y ∈ [3.65 iy, 3.65 iy + 3.5], z ∈ [0, 2.8],
//   separated by solid 0.15 m walls. Each room is a closed box of six inner
//   faces (its own floor and ceiling, bounded by its walls; the floor does not
//   run under the walls); the exterior walls have no outer faces.
//   Doors: 0.9 × 2.1 m openings (no leaf), each with its four reveal faces
//   (two jambs, lintel underside, threshold), the wall faces around it split
//   into three rectangles. The doors form a seeded random spanning tree of
//   all rooms but the sealed one, plus about one in four of the remaining
//   neighbour pairs (loops), so every room but one is reachable and not every
//   neighbour pair has a door.
//   The sealed room is the last one, (rooms_x−1, rooms_y−1) — a corner, so
//   that leaving it out never disconnects the others. It has no door but is
//   always lit by its own luminaires.
//   Light: lit rooms have two ceiling luminaires, single-sided emitting
//   1.2 × 0.3 m rectangles 1 cm below the ceiling facing down, at a quarter
//   and three quarters of the room's depth, Ke = 16 (mid-room at desk height
//   335 lx direct, about 440 lx with interreflection). About one in four of
//   the other rooms ((n+1)/4 of the n non-sealed rooms, seeded) has no
//   luminaire and is lit only through its doors.
//   Suspended acoustic panels: in max(1, N/3) seeded rooms, a closed
//   2.4 × 0.9 × 0.03 m box hanging 0.27 m below the ceiling between the two
//   luminaire positions.
//   Furniture per room, seeded positions on a 1 cm grid, axis-aligned,
//   optionally turned by 90°: a desk (1.4 × 0.7 m, a 30 mm top at 0.74 m as a
//   closed box on four 50 mm legs modelled by their side faces), a cabinet
//   (1.0 × 0.45 × 1.9 m block) and a chair (0.5 × 0.5 × 0.8 m block), placed
//   in that order; blocks have no bottom face (they stand on the floor). Pieces keep 0.1 m
//   from the walls, 0.15 m from each other, and clear of a 1.0 m deep zone in
//   front of each door; a piece that finds no place in 200 tries is left out.
//   Materials: walls ρ 0.6, floor 0.2, ceiling 0.7, desk 0.55/0.38/0.22,
//   chair 0.15/0.2/0.35, cabinet 0.5, acoustic_panel 0.8, luminaire ρ 0.8
//   Ke 16. Groups: room<ix>_<iy>_<part> (floor, ceiling, walls, luminaire,
//   panel, desk0, cabinet, chair0) and door<k> for the reveals.
//   The `# camera:` comment stands in the first lit room that has a door.
//   Default size: 12 rooms, 10–14 doors, about 590 faces and 21 000 elements
//   at the default mesh (0.25 m elements, 1 m patches; seeds 1–5 give
//   20 900–21 300).
//
// cubes — the survey's random-cubes scene (Hasenfratz & Ghazanfarpour 1998,
//   2 060 cubes = 12 360 polygons): a closed room 30 × 30 × 15 m (six inner
//   faces, ρ 0.6) holding `cubes` axis-aligned cubes (6 outward faces each,
//   ρ 0.5) of edge 0.2–1.2 m at random positions inside it (overlaps allowed,
//   as in the survey), 5 cm clear of the room's faces. min(8, cubes) of them,
//   evenly spread over the index range, emit (material cube_light, ρ 0.8,
//   Ke 40). Groups: room, cube_<k>. Polygons: 6 · cubes + 6 (12 366);
//   about 246 000 elements at the default mesh (58 000 of them the room's).
//
// city — the survey's virtual city (9 114 polygons, lit by the sky): a
//   street grid of B × B square blocks (B = blocks, default 13), 40 m blocks
//   and 12 m streets. Each block has 2 × 5 lots of 20 × 8 m; each lot holds a
//   box building (4 outward walls + a flat roof, no bottom) inset 1–4 m (x)
//   and 0.5–1.5 m (y) from the lot's edges, 6–36 m high plus up to 30 m more
//   towards the centre of the city (heights on a 0.5 m grid), except one empty
//   lot per block row (a square). The ground z = 0 is split into (2B+1)²
//   quads, streets (ρ 0.1) and block pavements (ρ 0.3); facades ρ 0.35–0.55
//   (three materials), roofs ρ 0.2. The sky is one emitting rectangle over
//   the whole ground, 200 m up, facing down (ρ 0, Ke 20: about 10 000 lx on
//   open ground, an overcast sky). Groups: ground, building_<k>, sky.
//   Polygons: (2B+1)² + 5 (10 B² − B) + 1 = 54 B² − B + 2: 9 115 for B = 13.
//   The city is 688 m wide: mesh it coarsely. --patch-size 16 --mesh-size 4
//   gives about 320 000 elements, 8 / 2 about 950 000; the default 1 / 0.25
//   gives 48 million, just under BuildMesh's 50 million budget.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "beams/math.h"

namespace beamrad {

struct GeneratorOptions {
  uint64_t seed = 1;
  int rooms_x = 4, rooms_y = 3;  ///< office-floor: 1–64 each
  int cubes = 2060;              ///< cubes: 1–1 000 000
  int blocks = 0;                ///< city: blocks per side, 1–200; 0 = default (13)
};

/// Writes the scene `kind` ("office-floor", "cubes" or "city") to obj_path
/// (which must end in ".obj") and its MTL next to it (same stem, ".mtl").
/// Throws UsageError for an unknown kind, options out of range or a path not
/// ending in .obj; std::runtime_error when a file cannot be written.
void GenerateScene(const std::string& kind, const GeneratorOptions& options,
                   const std::string& obj_path);

/// The generator kinds, in the order of the documentation above.
std::vector<std::string> GeneratorKinds();

// --- office-floor construction data (for tests and reports) -----------------

struct OfficeRoom {
  int ix = 0, iy = 0;
  AABB interior;        ///< the room's air box, floor to ceiling
  bool sealed = false;  ///< no door at all
  bool lit = false;     ///< has its own luminaires
  bool panel = false;   ///< has a suspended acoustic panel
};

struct OfficeDoor {
  int room_a = 0, room_b = 0;  ///< indices into OfficeFloorPlan::rooms, a < b
  AABB opening;                ///< the doorway through the wall (air)
};

/// An axis-aligned solid: a furniture part or an acoustic panel.
struct OfficeSolid {
  AABB box;
  int room = 0;      ///< index into OfficeFloorPlan::rooms
  int piece = 0;     ///< parts of one piece (a desk's top and legs) share it
  std::string what;  ///< "desk", "chair", "cabinet" or "panel"
};

struct OfficeFloorPlan {
  std::vector<OfficeRoom> rooms;  ///< index iy · rooms_x + ix
  std::vector<OfficeDoor> doors;
  std::vector<OfficeSolid> solids;
  std::vector<AABB> luminaires;  ///< flat boxes (zero z extent)
  int sealed_room = 0;
};

/// The layout GenerateScene("office-floor", options, …) writes.
/// Throws UsageError for rooms_x or rooms_y outside 1–64.
OfficeFloorPlan PlanOfficeFloor(const GeneratorOptions& options);

}  // namespace beamrad
