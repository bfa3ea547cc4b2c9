// radiosity/measure/room_workplanes.cpp — work-plane grids over the rooms (rooms.h).
#include <algorithm>
#include <cmath>
#include <iomanip>
#include <limits>
#include <sstream>

#include "measure/plan_geometry.h"
#include "measure/rooms.h"
#include "util/error.h"

namespace beamrad {
namespace {

// m: a point this close above a furniture top lies on it (a chair seat at the work plane).
constexpr double kOnFurniture = 0.02;

// Whether every raster cell whose centre lies within `border` of (x, y) belongs to `room`.
bool ClearOfBorder(const RoomLevel& level, int32_t room, double x, double y, double border) {
  const int ci = int(std::floor((x - level.origin.x) / level.cell));
  const int cj = int(std::floor((y - level.origin.y) / level.cell));
  const int reach = int(std::ceil(border / level.cell)) + 1;
  for (int j = cj - reach; j <= cj + reach; ++j) {
    for (int i = ci - reach; i <= ci + reach; ++i) {
      const double dx = level.CellCentreX(i) - x, dy = level.CellCentreY(j) - y;
      if (dx * dx + dy * dy > border * border && !(i == ci && j == cj)) continue;
      if (i < 0 || j < 0 || i >= level.nx || j >= level.ny) return false;
      if (level.label[size_t(j) * level.nx + i] != room) return false;
    }
  }
  return true;
}

// The horizontal surfaces over a room's bounds, for the furniture test.
std::vector<uint32_t> HorizontalSurfacesOver(const Scene& scene, const Room& room) {
  std::vector<uint32_t> out;
  for (uint32_t s = 0; s < scene.surfaces.size(); ++s) {
    const Surface& surface = scene.surfaces[s];
    if (std::fabs(surface.normal.z) <= kHorizontalNormalZ) continue;
    AABB box;
    for (const Vec3& p : surface.polygon) box.Extend(p);
    if (box.hi.x < room.lo.x || box.lo.x > room.hi.x || box.hi.y < room.lo.y ||
        box.lo.y > room.hi.y)
      continue;
    out.push_back(s);
  }
  return out;
}

// rooms.h: a point is inside furniture when the lowest horizontal surface above it (or less
// than kOnFurniture below it), below the ceiling, faces up: the underside of a cabinet's top, a
// shelf board, or a chair seat the point would lie on.
bool InsideFurniture(const Scene& scene, const std::vector<uint32_t>& horizontal, const Vec3& p,
                     double top) {
  double lowest = std::numeric_limits<double>::infinity();
  bool faces_up = false;
  for (uint32_t s : horizontal) {
    const Surface& surface = scene.surfaces[s];
    if (!ProjectionContains(surface, p.x, p.y)) continue;
    const double z = PlaneZ(surface, p.x, p.y);
    if (z <= p.z - kOnFurniture || z >= top || z >= lowest) continue;
    lowest = z;
    faces_up = surface.normal.z > 0;
  }
  return faces_up;
}

// The grid frame: the longest xy edge of the room's largest floor (else the x axis).
void RoomFrame(const Scene& scene, const Room& room, WorkplaneGrid* grid) {
  grid->axis_u = Vec3(1, 0, 0);
  double longest = -1;
  if (!room.floors.empty()) {
    const std::vector<Vec3>& polygon = scene.surfaces[room.floors.front()].polygon;
    for (size_t k = 0; k < polygon.size(); ++k) {
      Vec3 e = polygon[(k + 1) % polygon.size()] - polygon[k];
      e.z = 0;
      if (Length(e) > longest) {
        longest = Length(e);
        grid->axis_u = e / Length(e);
      }
    }
  }
  grid->axis_v = Vec3(-grid->axis_u.y, grid->axis_u.x, 0);
}

// The room's rectangle in the grid frame (u, v): the bounds of its cells grown by one cell (the
// cells the walls' slice marks), cut to the bounds of its floors' polygons, so that a room whose
// walls stand on its floor's edges gets its floor's rectangle.
void RoomRectangle(const Scene& scene, const Room& room, double cell, const WorkplaneGrid& grid,
                   double* u0, double* v0, double* u1, double* v1) {
  auto extend = [&](const Vec2& c, double* a0, double* b0, double* a1, double* b1) {
    const Vec3 q(c.x, c.y, 0);
    *a0 = std::min(*a0, Dot(q, grid.axis_u)), *a1 = std::max(*a1, Dot(q, grid.axis_u));
    *b0 = std::min(*b0, Dot(q, grid.axis_v)), *b1 = std::max(*b1, Dot(q, grid.axis_v));
  };
  const double inf = std::numeric_limits<double>::infinity();
  *u0 = *v0 = inf, *u1 = *v1 = -inf;
  const Vec2 lo(room.lo.x - cell, room.lo.y - cell), hi(room.hi.x + cell, room.hi.y + cell);
  for (const Vec2& c : {lo, hi, Vec2(lo.x, hi.y), Vec2(hi.x, lo.y)}) extend(c, u0, v0, u1, v1);
  double f0 = inf, g0 = inf, f1 = -inf, g1 = -inf;
  for (uint32_t f : room.floors)
    for (const Vec3& p : scene.surfaces[f].polygon) extend(Vec2(p.x, p.y), &f0, &g0, &f1, &g1);
  if (room.floors.empty()) return;
  *u0 = std::max(*u0, f0), *v0 = std::max(*v0, g0);
  *u1 = std::min(*u1, f1), *v1 = std::min(*v1, g1);
}

// The floor height under (x, y): the floor surface of the cell, else the level's z.
double FloorZ(const Scene& scene, const RoomLevel& level, double x, double y) {
  const int i = int(std::floor((x - level.origin.x) / level.cell));
  const int j = int(std::floor((y - level.origin.y) / level.cell));
  if (i < 0 || j < 0 || i >= level.nx || j >= level.ny) return level.z;
  const int32_t floor = level.floor_of[size_t(j) * level.nx + i];
  return floor >= 0 ? PlaneZ(scene.surfaces[size_t(floor)], x, y) : level.z;
}

}  // namespace

std::vector<WorkplaneGrid> BuildRoomWorkplaneGrids(const Scene& scene, const RoomModel& rooms,
                                                   const std::string& scene_path, double height,
                                                   double spacing, double border,
                                                   size_t max_points) {
  std::vector<WorkplaneGrid> grids;
  size_t total = 0;
  for (size_t r = 0; r < rooms.rooms.size(); ++r) {
    const Room& room = rooms.rooms[r];
    const RoomLevel& level = rooms.levels[size_t(room.level)];
    WorkplaneGrid grid;
    grid.room = int(r);
    grid.surface = room.floors.empty() ? 0 : room.floors.front();
    grid.name = room.name;
    grid.surface_name = SurfaceLabel(scene, grid.surface);
    grid.height = height;
    grid.border = border;
    RoomFrame(scene, room, &grid);
    double u0, v0, u1, v1;
    RoomRectangle(scene, room, level.cell, grid, &u0, &v0, &u1, &v1);
    u0 += border, v0 += border, u1 -= border, v1 -= border;
    if (!(u1 > u0) || !(v1 > v0)) continue;
    LayOutGrid(u0, v0, u1, v1, spacing, total, max_points, &grid);
    const std::vector<uint32_t> horizontal = HorizontalSurfacesOver(scene, room);
    const double top = level.CeilingZ();
    for (int j = 0; j < grid.nv; ++j) {
      for (int i = 0; i < grid.nu; ++i) {
        const Vec3 xy = grid.origin + (i + 0.5) * grid.spacing_u * grid.axis_u +
                        (j + 0.5) * grid.spacing_v * grid.axis_v;
        if (!ClearOfBorder(level, int32_t(r), xy.x, xy.y, border)) continue;
        const Vec3 p(xy.x, xy.y, FloorZ(scene, level, xy.x, xy.y) + height);
        if (InsideFurniture(scene, horizontal, p, top)) {
          ++grid.dropped_in_furniture;
          continue;
        }
        grid.points.push_back({p, Vec3(0, 0, 1)});
        grid.cells.push_back({i, j});
      }
    }
    total += grid.points.size();
    if (!grid.points.empty()) grids.push_back(std::move(grid));
  }
  if (grids.empty()) {
    // Say what was found: a model on its side or in millimetres finds only slivers, and the
    // user needs the axis or the unit, not the border.
    const Room* largest = nullptr;
    for (const Room& room : rooms.rooms)
      if (!largest || room.area_m2 > largest->area_m2) largest = &room;
    std::ostringstream message;
    message << "no room has room for a work-plane point " << border
            << " m from its walls (--workplane-border); found " << rooms.rooms.size()
            << (rooms.rooms.size() == 1 ? " room" : " rooms");
    if (largest)
      message << ", the largest '" << largest->name << "' of " << std::setprecision(3)
              << largest->area_m2 << " m² (" << largest->hi.x - largest->lo.x << " × "
              << largest->hi.y - largest->lo.y << " m)";
    message << ". If the model's floors do not face +z, give its up axis (--up y, --up -z, …); "
               "if it is not in metres, its unit (--scale 0.001 for millimetres, 0.01 for "
               "centimetres); or name the floors with --room-floors";
    throw InputError(scene_path, 0, message.str());
  }
  return grids;
}

}  // namespace beamrad
