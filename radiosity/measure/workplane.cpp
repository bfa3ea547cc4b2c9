// radiosity/measure/workplane.cpp — see workplane.h for the floor rule and the grid.
#include "measure/workplane.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <limits>

#include "measure/plan_geometry.h"
#include "util/atomic_file.h"
#include "util/error.h"
#include "util/parse.h"

namespace beamrad {
namespace {

constexpr double kUpFacing = kHorizontalNormalZ;
constexpr double kSameLevel = 0.05;      // m: pieces this close are one level
constexpr double kFurnitureBelow = 2.0;  // m: up-facing surface this close below → furniture
constexpr double kClearance = 0.05;      // m above the work plane

bool FacesUp(const Scene& scene, const Surface& s) {
  return s.normal.z > kUpFacing && !scene.materials[s.material].IsEmitter();
}

double ParseNumber(const std::string& text, const std::string& what) {
  double value = 0;
  if (!ParseDecimal(text, &value))
    throw UsageError("--workplane: " + what + " '" + text + "' is not a number");
  return value;
}

}  // namespace

double En12464Spacing(double d) {
  if (!(d > 0)) return 0.2;
  return std::min(10.0, 0.2 * std::pow(5.0, std::log10(d)));
}

void ParseWorkplaneSpec(const std::string& text, double* height, double* spacing) {
  const size_t comma = text.find(',');
  *height = ParseNumber(text.substr(0, comma), "height");
  *spacing = comma == std::string::npos ? 0.0 : ParseNumber(text.substr(comma + 1), "spacing");
  if (*height < 0) throw UsageError("--workplane: the height must be ≥ 0 m, got '" + text + "'");
  if (comma != std::string::npos && !(*spacing > 0))
    throw UsageError("--workplane: the spacing must be > 0 m, got '" + text + "'");
}

void LayOutGrid(double u0, double v0, double u1, double v1, double spacing, size_t total,
                size_t max_points, WorkplaneGrid* grid) {
  grid->length_u = u1 - u0;
  grid->length_v = v1 - v0;
  grid->origin = u0 * grid->axis_u + v0 * grid->axis_v;
  grid->spacing = spacing > 0 ? spacing : En12464Spacing(std::max(grid->length_u, grid->length_v));
  const double nu = std::max(1.0, std::ceil(grid->length_u / grid->spacing - 1e-9));
  const double nv = std::max(1.0, std::ceil(grid->length_v / grid->spacing - 1e-9));
  if (nu * nv + double(total) > double(max_points))
    throw UsageError("--workplane: spacing " + std::to_string(grid->spacing) +
                     " m puts more than " + std::to_string(max_points) +
                     " points on the work planes");
  grid->nu = int(nu);
  grid->nv = int(nv);
  grid->spacing_u = grid->length_u / nu;
  grid->spacing_v = grid->length_v / nv;
}

std::vector<uint32_t> FindFloors(const Scene& scene, double height) {
  std::vector<uint32_t> up, down;
  for (uint32_t s = 0; s < scene.surfaces.size(); ++s) {
    if (FacesUp(scene, scene.surfaces[s])) up.push_back(s);
    if (scene.surfaces[s].normal.z < -kUpFacing) down.push_back(s);
  }
  std::vector<uint32_t> floors;
  for (uint32_t s : up) {
    const Surface& surface = scene.surfaces[s];
    bool free_below = false, room_above = false, roofed = false, room_below = false;
    for (const Vec3& p : PlanSamplePoints(surface)) {
      bool below = false;
      for (uint32_t t : up) {
        if (t == s || !ProjectionContains(scene.surfaces[t], p.x, p.y)) continue;
        const double dz = p.z - PlaneZ(scene.surfaces[t], p.x, p.y);
        if (dz > kSameLevel && dz <= kFurnitureBelow) below = true;
        if (dz > kFurnitureBelow) room_below = true;
      }
      bool covered = false;
      for (uint32_t t : down) {
        if (!ProjectionContains(scene.surfaces[t], p.x, p.y)) continue;
        const double dz = PlaneZ(scene.surfaces[t], p.x, p.y) - p.z;
        if (dz > 0) roofed = true;
        if (dz > 0 && dz < height + kClearance) covered = true;
      }
      free_below |= !below;
      room_above |= !covered;
    }
    // (d) The upper side of a two-sided ceiling or roof is no floor: nothing above it at all,
    // and a storey's height or more below it.
    if (surface.TwoSided() && !roofed && room_below) continue;
    if (free_below && room_above) floors.push_back(s);
  }
  return floors;
}

std::vector<WorkplaneGrid> BuildWorkplaneGrids(const Scene& scene, const std::string& scene_path,
                                               double height, double spacing, size_t max_points) {
  const std::vector<uint32_t> floors = FindFloors(scene, height);
  if (floors.empty())
    throw InputError(scene_path, 0,
                     "no floor for the work plane: no up-facing (normal·z > 0.99), non-emitting "
                     "surface with open space above it (see README, Rooms and work planes)");
  std::vector<WorkplaneGrid> grids;
  size_t total = 0;
  for (uint32_t s : floors) {
    const Surface& surface = scene.surfaces[s];
    WorkplaneGrid grid;
    grid.surface = s;
    grid.name = SurfaceLabel(scene, s);
    grid.height = height;
    // Frame: the longest edge, projected on xy.
    double longest = -1;
    for (size_t k = 0; k < surface.polygon.size(); ++k) {
      Vec3 e = surface.polygon[(k + 1) % surface.polygon.size()] - surface.polygon[k];
      e.z = 0;
      if (Length(e) > longest) {
        longest = Length(e);
        grid.axis_u = e / Length(e);
      }
    }
    grid.axis_v = Vec3(-grid.axis_u.y, grid.axis_u.x, 0);
    double u0 = std::numeric_limits<double>::infinity(), v0 = u0, u1 = -u0, v1 = -u0;
    for (const Vec3& p : surface.polygon) {
      const Vec3 q(p.x, p.y, 0);
      u0 = std::min(u0, Dot(q, grid.axis_u));
      u1 = std::max(u1, Dot(q, grid.axis_u));
      v0 = std::min(v0, Dot(q, grid.axis_v));
      v1 = std::max(v1, Dot(q, grid.axis_v));
    }
    LayOutGrid(u0, v0, u1, v1, spacing, total, max_points, &grid);
    for (int j = 0; j < grid.nv; ++j) {
      for (int i = 0; i < grid.nu; ++i) {
        const Vec3 xy = grid.origin + (i + 0.5) * grid.spacing_u * grid.axis_u +
                        (j + 0.5) * grid.spacing_v * grid.axis_v;
        if (!ProjectionContains(surface, xy.x, xy.y)) continue;
        grid.points.push_back(
            {Vec3(xy.x, xy.y, PlaneZ(surface, xy.x, xy.y) + height), Vec3(0, 0, 1)});
        grid.cells.push_back({i, j});
      }
    }
    total += grid.points.size();
    if (!grid.points.empty()) grids.push_back(std::move(grid));
  }
  if (grids.empty())
    throw InputError(scene_path, 0, "the floors are too small for any work-plane grid point");
  return grids;
}

void MeasureWorkplanes(const Scene& scene, const Mesh& mesh, const ProgressiveSolver& solver,
                       const Visibility& visibility, double ray_epsilon, uint64_t seed,
                       std::vector<WorkplaneGrid>* grids) {
  std::vector<Sensor> all;
  for (const WorkplaneGrid& g : *grids) all.insert(all.end(), g.points.begin(), g.points.end());
  const std::vector<SensorReading> readings =
      MeasureSensors(scene, mesh, solver, visibility, all, ray_epsilon, seed ^ 0x3091a7eull);
  size_t next = 0;
  for (WorkplaneGrid& g : *grids) {
    g.readings.assign(readings.begin() + next, readings.begin() + next + g.points.size());
    next += g.points.size();
  }
}

nlohmann::json WorkplaneStatistics(const std::vector<WorkplaneGrid>& grids) {
  nlohmann::json out = nlohmann::json::array();
  for (const WorkplaneGrid& g : grids) {
    double sum = 0, lo = std::numeric_limits<double>::infinity(), hi = -lo;
    double unshot_max = 0, bound_max = 0, estimate_max = 0;
    for (const SensorReading& r : g.readings) {
      unshot_max = std::max(unshot_max, r.unshot_lux);
      estimate_max = std::max(estimate_max, r.error_estimate_lux);
      bound_max = std::max(bound_max, r.error_bound_lux);
      sum += r.lux;
      lo = std::min(lo, r.lux);
      hi = std::max(hi, r.lux);
    }
    const double avg = g.readings.empty() ? 0 : sum / double(g.readings.size());
    if (g.readings.empty()) lo = hi = 0;
    nlohmann::json j;
    j["surface"] = g.surface_name.empty() ? g.name : g.surface_name;
    j["surface_index"] = g.surface;
    if (g.room >= 0) {
      j["room_id"] = g.room + 1;
      j["room"] = g.name;
      j["border_m"] = g.border;
      j["dropped_in_furniture"] = g.dropped_in_furniture;
    }
    j["height_m"] = g.height;
    j["spacing_m"] = g.spacing;
    j["spacing_u_m"] = g.spacing_u;
    j["spacing_v_m"] = g.spacing_v;
    j["size_m"] = {g.length_u, g.length_v};
    j["grid"] = {g.nu, g.nv};
    j["points"] = g.points.size();
    j["E_avg_lux"] = avg;
    j["E_min_lux"] = lo;
    j["E_max_lux"] = hi;
    j["U0"] = avg > 0 ? lo / avg : 0.0;
    j["unshot_lux_max"] = unshot_max;
    j["error_estimate_lux_max"] = estimate_max;
    j["error_bound_lux_max"] = bound_max;
    out.push_back(j);
  }
  return out;
}

void WriteWorkplaneCsv(const std::string& path, const std::vector<WorkplaneGrid>& grids) {
  std::string out =
      "grid,x,y,z,nx,ny,nz,E_r,E_g,E_b,illuminance_lux,illuminance_lux_shot,unshot_lux,"
      "error_estimate_lux,error_bound_lux\n";
  char line[512];
  for (size_t g = 0; g < grids.size(); ++g) {
    for (size_t i = 0; i < grids[g].points.size(); ++i) {
      const Sensor& s = grids[g].points[i];
      const SensorReading& r = grids[g].readings.at(i);
      std::snprintf(line, sizeof line,
                    "%zu,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g\n",
                    g, s.position.x, s.position.y, s.position.z, s.normal.x, s.normal.y, s.normal.z,
                    r.irradiance.r, r.irradiance.g, r.irradiance.b, r.lux, r.lux_shot, r.unshot_lux,
                    r.error_estimate_lux, r.error_bound_lux);
      out += line;
    }
  }
  CreateParentDirectories(path);
  WriteStringAtomically(path, out);
}

std::vector<PlanTriangle> WorkplanePlan(const std::vector<WorkplaneGrid>& grids) {
  std::vector<size_t> order(grids.size());
  for (size_t g = 0; g < grids.size(); ++g) order[g] = g;
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) {
    return grids[a].points.front().position.z < grids[b].points.front().position.z;
  });
  std::vector<PlanTriangle> plan;
  for (size_t g : order) {
    const WorkplaneGrid& grid = grids[g];
    const Vec3 du = grid.spacing_u * grid.axis_u, dv = grid.spacing_v * grid.axis_v;
    for (size_t k = 0; k < grid.points.size(); ++k) {
      const Vec3 c = grid.origin + double(grid.cells[k][0]) * du + double(grid.cells[k][1]) * dv;
      const Vec2 a(c.x, c.y), b(c.x + du.x, c.y + du.y), d(c.x + dv.x, c.y + dv.y),
          e(c.x + du.x + dv.x, c.y + du.y + dv.y);
      const double lux = grid.readings.at(k).lux;
      plan.push_back({{a, b, e}, {lux, lux, lux}});
      plan.push_back({{a, e, d}, {lux, lux, lux}});
    }
  }
  return plan;
}

std::vector<PlanTriangle> FloorPlan(const Scene& scene, const Mesh& mesh,
                                    const ProgressiveSolver& solver,
                                    const std::vector<uint32_t>& floors) {
  std::vector<uint32_t> order = floors;
  std::stable_sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) {
    return PolygonCentroidOfVertices(scene.surfaces[a].polygon).z <
           PolygonCentroidOfVertices(scene.surfaces[b].polygon).z;
  });
  const std::vector<Rgb>& direct = solver.DirectIrradiance();
  const std::vector<Rgb>& indirect = solver.IndirectIrradiance();
  const std::vector<Rgb>& unshot = solver.EstimateUnshot().irradiance;  // as the .vtp's
  auto lux = [&](uint32_t v) { return IlluminanceLux(direct[v] + indirect[v] + unshot[v]); };
  std::vector<PlanTriangle> plan;
  for (uint32_t s : order) {
    for (uint32_t p = mesh.surface_first_patch[s]; p < mesh.surface_first_patch[s + 1]; ++p) {
      const Patch& patch = mesh.patches[p];
      for (uint32_t e = patch.first_element; e < patch.first_element + patch.element_count; ++e) {
        const Element& el = mesh.elements[e];
        auto xy = [&](int k) {
          const Vec3& q = mesh.vertices[el.v[k]].position;
          return Vec2(q.x, q.y);
        };
        plan.push_back({{xy(0), xy(1), xy(2)}, {lux(el.v[0]), lux(el.v[1]), lux(el.v[2])}});
        if (el.count == 4)
          plan.push_back({{xy(0), xy(2), xy(3)}, {lux(el.v[0]), lux(el.v[2]), lux(el.v[3])}});
      }
    }
  }
  return plan;
}

}  // namespace beamrad
