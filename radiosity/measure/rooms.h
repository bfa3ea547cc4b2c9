// radiosity/measure/rooms.h — the rooms of a building model, found from its floors and walls.
//
// Rooms (`beamrad solve --rooms`, `--report`) are the connected floor regions of a
// horizontal slice through the walls just under the ceiling, above the door heads:
//
//  1. Floors: the floor rule of workplane.h (FindFloors: up-facing, not furniture, room for
//     the work plane above), or, with --room-floors PATTERNS, the up-facing surfaces whose
//     name (OBJ g/o, MGF o) or material name matches one of the comma-separated shell
//     patterns (fnmatch: `*floor*,Room_?`).
//  2. Levels: floors within kRoomLevelTolerance (0.25 m) of the lowest floor of a level
//     are one level (storeys, and steps within a storey).
//  3. Ceiling and slice: at the floors' sample points (plan_geometry.h), the height of the
//     lowest down-facing, non-emitting horizontal surface at least kMinRoomHeight (1.8 m)
//     above (desk and shelf undersides are lower); H = the median over the points. The
//     slice is at z_level + H − min(0.15 m, 0.05 H), above door heads and below the
//     ceiling; without any ceiling (an open model) at z_level + kDefaultSliceHeight (2.3 m).
//  4. Plan raster: cells of `cell` metres (default 0.05 m; larger for huge levels, at most
//     kMaxRoomCells cells a level) over the level's floors. A cell is floor when its centre
//     lies in a floor's xy projection, wall when any non-horizontal surface (|n·z| < 0.9)
//     crosses the slice inside it (the slice segments drawn as a supercover line, so a wall
//     of zero thickness still separates two rooms).
//  5. Rooms: the 4-connected components of floor cells that are not wall, of at least
//     `min_area` (default 1 m²: door reveals, shafts and the inside of luminaire housings are
//     dropped); ids 1, 2, … by level, then in raster order (rows from −y, cells from −x).
//  6. Area: the floor surfaces with ≥ 95 % of their floor cells in one room count whole
//     (exact); a floor surface shared between rooms counts by its cells (± half a cell along
//     the walls).
//  7. Name: the name of the room's largest floor surface with a floor affix removed
//     ("room3_floor", "Floor 2", "floor-kitchen" → "room3", "2", "kitchen"); "Room N" when
//     that leaves nothing or another room has the same name; --room-name 'N=NAME' or
//     'OLD=NAME' (repeatable) renames.
//
// Work planes over rooms (BuildRoomWorkplaneGrids): per room, the grid of workplane.h in the
// frame of the room's largest floor's longest edge, over the room's bounding rectangle less
// the border band (EN 12464-1 §4.3 / EN 12193: 0.5 m from the walls by default) on each side,
// EN 12464-1's spacing from the longer side of that task area; a point is kept when every
// raster cell within `border` of it belongs to the room (so the band follows the walls of an
// L-shaped room too) and it is not inside or on furniture: when the lowest horizontal surface
// above it (or less than 2 cm below it) within the room height faces up (the top of a cabinet,
// a shelf board, a chair seat at the work-plane height) the point is dropped and counted.
// The points' z is the floor's plane under them + the work-plane height.
#pragma once

#include <array>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "beams/math.h"
#include "measure/workplane.h"
#include "scene/scene.h"

namespace beamrad {

constexpr double kRoomLevelTolerance = 0.25;  ///< m: floors this close are one level
constexpr double kMinRoomHeight = 1.8;        ///< m: lower down-facing surfaces are furniture
constexpr double kDefaultSliceHeight = 2.3;   ///< m above the floor when there is no ceiling
constexpr double kDefaultRoomBorder = 0.5;    ///< m: EN 12464-1 border band
constexpr size_t kMaxRoomCells = 4'000'000;   ///< raster cells per level

struct RoomOptions {
  double workplane_height = kDefaultWorkplaneHeight;  ///< for the floor rule
  double cell = 0.05;                                 ///< m, raster cell side
  double min_area = 1.0;                              ///< m²
  std::vector<std::string> floor_patterns;            ///< --room-floors (empty: floor rule)
  std::vector<std::string> renames;                   ///< --room-name 'N=NAME' / 'OLD=NAME'
};

/// One storey's plan raster.
struct RoomLevel {
  double z = 0;        ///< lowest floor of the level, m
  double height = 0;   ///< H, the median floor-to-ceiling height (0: no ceiling found)
  double slice_z = 0;  ///< absolute height of the wall slice, m
  Vec2 origin{0, 0};   ///< xy of cell (0, 0)'s lower corner
  double cell = 0.05;
  int nx = 0, ny = 0;
  /// Per cell (row-major from origin): the room index (≥ 0), kNoRoom or kWallCell.
  std::vector<int32_t> label;
  /// Per cell: the floor surface under its centre, or -1.
  std::vector<int32_t> floor_of;
  std::vector<std::array<Vec2, 2>> walls;  ///< the slice through the walls, for plans

  static constexpr int32_t kNoRoom = -1, kWallCell = -2;
  int32_t LabelAt(double x, double y) const;
  /// The ceiling's height, or kDefaultSliceHeight above the floor without one.
  double CeilingZ() const { return z + (height > 0 ? height : kDefaultSliceHeight); }
  double CellCentreX(int i) const { return origin.x + (i + 0.5) * cell; }
  double CellCentreY(int j) const { return origin.y + (j + 0.5) * cell; }
};

struct Room {
  int id = 0;               ///< 1-based
  std::string name;         ///< from the model, "Room N", or --room-name
  std::string name_source;  ///< "model", "default" or "user"
  int level = 0;
  double floor_z = 0;  ///< the level's z, m
  double area_m2 = 0;
  size_t cells = 0;
  Vec2 lo{0, 0}, hi{0, 0};       ///< xy bounds of its cells, m
  std::vector<uint32_t> floors;  ///< floor surfaces mostly in it, largest first
};

struct RoomModel {
  std::vector<RoomLevel> levels;
  std::vector<Room> rooms;
};

/// Finds the rooms (rule above). Throws InputError naming `scene_path` when there is no
/// floor, UsageError for a bad --room-floors pattern that matches nothing or a bad
/// --room-name.
RoomModel FindRooms(const Scene& scene, const std::string& scene_path, const RoomOptions& options);

/// The room of point (x, y) at floor level `level`, or -1.
int RoomAt(const RoomModel& rooms, int level, double x, double y);

/// Work-plane grids, one per room that has a point (rule above); WorkplaneGrid::room is the
/// room's index. Throws UsageError when the spacing asks for more than `max_points`, InputError
/// (naming scene_path) when no room has room for a point.
std::vector<WorkplaneGrid> BuildRoomWorkplaneGrids(const Scene& scene, const RoomModel& rooms,
                                                   const std::string& scene_path, double height,
                                                   double spacing, double border,
                                                   size_t max_points = 2'000'000);

/// The statistics JSON "rooms" array: id, name, name_source, level, floor_z_m, height_m,
/// slice_z_m, area_m2, bounds_m [[x0, y0], [x1, y1]], floors (surface names).
nlohmann::json RoomStatistics(const Scene& scene, const RoomModel& rooms);

}  // namespace beamrad
