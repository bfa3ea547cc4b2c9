// radiosity/measure/workplane.h — work-plane sensor grids (EN 12464-1).
//
// `beamrad solve --workplane HEIGHT[,SPACING]` (and `--report`) lays a grid of up-facing
// sensors HEIGHT metres above the floor of every room (rooms.h: BuildRoomWorkplaneGrids, the
// grid rule below over each room less its border band) and measures them with the sensors
// machinery (sensors.h: irradiance gathered from the converged solution, with visibility).
// BuildWorkplaneGrids, one grid per floor surface, is the rule without rooms.
//
// Floor rule. A scene surface S is a floor when
//   (a) it faces up (normal·z > 0.99) and does not emit;
//   (b) it is not furniture: at some sample point of S no other up-facing
//       surface lies between 0.05 m and 2 m below it (so desk tops, shelves,
//       steps and platforms standing on a floor are not floors, while the
//       floors of storeys more than 2 m apart each are; up-facing pieces within
//       0.05 m of each other are the same level);
//   (c) there is room for the work plane: at some sample point of S no
//       down-facing surface (normal·z < −0.99) lies less than HEIGHT + 0.05 m
//       above it (this drops the tops of suspended panels and of wall solids
//       just under a ceiling).
//   (d) it is not the upper side of a two-sided ceiling or roof (MGF's default sides 2): no
//       down-facing surface anywhere above it at any sample point while some up-facing surface
//       lies more than 2 m below one.
// The sample points are the centroids of S's triangles and the points halfway
// from them to the triangles' corners; "lies below/above" means that the other
// surface's xy projection contains the point.
//
// Grid. Per floor, in the frame (u, v) of the floor's longest edge projected
// on xy, over the floor's bounding rectangle of sides L_u, L_v:
//   p = SPACING, or EN 12464-1's p = 0.2 · 5^log10(d) m with d = max(L_u, L_v)
//       in metres, at most 10 m;
//   n = ⌈L / p⌉ points along each side, spaced L / n ≤ p, the outer ones
//       inset by half a spacing from the edges (the cell centres of an n-cell
//       division);
//   points outside the floor polygon are dropped; z = the floor plane at the
//   point + HEIGHT; the normal is +z.
// Statistics per grid: arithmetic mean, minimum and maximum illuminance (lux)
// and the uniformity U0 = E_min / E_avg (0 when E_avg = 0).
#pragma once

#include <array>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "measure/falsecolor.h"
#include "measure/sensors.h"
#include "mesh/mesh.h"
#include "scene/scene.h"
#include "transport/solver.h"

namespace beamrad {

/// Work-plane height used to find the floors when none is given (--falsecolor
/// without --workplane).
constexpr double kDefaultWorkplaneHeight = 0.8;

/// EN 12464-1 maximum grid spacing p = 0.2 · 5^log10(d), d in metres (≤ 0: 0.2), p ≤ 10 m.
double En12464Spacing(double d);

/// "HEIGHT[,SPACING]" → height (finite, ≥ 0) and spacing (0: EN 12464-1; else > 0).
/// Throws UsageError naming --workplane.
void ParseWorkplaneSpec(const std::string& text, double* height, double* spacing);

/// The indices of the floor surfaces (rule above), in scene order.
std::vector<uint32_t> FindFloors(const Scene& scene, double height);

struct WorkplaneGrid {
  uint32_t surface = 0;                 ///< the floor (a room's grid: its largest floor)
  int room = -1;                        ///< index into RoomModel::rooms (rooms.h), -1: a floor's
  std::string name;                     ///< the room's or surface's name, or "surface N"
  std::string surface_name;             ///< the floor's name, or "surface N"
  double border = 0;                    ///< m: band along the walls left out (room grids)
  size_t dropped_in_furniture = 0;      ///< points left out inside furniture (room grids)
  double height = 0;                    ///< m above the floor
  double spacing = 0;                   ///< p, m (requested or EN 12464-1)
  double spacing_u = 0, spacing_v = 0;  ///< actual spacings L/n, m
  double length_u = 0, length_v = 0;    ///< sides of the grid area, m
  int nu = 0, nv = 0;                   ///< grid size before dropping points outside the floor
  Vec3 origin{0.0};                     ///< xy corner of the grid area (z unused)
  Vec3 axis_u{1, 0, 0}, axis_v{0, 1, 0};
  std::vector<Sensor> points;
  std::vector<std::array<int, 2>> cells;  ///< (i, j) of each point
  std::vector<SensorReading> readings;    ///< filled by MeasureWorkplanes
};

/// The grid over the rectangle [u0, u1] × [v0, v1] of grid->axis_u/axis_v (rule above): its
/// origin, sides, spacing and counts; UsageError when `total` points so far and these would
/// exceed max_points.
void LayOutGrid(double u0, double v0, double u1, double v1, double spacing, size_t total,
                size_t max_points, WorkplaneGrid* grid);

/// Grids over every floor; throws InputError (naming `scene_path`) when there
/// is no floor, UsageError when the spacing asks for more than `max_points`.
std::vector<WorkplaneGrid> BuildWorkplaneGrids(const Scene& scene, const std::string& scene_path,
                                               double height, double spacing,
                                               size_t max_points = 2'000'000);

/// Measures every grid point (MeasureSensors) and stores the readings.
void MeasureWorkplanes(const Scene& scene, const Mesh& mesh, const ProgressiveSolver& solver,
                       const Visibility& visibility, double ray_epsilon, uint64_t seed,
                       std::vector<WorkplaneGrid>* grids);

/// The statistics JSON "workplanes" array: per grid surface, surface_index, (room grids:
/// room_id, room, border_m, dropped_in_furniture),
/// height_m, spacing_m, spacing_u_m, spacing_v_m, grid [nu, nv], points,
/// E_avg_lux, E_min_lux, E_max_lux, U0, unshot_lux_max, error_estimate_lux_max,
/// error_bound_lux_max.
nlohmann::json WorkplaneStatistics(const std::vector<WorkplaneGrid>& grids);

/// Writes the points atomically, header
///   grid,x,y,z,nx,ny,nz,E_r,E_g,E_b,illuminance_lux,illuminance_lux_shot,unshot_lux,error_estimate_lux,error_bound_lux
/// (grid = index into the statistics' "workplanes" array; the rest as the sensors CSV).
void WriteWorkplaneCsv(const std::string& path, const std::vector<WorkplaneGrid>& grids);

/// Plan-view triangles for the false-colour image: each grid point's cell
/// (spacing_u × spacing_v around it) in its illuminance; grids drawn from the
/// lowest to the highest, so the top storey shows.
std::vector<PlanTriangle> WorkplanePlan(const std::vector<WorkplaneGrid>& grids);

/// The same for the floors themselves: their mesh elements, coloured by the
/// solution's illuminance at the element vertices (the .vtp's illuminance_lux).
std::vector<PlanTriangle> FloorPlan(const Scene& scene, const Mesh& mesh,
                                    const ProgressiveSolver& solver,
                                    const std::vector<uint32_t>& floors);

}  // namespace beamrad
