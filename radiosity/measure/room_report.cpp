// radiosity/measure/room_report.cpp — the report's data, CSV and plans (room_report.h).
#include "measure/room_report.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <map>

#include "util/atomic_file.h"
#include "util/error.h"

namespace beamrad {
namespace {

constexpr double kLuminaireAboveCeiling = 0.5;  // m: luminaires up to here count for a room

struct LuminaireGroup {
  std::string name, kind;
  int count = 0;
  double lumens = 0, watts = 0;
  bool watts_known = true;
};

// The room a point of the scene lies over (rooms.h rule: xy in its cells, z from the floor to
// kLuminaireAboveCeiling above the ceiling), or -1.
int RoomOfPoint(const RoomModel& rooms, const Vec3& p) {
  for (size_t l = 0; l < rooms.levels.size(); ++l) {
    const RoomLevel& level = rooms.levels[l];
    const double top = level.CeilingZ();
    if (p.z < level.z || p.z > top + kLuminaireAboveCeiling) continue;
    const int room = RoomAt(rooms, int(l), p.x, p.y);
    if (room >= 0) return room;
  }
  return -1;
}

std::vector<std::map<std::string, LuminaireGroup>> GroupLuminaires(const RoomReportInputs& in) {
  std::vector<std::map<std::string, LuminaireGroup>> per_room(in.rooms->rooms.size());
  if (in.luminaires) {
    for (const PlacedLuminaire& l : *in.luminaires) {
      const int room = RoomOfPoint(*in.rooms, l.position);
      if (room < 0) continue;
      const std::string name = std::filesystem::path(l.photometry->file).filename().string();
      LuminaireGroup& g = per_room[size_t(room)][name];
      g.name = name;
      g.kind = "photometric";
      ++g.count;
      g.lumens += l.Flux();
      g.watts += l.photometry->input_watts;
      g.watts_known &= l.photometry->input_watts > 0;
    }
  }
  const Scene& scene = *in.scene;
  for (const Surface& s : scene.surfaces) {
    const Material& m = scene.materials[s.material];
    if (!m.IsEmitter()) continue;
    const int room = RoomOfPoint(*in.rooms, PolygonCentroidOfVertices(s.polygon));
    if (room < 0) continue;
    LuminaireGroup& g = per_room[size_t(room)]["material " + m.name];
    g.name = m.name.empty() ? "emitter" : m.name;
    g.kind = "diffuse emitter";
    if (!s.back) ++g.count;  // a two-sided emitter is one luminaire shining both ways
    g.lumens += IlluminanceLux(m.Exitance()) * s.area;  // 179 lm/W × luminous W
    g.watts_known = false;
  }
  return per_room;
}

struct GridSummary {
  double avg = 0, lo = 0, hi = 0, error_max = 0;
};

GridSummary Summarise(const WorkplaneGrid& grid) {
  GridSummary s;
  if (grid.readings.empty()) return s;
  double sum = 0;
  s.lo = std::numeric_limits<double>::infinity();
  s.hi = -s.lo;
  for (const SensorReading& r : grid.readings) {
    sum += r.lux;
    s.lo = std::min(s.lo, r.lux);
    s.hi = std::max(s.hi, r.lux);
    s.error_max = std::max(s.error_max, r.error_estimate_lux);
  }
  s.avg = sum / double(grid.readings.size());
  return s;
}

nlohmann::json RoomEntry(const RoomReportInputs& in, const Room& room, const WorkplaneGrid* grid,
                         const std::map<std::string, LuminaireGroup>& groups) {
  nlohmann::json j;
  j["id"] = room.id;
  j["name"] = room.name;
  j["level"] = room.level;
  j["floor_z_m"] = room.floor_z;
  j["area_m2"] = room.area_m2;
  nlohmann::json lums = nlohmann::json::array();
  double lumens = 0, watts = 0;
  bool watts_known = !groups.empty();
  int count = 0;
  for (const auto& [key, g] : groups) {
    lums.push_back({{"name", g.name},
                    {"kind", g.kind},
                    {"count", g.count},
                    {"lumens_lm", g.lumens},
                    {"watts_w", g.watts_known ? nlohmann::json(g.watts) : nlohmann::json()}});
    lumens += g.lumens;
    watts += g.watts;
    watts_known &= g.watts_known;
    count += g.count;
  }
  j["luminaires"] = lums;
  j["luminaire_count"] = count;
  j["lumens_lm"] = lumens;
  j["watts_w"] = watts_known ? nlohmann::json(watts) : nlohmann::json();
  j["lpd_w_m2"] =
      watts_known && room.area_m2 > 0 ? nlohmann::json(watts / room.area_m2) : nlohmann::json();
  if (!grid) {
    j["points"] = 0;
    j["passes"] = false;
    j["note"] = "no work-plane point: the room is narrower than twice the border band";
    return j;
  }
  const GridSummary s = Summarise(*grid);
  j["points"] = grid->points.size();
  j["grid"] = {grid->nu, grid->nv};
  j["spacing_m"] = {grid->spacing_u, grid->spacing_v};
  j["dropped_in_furniture"] = grid->dropped_in_furniture;
  j["E_avg_lux"] = s.avg;
  j["E_min_lux"] = s.lo;
  j["E_max_lux"] = s.hi;
  j["U0"] = s.avg > 0 ? s.lo / s.avg : 0.0;
  j["error_estimate_lux_max"] = s.error_max;
  const bool em = s.avg >= in.target.em_lux, u0 = j["U0"].get<double>() >= in.target.u0;
  j["passes_E_m"] = em;
  j["passes_U0"] = u0;
  j["passes"] = em && u0;
  return j;
}

// Triangles between neighbouring grid points (both of a cell's diagonals' triangles when all four
// corners are present), for the isolux lines.
std::vector<PlanTriangle> GridLattice(const WorkplaneGrid& grid) {
  std::map<std::pair<int, int>, size_t> at;
  for (size_t k = 0; k < grid.cells.size(); ++k) at[{grid.cells[k][0], grid.cells[k][1]}] = k;
  std::vector<PlanTriangle> out;
  auto point = [&](size_t k) { return Vec2(grid.points[k].position.x, grid.points[k].position.y); };
  for (const auto& [ij, k00] : at) {
    const auto a = at.find({ij.first + 1, ij.second}), b = at.find({ij.first, ij.second + 1}),
               c = at.find({ij.first + 1, ij.second + 1});
    if (a == at.end() || b == at.end() || c == at.end()) continue;
    const size_t k10 = a->second, k01 = b->second, k11 = c->second;
    auto lux = [&](size_t k) { return grid.readings.at(k).lux; };
    out.push_back({{point(k00), point(k10), point(k11)}, {lux(k00), lux(k10), lux(k11)}});
    out.push_back({{point(k00), point(k11), point(k01)}, {lux(k00), lux(k11), lux(k01)}});
  }
  return out;
}

std::vector<std::array<Vec2, 2>> WallsWithin(const RoomLevel& level, const Vec2& lo,
                                             const Vec2& hi) {
  std::vector<std::array<Vec2, 2>> out;
  for (const auto& w : level.walls) {
    const double x0 = std::min(w[0].x, w[1].x), x1 = std::max(w[0].x, w[1].x);
    const double y0 = std::min(w[0].y, w[1].y), y1 = std::max(w[0].y, w[1].y);
    if (x1 < lo.x || x0 > hi.x || y1 < lo.y || y0 > hi.y) continue;
    out.push_back(w);
  }
  return out;
}

std::string Format(const char* format, double value) {
  char text[64];
  std::snprintf(text, sizeof text, format, value);
  return text;
}

}  // namespace

nlohmann::json RoomReportJson(const RoomReportInputs& in) {
  nlohmann::json report;
  report["scene"] = in.scene_path;
  report["units"] = {{"illuminance", "lx"}, {"luminous_flux", "lm"},   {"power", "W"},
                     {"area", "m2"},        {"power_density", "W/m2"}, {"length", "m"}};
  const WorkplaneGrid* any = in.grids->empty() ? nullptr : &in.grids->front();
  report["workplane"] = {
      {"height_m", any ? any->height : 0.0},
      {"border_m", any ? any->border : 0.0},
      {"spacing",
       "EN 12464-1 p = 0.2·5^log10(d), d the longer side of the task area, "
       "unless --workplane gave one"},
      {"readings", "illuminance including the unshot-light estimate (sensors.h)"}};
  report["target"] = {{"task", in.target.id},
                      {"description", in.target.description},
                      {"E_m_lux", in.target.em_lux},
                      {"U0", in.target.u0},
                      {"reference", in.target.reference}};
  const auto groups = GroupLuminaires(in);
  nlohmann::json rooms = nlohmann::json::array();
  int passing = 0;
  for (size_t r = 0; r < in.rooms->rooms.size(); ++r) {
    const WorkplaneGrid* grid = nullptr;
    for (const WorkplaneGrid& g : *in.grids)
      if (g.room == int(r)) grid = &g;
    rooms.push_back(RoomEntry(in, in.rooms->rooms[r], grid, groups[r]));
    passing += rooms.back()["passes"].get<bool>() ? 1 : 0;
  }
  report["rooms"] = rooms;
  report["rooms_passing"] = passing;
  return report;
}

std::string RoomReportCsv(const nlohmann::json& report) {
  std::string out =
      "id,name,area_m2,points,E_avg_lux,E_min_lux,E_max_lux,U0,luminaires,lumens_lm,watts_w,"
      "lpd_w_m2,target_E_m_lux,target_U0,passes\n";
  auto number = [](const nlohmann::json& v) {
    return v.is_number() ? Format("%.9g", v.get<double>()) : std::string();
  };
  for (const nlohmann::json& room : report["rooms"]) {
    std::string name = room["name"].get<std::string>();
    std::string quoted = "\"";
    for (char c : name) quoted += c == '"' ? std::string("\"\"") : std::string(1, c);
    quoted += "\"";
    out += std::to_string(room["id"].get<int>()) + "," + quoted + "," + number(room["area_m2"]) +
           "," + std::to_string(room["points"].get<size_t>()) + "," +
           number(room.value("E_avg_lux", nlohmann::json())) + "," +
           number(room.value("E_min_lux", nlohmann::json())) + "," +
           number(room.value("E_max_lux", nlohmann::json())) + "," +
           number(room.value("U0", nlohmann::json())) + "," +
           std::to_string(room["luminaire_count"].get<int>()) + "," + number(room["lumens_lm"]) +
           "," + number(room["watts_w"]) + "," + number(room["lpd_w_m2"]) + "," +
           number(report["target"]["E_m_lux"]) + "," + number(report["target"]["U0"]) + "," +
           (room["passes"].get<bool>() ? "yes" : "no") + "\n";
  }
  return out;
}

PlanDrawing RoomPlanDrawing(const RoomReportInputs& in, size_t g) {
  const WorkplaneGrid& grid = (*in.grids)[g];
  const Room& room = in.rooms->rooms[size_t(grid.room)];
  PlanDrawing d;
  d.fill = WorkplanePlan({grid});
  d.contours = GridLattice(grid);
  const double pad = 0.3;
  d.has_view = true;
  d.view_lo = Vec2(room.lo.x - pad, room.lo.y - pad);
  d.view_hi = Vec2(room.hi.x + pad, room.hi.y + pad);
  d.walls = WallsWithin(in.rooms->levels[size_t(room.level)], d.view_lo, d.view_hi);
  const GridSummary s = Summarise(grid);
  d.title = "Room " + std::to_string(room.id) + ": " + room.name + " - work plane " +
            Format("%g", grid.height) + " m, lux";
  d.subtitle = "E_avg " + Format("%.0f", s.avg) + " lx  E_min " + Format("%.0f", s.lo) +
               " lx  U0 " + Format("%.2f", s.avg > 0 ? s.lo / s.avg : 0.0) + "  (" +
               std::to_string(grid.points.size()) + " points)";
  return d;
}

PlanDrawing RoomsPlanDrawing(const RoomModel& rooms, const std::vector<WorkplaneGrid>& grids,
                             const std::string& title) {
  PlanDrawing d;
  d.fill = WorkplanePlan(grids);
  for (const WorkplaneGrid& g : grids) {
    const std::vector<PlanTriangle> lattice = GridLattice(g);
    d.contours.insert(d.contours.end(), lattice.begin(), lattice.end());
    if (g.room < 0) continue;
    const Room& room = rooms.rooms[size_t(g.room)];
    const GridSummary s = Summarise(g);
    d.labels.push_back(
        {0.5 * (room.lo + room.hi), room.name + " " + Format("%.0f", s.avg) + " lx"});
  }
  for (const RoomLevel& level : rooms.levels)
    d.walls.insert(d.walls.end(), level.walls.begin(), level.walls.end());
  d.title = title;
  return d;
}

std::vector<std::string> WriteRoomReport(const std::string& html_path,
                                         const RoomReportInputs& inputs,
                                         nlohmann::json* report_out) {
  const std::filesystem::path html(html_path);
  std::string ext = html.extension().string();
  for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
  if (ext != ".html" && ext != ".htm")
    throw UsageError("--report '" + html_path + "' must end in .html");
  const std::filesystem::path stem = html.parent_path() / html.stem();
  const std::string json_path = stem.string() + ".json", csv_path = stem.string() + ".csv";
  const nlohmann::json report = RoomReportJson(inputs);
  const std::string page = RoomReportHtml(report, inputs);
  CreateParentDirectories(html_path);
  WriteStringAtomically(json_path, report.dump(2) + "\n");
  WriteStringAtomically(csv_path, RoomReportCsv(report));
  WriteStringAtomically(html_path, page);
  if (report_out) *report_out = report;
  return {html_path, json_path, csv_path};
}

}  // namespace beamrad
