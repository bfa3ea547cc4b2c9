// radiosity/pipeline/solve_job_statistics.cpp — the statistics JSON of a solve job
// (README, Statistics, lists every key).
#include <algorithm>
#include <limits>

#include "measure/orientation.h"
#include "pipeline/solve_job_internal.h"
#include "util/version.h"

namespace beamrad {
namespace solve_job {
namespace {

nlohmann::json ToJson(const Rgb& v) {
  return nlohmann::json::array({v.r, v.g, v.b});
}

// The illuminance range of the scene (summary line): min / area-weighted mean / max of the
// vertex illuminance over the elements of non-emitting surfaces.
nlohmann::json SceneIlluminance(const Scene& scene, const Mesh& mesh,
                                const ProgressiveSolver& solver) {
  const std::vector<Rgb>& direct = solver.DirectIrradiance();
  const std::vector<Rgb>& indirect = solver.IndirectIrradiance();
  double lo = std::numeric_limits<double>::infinity(), hi = -lo, sum = 0, area = 0;
  for (const Element& e : mesh.elements) {
    if (scene.materials[scene.surfaces[e.surface].material].IsEmitter()) continue;
    for (int k = 0; k < e.count; ++k) {
      const double lux = IlluminanceLux(direct[e.v[k]] + indirect[e.v[k]]);
      lo = std::min(lo, lux);
      hi = std::max(hi, lux);
      sum += lux * e.area / e.count;
    }
    area += e.area;
  }
  if (!(area > 0)) return {{"min", 0.0}, {"mean", 0.0}, {"max", 0.0}};
  return {{"min", lo}, {"mean", sum / area}, {"max", hi}};
}

void AddModelStatistics(const JobRecord& r, nlohmann::json* stats) {
  nlohmann::json& s = *stats;
  s["version"] = Version();
  s["scene"] = r.loaded.path;
  s["surfaces"] = r.loaded.scene.surfaces.size();  // both sides of a two-sided one counted
  s["two_sided_surfaces"] = r.loaded.scene.TwoSidedCount() / 2;
  s["materials"] = r.loaded.scene.materials.size();
  s["load_warnings"] = r.loaded.scene.warnings;
  s["patches"] = r.meshed.mesh.patches.size();
  s["elements"] = r.meshed.mesh.elements.size();
  s["vertices"] = r.meshed.mesh.vertices.size();
  s["mesh_size_m"] = r.options.mesh.mesh_size;
  s["patch_size_m"] = r.options.mesh.patch_size;
  s["luminaires"] = r.loaded.luminaires->Luminaires().size();
  s["luminaire_flux_lm"] = r.loaded.luminaires->TotalFlux();
  s["luminaire_input_watts"] = r.loaded.luminaires->TotalInputWatts();
  s["sensors"] = r.sensors;
  s["threads"] = r.threads;
  s["seed"] = r.options.solver.seed;
  s["culling"] = CullModeName(r.options.cull);
  s["visibility_backend"] = r.stack.visibility->Name();
  s["ray_epsilon_m"] = r.meshed.ray_epsilon;
  s["memory_bytes_per_vertex"] =
      sizeof(MeshVertex) + 5 * sizeof(Rgb) + sizeof(double);  // mesh vertex + solver state
}

// How the solve stopped: --converge, --tolerance, --max-shots or a signal.
void AddStopStatistics(const JobRecord& r, nlohmann::json* stats) {
  nlohmann::json& s = *stats;
  const ProgressiveSolver& solver = *r.stack.solver;
  const SolverOptions& o = r.options.solver;
  s["shots"] = solver.Statistics().shots;
  if (!r.options.resume_path.empty()) s["resumed_from_shot"] = r.resumed_from_shot;
  s["unshot_fraction"] = solver.UnshotFraction();
  s["converge"] = o.converge;
  // The stop rule was met: --converge, or --tolerance before it.
  s["converged"] = solver.Converged() || r.loop.stopped_by == "tolerance";
  s["tolerance"] = r.tolerance;
  s["stopped_by"] = r.loop.stopped_by == "SIGUSR1" ? "SIGUSR1"
                    : (o.max_shots > 0 && solver.Shots() >= o.max_shots &&
                       r.loop.stopped_by == "converge" && !solver.Converged())
                        ? "max_shots"
                        : r.loop.stopped_by;
  s["tolerance_checks"] = r.loop.tolerance_checks;
  if (r.tolerance > 0) {
    s["error_estimate_mesh"] = r.loop.tolerance.mesh;
    s["error_estimate_points_max"] = r.loop.tolerance.points;
  }
  s["max_shots"] = o.max_shots;
}

void AddEnergyStatistics(const JobRecord& r, nlohmann::json* stats) {
  nlohmann::json& s = *stats;
  const ProgressiveSolver& solver = *r.stack.solver;
  const SolverStatistics& st = solver.Statistics();
  const EnergyBalance energy = solver.Energy();
  s["emitted_power_w"] = ToJson(energy.emitted);
  s["absorbed_power_w"] = ToJson(energy.absorbed);
  s["unshot_power_w"] = ToJson(energy.unshot);
  s["escaped_power_w"] = ToJson(energy.escaped);
  s["back_face_power_w"] = ToJson(energy.back_face);
  s["shots_closed"] = st.shots_closed;
  s["closure_rays"] = st.closure_rays;
  s["centroid_shots"] = st.centroid_shots;
  s["centroid_rays"] = st.centroid_rays;
  s["closure_scale"] = nlohmann::json::array({st.closure_scale_min, st.closure_scale_max});
  s["escaped_fraction"] =  // luminous-weighted, of the emitted power
      IlluminanceLux(energy.emitted) > 0
          ? IlluminanceLux(energy.escaped) / IlluminanceLux(energy.emitted)
          : 0.0;
  // Lost on the backs of one-sided surfaces (solver.h), luminous-weighted, of the emitted
  // power, and the surfaces it fell on (the ten largest shares).
  const BackFaceReport back = SolvedBackFaces(r.loaded.scene, solver);
  s["back_face_fraction"] = back.fraction;
  s["back_face_surfaces"] = BackFaceJson(r.loaded.scene, back)["surfaces"];
  s["illuminance_lux"] = SceneIlluminance(r.loaded.scene, r.meshed.mesh, solver);
  s["ambient_w_m2"] = ToJson(solver.Ambient());
}

// What every light output (sensors, work planes, .vtp/.ply, renders) adds for the light still
// unshot (solver.h UnshotEstimate); the *_shot values omit it.
nlohmann::json UnshotStatistics(const JobRecord& r) {
  const UnshotEstimate& unshot = r.stack.solver->EstimateUnshot();
  nlohmann::json u;
  u["method"] = unshot.method;
  u["generations"] = unshot.generations;
  u["scale"] = ToJson(unshot.scale);
  u["ambient_w_m2"] = ToJson(unshot.ambient);
  u["power_added_w"] = ToJson(unshot.power);
  u["escaped_fraction"] = unshot.escaped_fraction;
  double sensor_unshot = 0, sensor_bound = 0, sensor_relative = 0, sensor_estimate = 0;
  auto account = [&](const SensorReading& reading) {
    sensor_unshot = std::max(sensor_unshot, reading.unshot_lux);
    sensor_estimate = std::max(sensor_estimate, reading.error_estimate_lux);
    sensor_bound = std::max(sensor_bound, reading.error_bound_lux);
    if (reading.lux > 0)
      sensor_relative = std::max(sensor_relative, reading.unshot_lux / reading.lux);
  };
  for (const SensorReading& reading : r.readings) account(reading);
  for (const WorkplaneGrid& g : r.workplanes)
    for (const SensorReading& reading : g.readings) account(reading);
  if (!r.readings.empty() || !r.workplanes.empty()) {
    u["points_unshot_lux_max"] = sensor_unshot;
    u["points_unshot_relative_max"] = sensor_relative;
    u["points_error_estimate_lux_max"] = sensor_estimate;
    u["points_error_bound_lux_max"] = sensor_bound;
  }
  return u;
}

void AddWorkStatistics(const JobRecord& r, nlohmann::json* stats) {
  nlohmann::json& s = *stats;
  const SolverStatistics& st = r.stack.solver->Statistics();
  s["rays_cast"] = st.rays_cast;
  s["vertex_shots"] = st.vertex_shots;
  s["vertex_shots_rejected"] = st.vertex_shots_rejected;
  s["vertex_shots_hidden"] = st.vertex_shots_hidden;
  s["vertex_shots_visible"] = st.vertex_shots_visible;
  s["vertex_shots_blocked"] = st.vertex_shots_blocked;
  // --cull all: the pyramid culler counts the beams' own decisions (AddStatistics).
  if (r.options.cull == CullMode::kBeams) s["culled_by_beams"] = st.vertex_shots_hidden;
  if (r.stack.culler) r.stack.culler->AddStatistics(stats);
  s["time_load_s"] = r.time_load_s;
  s["time_mesh_s"] = r.meshed.time_s;
  s["time_accel_build_s"] = r.stack.time_accel_s;
  s["time_solve_s"] = r.loop.time_s;
  s["time_solve_total_s"] =  // the solve phase
      r.stack.time_accel_s + r.stack.time_culler_setup_s + r.loop.time_s;
  s["time_visibility_s"] = st.time_visibility_s;
  s["time_culling_s"] = st.time_culling_s;
  s["time_sensors_s"] = r.time_sensors_s;
  // The gathers of the sensors and work planes, wherever they ran (the tolerance rule builds them
  // at its first check, inside time_solve_s), and the checks' reads.
  s["time_point_gather_s"] = r.time_point_gather_s;
  s["time_tolerance_checks_s"] = r.time_tolerance_checks_s;
  s["rays_per_second"] = st.time_visibility_s > 0 ? st.rays_cast / st.time_visibility_s : 0.0;
  s["time_culler_setup_s"] = r.stack.time_culler_setup_s;
}

void AddRenderStatistics(const JobRecord& r, nlohmann::json* stats) {
  nlohmann::json& s = *stats;
  const RenderStatistics& rs = r.render->stats;
  const RenderOptions& o = r.render->options;
  const Camera& c = r.render->camera;
  s["time_render_s"] = rs.time_s;
  s["render_rays"] = rs.RenderRays();
  s["render_primary_rays"] = rs.primary_rays;
  s["render_shadow_rays"] = rs.shadow_rays;
  s["render_shadow_rays_embree"] = rs.shadow_rays_embree;
  s["render_shadow_pyramids"] = rs.shadow_shafts;
  s["render_regions"] = rs.regions;
  s["pixels_uniform_fraction"] = rs.UniformFraction();
  s["render_mode"] = RenderModeName(o.mode);
  s["render_size"] = nlohmann::json::array({o.width, o.height});
  s["render_aa_depth"] = o.aa_depth;
  s["render_camera"] = nlohmann::json::array(
      {c.eye.x, c.eye.y, c.eye.z, c.target.x, c.target.y, c.target.z, c.up.x, c.up.y, c.up.z});
  s["render_fov_deg"] = c.fov_deg;
}

}  // namespace

nlohmann::json Statistics(const JobRecord& record) {
  nlohmann::json stats;
  AddModelStatistics(record, &stats);
  AddStopStatistics(record, &stats);
  AddEnergyStatistics(record, &stats);
  stats["unshot_estimate"] = UnshotStatistics(record);
  AddWorkStatistics(record, &stats);
  if (record.render) AddRenderStatistics(record, &stats);
  if (!record.workplanes.empty()) stats["workplanes"] = WorkplaneStatistics(record.workplanes);
  return stats;
}

}  // namespace solve_job
}  // namespace beamrad
