// radiosity/measure/rooms.cpp — see rooms.h for the rules.
#include "measure/rooms.h"

#include <fnmatch.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <limits>
#include <map>

#include "measure/plan_geometry.h"
#include "util/error.h"

namespace beamrad {
namespace {

constexpr double kWallNormalZ = 0.9;    // |n·z| below this: a wall for the slice
constexpr double kWholeSurface = 0.95;  // share of a floor's cells that makes it the room's

bool MatchesAny(const std::vector<std::string>& patterns, const std::string& text) {
  for (const std::string& p : patterns)
    if (!text.empty() && fnmatch(p.c_str(), text.c_str(), 0) == 0) return true;
  return false;
}

std::vector<std::string> SplitPatterns(const std::vector<std::string>& given) {
  std::vector<std::string> out;
  for (const std::string& g : given) {
    size_t start = 0;
    while (start <= g.size()) {
      const size_t comma = std::min(g.find(',', start), g.size());
      if (comma > start) out.push_back(g.substr(start, comma - start));
      start = comma + 1;
    }
  }
  return out;
}

std::vector<uint32_t> RoomFloors(const Scene& scene, const std::string& scene_path,
                                 const RoomOptions& options) {
  if (options.floor_patterns.empty()) {
    std::vector<uint32_t> floors = FindFloors(scene, options.workplane_height);
    if (floors.empty())
      throw InputError(
          scene_path, 0,
          "no floor to find rooms on: no up-facing (normal·z > 0.99), non-emitting "
          "surface with open space above it (see README, Rooms and work planes); name the floors "
          "with --room-floors PATTERN");
    return floors;
  }
  const std::vector<std::string> patterns = SplitPatterns(options.floor_patterns);
  std::vector<uint32_t> floors;
  for (uint32_t s = 0; s < scene.surfaces.size(); ++s) {
    const Surface& surface = scene.surfaces[s];
    if (surface.normal.z <= kHorizontalNormalZ) continue;
    if (MatchesAny(patterns, surface.name) ||
        MatchesAny(patterns, scene.materials[surface.material].name))
      floors.push_back(s);
  }
  if (floors.empty())
    throw UsageError("--room-floors: no up-facing surface's name or material matches '" +
                     options.floor_patterns.front() + "'");
  return floors;
}

double MeanZ(const Surface& s) {
  return PolygonCentroidOfVertices(s.polygon).z;
}

// Floors grouped into levels (rooms.h rule 2), lowest first.
std::vector<std::vector<uint32_t>> GroupLevels(const Scene& scene, std::vector<uint32_t> floors) {
  std::stable_sort(floors.begin(), floors.end(), [&](uint32_t a, uint32_t b) {
    return MeanZ(scene.surfaces[a]) < MeanZ(scene.surfaces[b]);
  });
  std::vector<std::vector<uint32_t>> levels;
  double level_z = -std::numeric_limits<double>::infinity();
  for (uint32_t s : floors) {
    const double z = MeanZ(scene.surfaces[s]);
    if (levels.empty() || z > level_z + kRoomLevelTolerance) {
      levels.emplace_back();
      level_z = z;
    }
    levels.back().push_back(s);
  }
  return levels;
}

// H of rooms.h rule 3 (0 when no ceiling is found).
double MedianCeilingHeight(const Scene& scene, const std::vector<uint32_t>& floors) {
  std::vector<uint32_t> ceilings;
  for (uint32_t s = 0; s < scene.surfaces.size(); ++s) {
    const Surface& surface = scene.surfaces[s];
    if (surface.normal.z < -kHorizontalNormalZ && !scene.materials[surface.material].IsEmitter())
      ceilings.push_back(s);
  }
  std::vector<double> heights;
  for (uint32_t f : floors) {
    for (const Vec3& p : PlanSamplePoints(scene.surfaces[f])) {
      double lowest = std::numeric_limits<double>::infinity();
      for (uint32_t c : ceilings) {
        const Surface& ceiling = scene.surfaces[c];
        if (!ProjectionContains(ceiling, p.x, p.y)) continue;
        const double dz = PlaneZ(ceiling, p.x, p.y) - p.z;
        if (dz >= kMinRoomHeight) lowest = std::min(lowest, dz);
      }
      if (std::isfinite(lowest)) heights.push_back(lowest);
    }
  }
  if (heights.empty()) return 0;
  std::nth_element(heights.begin(), heights.begin() + heights.size() / 2, heights.end());
  return heights[heights.size() / 2];
}

// The segment where a convex piece crosses the plane z = zs (false when it does not).
bool SliceSegment(const std::vector<Vec3>& piece, double zs, std::array<Vec2, 2>* segment) {
  std::vector<Vec2> points;
  for (size_t k = 0; k < piece.size(); ++k) {
    const Vec3& a = piece[k];
    const Vec3& b = piece[(k + 1) % piece.size()];
    const double da = a.z - zs, db = b.z - zs;
    if (da == 0) points.emplace_back(a.x, a.y);
    if ((da < 0 && db > 0) || (da > 0 && db < 0)) {
      const double t = da / (da - db);
      points.emplace_back(a.x + t * (b.x - a.x), a.y + t * (b.y - a.y));
    }
  }
  if (points.size() < 2) return false;
  // The crossing points of a convex polygon are collinear: take the two farthest apart.
  size_t i0 = 0, i1 = 1;
  double best = -1;
  for (size_t i = 0; i < points.size(); ++i)
    for (size_t j = i + 1; j < points.size(); ++j) {
      const double d = glm::length(points[i] - points[j]);
      if (d > best) best = d, i0 = i, i1 = j;
    }
  *segment = {points[i0], points[i1]};
  return true;
}

// Marks every cell the segment passes through (a supercover line: the grid traversal of
// Amanatides & Woo in 2D), so a closed outline separates 4-connected regions.
void MarkSegment(const std::array<Vec2, 2>& seg, RoomLevel* level) {
  const double c = level->cell;
  const double x0 = (seg[0].x - level->origin.x) / c, y0 = (seg[0].y - level->origin.y) / c;
  const double x1 = (seg[1].x - level->origin.x) / c, y1 = (seg[1].y - level->origin.y) / c;
  int i = int(std::floor(x0)), j = int(std::floor(y0));
  const int i_end = int(std::floor(x1)), j_end = int(std::floor(y1));
  const double dx = x1 - x0, dy = y1 - y0;
  const int si = dx > 0 ? 1 : -1, sj = dy > 0 ? 1 : -1;
  const double inf = std::numeric_limits<double>::infinity();
  double t_max_x = dx != 0 ? ((si > 0 ? std::floor(x0) + 1 : std::floor(x0)) - x0) / dx : inf;
  double t_max_y = dy != 0 ? ((sj > 0 ? std::floor(y0) + 1 : std::floor(y0)) - y0) / dy : inf;
  const double t_dx = dx != 0 ? std::fabs(1 / dx) : inf, t_dy = dy != 0 ? std::fabs(1 / dy) : inf;
  auto mark = [&](int a, int b) {
    if (a >= 0 && b >= 0 && a < level->nx && b < level->ny)
      level->label[size_t(b) * level->nx + a] = RoomLevel::kWallCell;
  };
  const int steps = std::abs(i_end - i) + std::abs(j_end - j);
  mark(i, j);
  for (int n = 0; n < steps; ++n) {
    if (t_max_x < t_max_y) {
      i += si;
      t_max_x += t_dx;
    } else {
      j += sj;
      t_max_y += t_dy;
    }
    mark(i, j);
  }
}

// Rule 4: the raster of one level, floors and walls marked, no rooms yet.
RoomLevel RasterLevel(const Scene& scene, const std::vector<uint32_t>& floors,
                      const RoomOptions& options) {
  RoomLevel level;
  AABB box;
  level.z = std::numeric_limits<double>::infinity();
  for (uint32_t f : floors) {
    for (const Vec3& p : scene.surfaces[f].polygon) box.Extend(p);
    level.z = std::min(level.z, MeanZ(scene.surfaces[f]));
  }
  const double w = box.hi.x - box.lo.x, h = box.hi.y - box.lo.y;
  level.cell = std::max(options.cell, std::sqrt(std::max(w * h, 0.0) / double(kMaxRoomCells)));
  level.origin = Vec2(box.lo.x - 2 * level.cell, box.lo.y - 2 * level.cell);
  level.nx = int(std::ceil(w / level.cell)) + 4;
  level.ny = int(std::ceil(h / level.cell)) + 4;
  const size_t n = size_t(level.nx) * size_t(level.ny);
  level.label.assign(n, RoomLevel::kNoRoom);
  level.floor_of.assign(n, -1);
  for (uint32_t f : floors) {
    const Surface& s = scene.surfaces[f];
    for (const auto& t : s.triangles) {
      double lo_x = 1e300, lo_y = 1e300, hi_x = -1e300, hi_y = -1e300;
      for (uint32_t k : t) {
        lo_x = std::min(lo_x, s.polygon[k].x), hi_x = std::max(hi_x, s.polygon[k].x);
        lo_y = std::min(lo_y, s.polygon[k].y), hi_y = std::max(hi_y, s.polygon[k].y);
      }
      const int i0 = std::max(0, int(std::floor((lo_x - level.origin.x) / level.cell)));
      const int i1 = std::min(level.nx - 1, int(std::floor((hi_x - level.origin.x) / level.cell)));
      const int j0 = std::max(0, int(std::floor((lo_y - level.origin.y) / level.cell)));
      const int j1 = std::min(level.ny - 1, int(std::floor((hi_y - level.origin.y) / level.cell)));
      for (int j = j0; j <= j1; ++j)
        for (int i = i0; i <= i1; ++i) {
          int32_t& cell = level.floor_of[size_t(j) * level.nx + i];
          if (cell < 0 && TriangleXYContains(s.polygon[t[0]], s.polygon[t[1]], s.polygon[t[2]],
                                             level.CellCentreX(i), level.CellCentreY(j)))
            cell = int32_t(f);
        }
    }
  }
  level.height = MedianCeilingHeight(scene, floors);
  level.slice_z = level.height > 0 ? level.z + level.height - std::min(0.15, 0.05 * level.height)
                                   : level.z + kDefaultSliceHeight;
  ForEachConvexPiece(scene, [&](uint32_t s, const std::vector<Vec3>& piece) {
    if (std::fabs(scene.surfaces[s].normal.z) >= kWallNormalZ) return;
    std::array<Vec2, 2> seg;
    if (!SliceSegment(piece, level.slice_z, &seg)) return;
    level.walls.push_back(seg);
    MarkSegment(seg, &level);
  });
  return level;
}

// Rule 5: labels the 4-connected floor components of at least min_area; appends the rooms.
void LabelRooms(int level_index, const RoomOptions& options, RoomLevel* level,
                std::vector<Room>* rooms) {
  const int nx = level->nx, ny = level->ny;
  std::vector<int32_t> component(level->label.size(), -1);
  std::vector<size_t> stack, members;
  const double cell_area = level->cell * level->cell;
  for (size_t start = 0; start < component.size(); ++start) {
    if (component[start] >= 0 || level->floor_of[start] < 0 ||
        level->label[start] == RoomLevel::kWallCell)
      continue;
    members.clear();
    stack.assign(1, start);
    component[start] = 0;
    while (!stack.empty()) {
      const size_t c = stack.back();
      stack.pop_back();
      members.push_back(c);
      const int i = int(c % nx), j = int(c / nx);
      const int di[4] = {1, -1, 0, 0}, dj[4] = {0, 0, 1, -1};
      for (int k = 0; k < 4; ++k) {
        const int a = i + di[k], b = j + dj[k];
        if (a < 0 || b < 0 || a >= nx || b >= ny) continue;
        const size_t d = size_t(b) * nx + a;
        if (component[d] >= 0 || level->floor_of[d] < 0 || level->label[d] == RoomLevel::kWallCell)
          continue;
        component[d] = 0;
        stack.push_back(d);
      }
    }
    if (double(members.size()) * cell_area < options.min_area) continue;
    Room room;
    room.level = level_index;
    room.floor_z = level->z;
    room.cells = members.size();
    room.lo = Vec2(1e300, 1e300);
    room.hi = Vec2(-1e300, -1e300);
    const int32_t index = int32_t(rooms->size());
    for (size_t c : members) {
      level->label[c] = index;
      const int i = int(c % nx), j = int(c / nx);
      room.lo.x = std::min(room.lo.x, level->origin.x + i * level->cell);
      room.lo.y = std::min(room.lo.y, level->origin.y + j * level->cell);
      room.hi.x = std::max(room.hi.x, level->origin.x + (i + 1) * level->cell);
      room.hi.y = std::max(room.hi.y, level->origin.y + (j + 1) * level->cell);
    }
    rooms->push_back(room);
  }
}

// Rule 6: floors and areas.
void AssignFloors(const Scene& scene, const RoomModel& model, std::vector<Room>* rooms) {
  // cells[floor][room] over the non-wall floor cells.
  std::map<int32_t, std::map<int32_t, size_t>> cells;
  std::map<int32_t, size_t> total;
  for (const RoomLevel& level : model.levels)
    for (size_t c = 0; c < level.label.size(); ++c) {
      if (level.floor_of[c] < 0 || level.label[c] == RoomLevel::kWallCell) continue;
      ++total[level.floor_of[c]];
      if (level.label[c] >= 0) ++cells[level.floor_of[c]][level.label[c]];
    }
  for (Room& room : *rooms) room.area_m2 = 0;
  for (const auto& [floor, per_room] : cells) {
    for (const auto& [room, count] : per_room) {
      Room& r = (*rooms)[size_t(room)];
      const double share = double(count) / double(total[floor]);
      const double cell = model.levels[size_t(r.level)].cell;
      if (share >= kWholeSurface) {
        r.area_m2 += scene.surfaces[size_t(floor)].area;
        r.floors.push_back(uint32_t(floor));
      } else {
        r.area_m2 += double(count) * cell * cell;
        if (share >= 0.5) r.floors.push_back(uint32_t(floor));
      }
    }
  }
  for (Room& room : *rooms)
    std::stable_sort(room.floors.begin(), room.floors.end(), [&](uint32_t a, uint32_t b) {
      return scene.surfaces[a].area > scene.surfaces[b].area;
    });
}

// "room3_floor" → "room3": a leading or trailing word "floor" (any case) and the separators
// around it removed.
std::string StripFloorAffix(std::string name) {
  auto lower = [](std::string s) {
    for (char& c : s) c = char(std::tolower(static_cast<unsigned char>(c)));
    return s;
  };
  auto is_separator = [](char c) { return c == '_' || c == '-' || c == ' ' || c == '.'; };
  const std::string l = lower(name);
  if (l.size() >= 5 && l.compare(l.size() - 5, 5, "floor") == 0)
    name.resize(name.size() - 5);
  else if (l.compare(0, 5, "floor") == 0)
    name.erase(0, 5);
  while (!name.empty() && is_separator(name.back())) name.pop_back();
  while (!name.empty() && is_separator(name.front())) name.erase(0, 1);
  return name;
}

// Rule 7.
void NameRooms(const Scene& scene, const RoomOptions& options, std::vector<Room>* rooms) {
  std::map<std::string, int> uses;
  std::vector<std::string> names(rooms->size());
  for (size_t r = 0; r < rooms->size(); ++r) {
    (*rooms)[r].id = int(r) + 1;
    if (!(*rooms)[r].floors.empty())
      names[r] = StripFloorAffix(scene.surfaces[(*rooms)[r].floors.front()].name);
    if (!names[r].empty()) ++uses[names[r]];
  }
  for (size_t r = 0; r < rooms->size(); ++r) {
    Room& room = (*rooms)[r];
    const bool unique = !names[r].empty() && uses[names[r]] == 1;
    room.name = unique ? names[r] : "Room " + std::to_string(room.id);
    room.name_source = unique ? "model" : "default";
  }
  for (const std::string& rename : options.renames) {
    const size_t eq = rename.find('=');
    if (eq == std::string::npos || eq == 0 || eq + 1 == rename.size())
      throw UsageError("--room-name: expected 'ID=NAME' or 'OLD NAME=NEW NAME', got '" + rename +
                       "'");
    const std::string key = rename.substr(0, eq), value = rename.substr(eq + 1);
    bool found = false;
    for (Room& room : *rooms) {
      if (key == std::to_string(room.id) || key == room.name) {
        room.name = value;
        room.name_source = "user";
        found = true;
      }
    }
    if (!found)
      throw UsageError("--room-name '" + rename + "': no room has the id or name '" + key + "' (" +
                       std::to_string(rooms->size()) + " rooms found)");
  }
}

}  // namespace

int32_t RoomLevel::LabelAt(double x, double y) const {
  const int i = int(std::floor((x - origin.x) / cell)), j = int(std::floor((y - origin.y) / cell));
  if (i < 0 || j < 0 || i >= nx || j >= ny) return kNoRoom;
  return label[size_t(j) * nx + i];
}

RoomModel FindRooms(const Scene& scene, const std::string& scene_path, const RoomOptions& options) {
  RoomModel model;
  const std::vector<std::vector<uint32_t>> levels =
      GroupLevels(scene, RoomFloors(scene, scene_path, options));
  for (const std::vector<uint32_t>& floors : levels) {
    model.levels.push_back(RasterLevel(scene, floors, options));
    LabelRooms(int(model.levels.size()) - 1, options, &model.levels.back(), &model.rooms);
  }
  if (model.rooms.empty())
    throw InputError(scene_path, 0,
                     "no room of at least " + std::to_string(options.min_area) +
                         " m² found: the walls cut every floor into smaller pieces (see README, "
                         "Rooms)");
  AssignFloors(scene, model, &model.rooms);
  NameRooms(scene, options, &model.rooms);
  return model;
}

int RoomAt(const RoomModel& rooms, int level, double x, double y) {
  if (level < 0 || level >= int(rooms.levels.size())) return -1;
  const int32_t label = rooms.levels[size_t(level)].LabelAt(x, y);
  return label >= 0 ? int(label) : -1;
}

nlohmann::json RoomStatistics(const Scene& scene, const RoomModel& rooms) {
  nlohmann::json out = nlohmann::json::array();
  for (const Room& room : rooms.rooms) {
    const RoomLevel& level = rooms.levels[size_t(room.level)];
    nlohmann::json floors = nlohmann::json::array();
    for (uint32_t f : room.floors) floors.push_back(SurfaceLabel(scene, f));
    out.push_back({{"id", room.id},
                   {"name", room.name},
                   {"name_source", room.name_source},
                   {"level", room.level},
                   {"floor_z_m", room.floor_z},
                   {"height_m", level.height},
                   {"slice_z_m", level.slice_z},
                   {"area_m2", room.area_m2},
                   {"bounds_m", {{room.lo.x, room.lo.y}, {room.hi.x, room.hi.y}}},
                   {"floors", floors}});
  }
  return out;
}

}  // namespace beamrad
