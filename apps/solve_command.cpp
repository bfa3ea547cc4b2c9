// apps/solve_command.cpp — `beamrad solve`: options and the call into the libraries.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "commands.h"
#include "culling/culling.h"
#include "display/render.h"
#include "display/vtk_view.h"  // ParseImageSize
#include "measure/en12464.h"
#include "measure/workplane.h"
#include "pipeline/memory_budget.h"
#include "pipeline/solve_job.h"
#include "shared_options.h"
#include "util/data_paths.h"
#include "util/error.h"

namespace beamrad::apps {
namespace {

constexpr const char* kSolveHelp = R"(Solve progressive radiosity on a scene and write the lit mesh.

Reads an OBJ+MTL (Kd = reflectance, Ke = emitted radiance W/sr/m^2), MGF
(LBNL's Materials and Geometry Format: .mgf), PLY or OFF scene in metres,
meshes it into patches (shooters) and elements (receivers), shoots light from
the patch with the most unshot power until the unshot fraction drops below
--converge, and writes the radiosity at every element vertex: .vtp for ParaView
(Colors, radiosity, irradiance, illuminance_lux), .ply with vertex colours for
MeshLab, illuminance at --sensors points, and JSON statistics. PLY and OFF have
no materials: their emitters come from --emit rules, '#RRGGBB=R,G,B' (the faces
of that 8-bit colour emit radiance Ke = R,G,B) or e.g. 'z>2.9=10' (the faces
whose centroid is above 2.9 m, after --scale/--up).

Sides: a face's front is its counter-clockwise side. OBJ, PLY and OFF faces are
one-sided: light reaching a back is neither reflected nor absorbed but lost,
and counted as back-face power (statistics back_face_*; a warning above 5 %
names the surfaces). MGF faces are two-sided unless their material says
'sides 1': each side has its own receivers and radiosity, and a two-sided
emitter emits from both sides (MGF: "each surface must be made into two").
--two-sided makes every face without emission two-sided (models exported as
single faces, e.g. by SketchUp or Revit); --one-sided makes every face
one-sided, MGF ones included.

Frames: after loading, coordinates are metres with +z up. --scale multiplies
the file's coordinates; --up names the file's up axis and rotates it to +z:
--up y maps a file point (x, y, z) to (x, -z, y); x: (-z, y, x); -y: (x, z, -y);
-z: (x, -y, -z); -x: (z, y, -x). --camera, --workplane heights and the work
planes are in this transformed frame (metres, z up); the scene's own
'# camera:' comment and the --sensors CSV (points and normals, in the model's
units and axes) go through --scale/--up like the geometry, and --sensors-out
gives them back as read. A sensor outside the scene's box is warned about.

Without -o and --stats it writes out/<scene>.vtp, out/<scene>.ply and
out/<scene>.json. Without SCENE it solves the bundled office. The folder out/
is created when missing; an output in any other missing folder fails at once
(exit 2), before anything is loaded.

Checkpoints: with --checkpoint FILE the solver state is written to FILE
(atomically) every --checkpoint-every seconds, between shots. Ctrl-C (SIGINT)
or SIGTERM stops the solve after the current shot, writes FILE, writes no other
output and exits with 130 (SIGINT) or 143 (SIGTERM); a second Ctrl-C kills at
once. The same command plus --resume FILE continues to exactly the result of an
uninterrupted run; a checkpoint from another scene, mesh or solver setting is
refused (exit 1) before the scene is loaded. The stopping rule may change on
resume: --converge 0.05 (or --max-shots) after a Ctrl-C writes the outputs
at once when it is already met. SIGUSR1 (kill -USR1 PID) stops after the
current shot and writes every output as it is (not converged; the checkpoint
too, so it can still be resumed).

Culling: --cull auto (the default) picks the fastest culling stage for the
scene from its statistics before the solve (docs/BENCHMARKS.md); every mode
gives the same answer, so it only changes the time; --cull none is the
reference. The statistics say what was chosen and why (cull, cull_reason).

Rendering: --render at the default 800x600 --aa-depth 3 is final quality;
--preview (400x300, --aa-depth 1) checks a model 25 to 50 times faster (25x on the bundled office).

Memory: before meshing and again before the solver allocates, the memory the
solve needs (mesh, solver state, culling grid, Embree, outputs) is estimated;
more than --max-memory (default: 80 % of the physical memory or of the
cgroup's limit, whichever is smaller) fails at once with exit 1 and says how
much it would need, instead of an out-of-memory kill later. SIZE is bytes or a
number with K, M, G or T (powers of 1024): 512M, 8G, 1.5T.

Examples:
  beamrad solve                                    # the bundled office
  beamrad solve scenes/cornell-box.obj -o out/cb.vtp --stats out/cb.json
  beamrad solve room.obj --sensors pts.csv --sensors-out lux.csv
  beamrad solve scenes/office.obj --workplane 0.8 --workplane-out grid.csv --falsecolor plan.png
  beamrad solve scenes/office.obj --report out/report.html --task office-writing  # per room
  beamrad solve model.obj --scale 0.001 --up y     # millimetres, Y up
  beamrad solve scenes/mgf/office2.mgf --up y       # MGF, Y up (two-sided by default)
  beamrad solve scenes/office.obj --render out/office.png --preview   # a quick look
  beamrad solve scenes/office.obj --cull none       # the reference: no culling, same answer
  beamrad solve scan.ply --emit '#FFFFFF=10,10,10'  # white faces emit Ke 10 W/sr/m^2
  beamrad solve big.obj --checkpoint out/big.ckpt   # Ctrl-C, then:
  beamrad solve big.obj --checkpoint out/big.ckpt --resume out/big.ckpt)";

class SolveCommand final : public Command {
 public:
  // The options in the order --help lists them, in groups.
  void Add(CLI::App& parent) override {
    CLI::App* solve = app_ = parent.add_subcommand("solve", kSolveHelp);
    solve->add_option("scene", job.scene_path,
                      "Scene file (.obj, .mgf, .ply, .off); default: the bundled office");
    solve->add_option("-o,--output", job.outputs, "Output mesh (.vtp, .ply); repeatable");
    solve->add_option("--stats", job.stats_path, "Write statistics as JSON to this file");
    AddMeshOptions(solve, &job.mesh);
    AddSolveOptions(solve);
    AddLuminaireOptions(solve, &job.luminaires);
    solve->add_option("--sensors", job.sensors_in,
                      "Sensor points CSV (header x,y,z,nx,ny,nz), in the model's frame: "
                      "transformed by --scale/--up like the scene");
    solve->add_option("--sensors-out", job.sensors_out,
                      "Write irradiance (W/m^2) and illuminance (lux) at the sensors to this CSV");
    solve->add_option(
        "--workplane", workplane_spec,
        "HEIGHT[,SPACING]: illuminance grids HEIGHT m above each room's floor (rooms found in "
        "the model, README, Rooms), --workplane-border from the walls, spacing in m (default "
        "EN 12464-1: 0.2*5^log10(d)); E_avg/E_min/E_max/U0 per room in the statistics");
    solve->add_option("--workplane-out", job.workplane_out,
                      "Write the work-plane points "
                      "(grid,x,y,z,nx,ny,nz,E_r,E_g,E_b,illuminance_lux) to this CSV");
    solve->add_option("--falsecolor", job.falsecolor_path,
                      "Write a plan-view false-colour PNG of the work planes (else of the floors), "
                      "with a lux legend, isolux lines, walls and room names");
    AddRoomOptions(solve);
    AddRenderOptions(solve);
    AddLoadOptions(solve, &job.load, &emit_rules);
    AddJobOptions(solve);
  }

  int Run() override {
    job.cull = beamrad::ParseCullMode(cull);
    if (preview) {  // a quick look; what the user set explicitly stays
      if (size_option->count() == 0) render_size = "400x300";
      if (aa_option->count() == 0) job.render.aa_depth = 1;
      if (penumbra_option->count() == 0) job.render.penumbra_refine = 0;
    }
    beamrad::ParseImageSize(render_size, &job.render.width, &job.render.height);
    job.render.mode = beamrad::ParseRenderMode(render_mode);
    if (!render_crop.empty()) beamrad::ParseRenderCrop(render_crop, &job.render);
    if (!background.empty()) job.render.background = beamrad::ParseBackground(background);
    if (!solve_max_memory.empty()) job.max_memory = beamrad::ParseMemorySize(solve_max_memory);
    job.workplane = !workplane_spec.empty();
    if (job.workplane)
      beamrad::ParseWorkplaneSpec(workplane_spec, &job.workplane_height, &job.workplane_spacing);
    if (checkpoint_every->count() > 0 && job.checkpoint_path.empty())
      throw beamrad::UsageError("--checkpoint-every needs --checkpoint FILE");
    ApplySharedOptions(emit_rules, &job.load, job.solver);
    job.default_output_dir = "out";  // created when missing; any other missing folder fails
    explicit_stats = !job.stats_path.empty();
    if (job.outputs.empty() && !explicit_stats) {
      const std::string scene =
          job.scene_path.empty() ? beamrad::DefaultScenePath() : job.scene_path;
      const std::string stem = std::filesystem::path(scene).stem().string();
      job.outputs = {"out/" + stem + ".vtp", "out/" + stem + ".ply"};
      job.stats_path = "out/" + stem + ".json";
    }
    const nlohmann::json stats = beamrad::RunSolveJob(job);
    PrintSummary(stats);  // also under -q: it silences only the progress bars
    return 0;
  }

 private:
  // Rooms, work planes over them and the report (rooms.h, room_report.h, en12464.h).
  void AddRoomOptions(CLI::App* solve) {
    solve
        ->add_option("--workplane-border", job.workplane_border,
                     "Band along the walls left out of each room's work plane, m (EN 12464-1)")
        ->capture_default_str();
    solve->add_option("--room-floors", job.rooms.floor_patterns,
                      "Room floors are the up-facing surfaces whose group/object or material "
                      "name matches these shell patterns ('*floor*,Hall_?'); default: the floor "
                      "rule (README, Rooms)");
    solve->add_option("--room-name", job.rooms.renames,
                      "'ID=NAME' or 'OLD=NAME': rename a room found in the model (repeatable)");
    solve->add_option("--report", job.report_path,
                      "Write a per-room lighting report (.html, and .json/.csv beside it): "
                      "E_avg/E_min/E_max/U0 per room against --task, plans and a view");
    solve
        ->add_option("--task", job.task,
                     "EN 12464-1 task the report checks each room against (--list-tasks)")
        ->capture_default_str();
    solve->add_option("--target", job.target,
                      "Your own target instead of --task: EM[,U0] (maintained lux, uniformity)");
    solve->add_flag_callback(
        "--list-tasks",
        [] {
          std::printf("%s", beamrad::LightingTaskTable().c_str());
          throw CLI::Success();
        },
        "Print the EN 12464-1 tasks --task knows, with their lux and U0, and exit");
  }

  // --converge … --kappa: when to stop, how to cull, how to sample.
  void AddSolveOptions(CLI::App* solve) {
    solve
        ->add_option("--converge", job.solver.converge,
                     "Stop when unshot power / emitted power falls below this")
        ->capture_default_str();
    solve->add_option(
        "--tolerance", job.tolerance,
        "Also stop once the estimated error of the illuminance is below this share of "
        "the reading at every sensor and work-plane point and, area-weighted, on the "
        "mesh (default: the value of --converge; 0: --converge only)");
    AddMaxShotsOption(solve, &job.solver.max_shots, "Stop after this many shots (0: no limit)");
    solve
        ->add_option("--cull", cull,
                     "Visibility culling before rays: auto (the fastest for the scene, chosen from "
                     "its statistics: use it) | none (no culling: reference runs) | beams | "
                     "pyramids | all; every mode gives the same answer")
        ->capture_default_str();
    solve
        ->add_option("--grid", job.cull_options.grid,
                     "Voxel grid resolution N (N^3) for the culling stages; 0: automatic")
        ->capture_default_str();
    AddCullTuningOptions(solve, &job.cull_options);
    solve
        ->add_option("--threads", job.threads,
                     "Worker threads (0: all cores); results do not depend on it")
        ->capture_default_str();
    AddSamplingOptions(solve, &job.solver);
  }

  // The display pass (render.h).
  void AddRenderOptions(CLI::App* solve) {
    solve->add_option("--render", job.renders,
                      "Render the solved scene to this image (.png tone-mapped sRGB, .pfm/.hdr "
                      "linear radiance); repeatable");
    solve->add_option(
        "--camera", job.camera,
        "ex,ey,ez,tx,ty,tz[,ux,uy,uz]: eye, target (and up) in metres, in the frame after "
        "--scale/--up (z up); default: the scene's '# camera:' comment, else automatic");
    solve->add_option("--fov", job.fov_deg,
                      "Vertical field of view in degrees (default: the scene's '# fov:', else 50; "
                      "60 with the automatic camera)");
    solve->add_flag(
        "--preview", preview,
        "A fast check render: 400x300, --aa-depth 1, --penumbra-refine 0 (25 to 50 "
        "times faster than the default; --size/--aa-depth given still win); the default "
        "800x600 --aa-depth 3 is final quality");
    size_option =
        solve->add_option("--size", render_size, "Rendered image size WxH")->capture_default_str();
    aa_option =
        solve
            ->add_option(
                "--aa-depth", job.render.aa_depth,
                "Antialiasing levels below the pixel: leaves of 1/2^D pixel per side (3: 8x8 "
                "= 1/64 pixel)")
            ->capture_default_str();
    solve
        ->add_option("--render-mode", render_mode,
                     "beams (pyramidal beam tracing) | supersample ((2^D)^2 jittered rays per "
                     "pixel, the reference) | interpolated (no shadow rays: the mesh solution "
                     "as ParaView shows it; fast)")
        ->capture_default_str();
    solve->add_option("--background", background,
                      "R,G,B radiance where no surface is seen (default 0,0,0)");
    penumbra_option =
        solve
            ->add_option(
                "--penumbra-refine", job.render.penumbra_refine,
                "Beams: extra source-subdivision levels (4x the shadow samples each) where a "
                "shadow pyramid is partial; 0: the supersample reference's sampling")
            ->check(CLI::Range(0, 3))
            ->capture_default_str();
    solve->add_option("--render-crop", render_crop,
                      "x,y,w,h: render only these pixels (the rest stays black)");
    solve->add_flag("--wireframe", job.render.wireframe,
                    "Darken the element edges in the rendered image");
  }

  // Exposure, progress, checkpoints, memory.
  void AddJobOptions(CLI::App* solve) {
    solve->add_option("--exposure", job.exposure,
                      "Tone-map exposure for Colors (default: automatic)");
    solve->add_flag("-q,--quiet", job.quiet,
                    "No progress bar (the summary, warnings and 'wrote' lines stay)");
    solve->add_option("--checkpoint", job.checkpoint_path,
                      "Write the solver state to this file periodically and on SIGINT/SIGTERM");
    checkpoint_every = solve
                           ->add_option("--checkpoint-every", job.checkpoint_every,
                                        "Seconds between checkpoints (0: after every shot)")
                           ->capture_default_str();
    solve->add_option("--resume", job.resume_path,
                      "Continue from this checkpoint (same scene and settings)");
    solve
        ->add_option("--max-memory", solve_max_memory,
                     "SIZE (e.g. 8G, 512M, bytes): refuse a solve estimated to need more; "
                     "default 80% of the physical memory (or cgroup limit)")
        ->type_name("SIZE");
    // Tests: behave as if SIGINT arrived once this many shots are done.
    solve->add_option("--stop-after-shots", job.stop_after_shots)->group("");
  }

  // The one-line summary with a light level, the warnings, each phase's time and what was
  // written, on stderr.
  void PrintSummary(const nlohmann::json& stats) const {
    std::string light;
    char buffer[512];
    const nlohmann::json no_grids = nlohmann::json::array();
    const nlohmann::json& grids = stats.contains("workplanes") ? stats["workplanes"] : no_grids;
    if (grids.size() > 3) {  // a building: the range over its rooms, and the least uniform
      double lo = 1e300, hi = -1e300;
      const nlohmann::json* worst = &grids[0];
      for (const nlohmann::json& grid : grids) {
        lo = std::min(lo, grid["E_avg_lux"].get<double>());
        hi = std::max(hi, grid["E_avg_lux"].get<double>());
        if (grid["U0"].get<double>() < (*worst)["U0"].get<double>()) worst = &grid;
      }
      std::snprintf(buffer, sizeof buffer,
                    "work planes of %zu rooms: E_avg %.4g to %.4g lx, lowest U0 %.2f (%s)",
                    grids.size(), lo, hi, (*worst)["U0"].get<double>(),
                    (*worst).value("room", (*worst)["surface"].get<std::string>()).c_str());
      light = buffer;
    } else if (!grids.empty()) {
      for (const nlohmann::json& grid : grids) {
        std::snprintf(buffer, sizeof buffer,
                      "%swork plane %s: E_avg %.4g lx, E_min %.4g lx, U0 %.2f",
                      light.empty() ? "" : "; ",
                      grid.value("room", grid["surface"].get<std::string>()).c_str(),
                      grid["E_avg_lux"].get<double>(), grid["E_min_lux"].get<double>(),
                      grid["U0"].get<double>());
        light += buffer;
      }
    } else {
      const nlohmann::json& e = stats["illuminance_lux"];
      std::snprintf(buffer, sizeof buffer, "illuminance %.4g to %.4g lx (mean %.4g lx)",
                    e["min"].get<double>(), e["max"].get<double>(), e["mean"].get<double>());
      light = buffer;
    }
    const double escaped = stats["escaped_fraction"].get<double>();
    if (escaped > 0.01) {
      std::snprintf(buffer, sizeof buffer, "; %.1f%% of the power escaped", 100 * escaped);
      light += buffer;
    }
    const double back_face = stats.value("back_face_fraction", 0.0);
    if (back_face > 0.01) {
      std::snprintf(buffer, sizeof buffer, "; %.1f%% lost on back faces", 100 * back_face);
      light += buffer;
    }
    std::string cull_text = "--cull " + stats["cull"].get<std::string>();
    if (stats["cull_requested"] == "auto")
      cull_text = "--cull auto: " + stats["cull"].get<std::string>() + " (" +
                  stats["cull_reason"].get<std::string>() + ")";
    std::fprintf(stderr, "beamrad: %s: %d elements, %d vertices, %d shots, unshot %.3g%%; %s; %s\n",
                 stats["scene"].get<std::string>().c_str(), stats["elements"].get<int>(),
                 stats["vertices"].get<int>(), stats["shots"].get<int>(),
                 100 * stats["unshot_fraction"].get<double>(), light.c_str(), cull_text.c_str());
    if (!stats["converged"].get<bool>()) {
      const uint64_t max_shots = stats["max_shots"].get<uint64_t>();
      std::fprintf(stderr,
                   "beamrad: warning: not converged: the solve stopped after %d shots%s with "
                   "%.3g%% of the emitted power unshot (--converge %g), so the results are too "
                   "dark; raise --max-shots (0: no limit) or loosen --converge\n",
                   stats["shots"].get<int>(),
                   stats["stopped_by"] == "SIGUSR1" ? " (SIGUSR1)"
                   : max_shots > 0 ? (" (--max-shots " + std::to_string(max_shots) + ")").c_str()
                                   : "",
                   100 * stats["unshot_fraction"].get<double>(), stats["converge"].get<double>());
    }
    std::string phases = "load " + Seconds(stats["time_load_s"]) + ", mesh " +
                         Seconds(stats["time_mesh_s"]) + ", solve " +
                         Seconds(stats["time_solve_total_s"]);
    const bool workplane = job.workplane || !job.report_path.empty();
    if (!job.sensors_in.empty() || workplane)
      phases += std::string(workplane ? ", work plane" : ", sensors") +
                (workplane && !job.sensors_in.empty() ? " and sensors " : " ") +
                Seconds(stats["time_sensors_s"]);
    if (stats.contains("time_render_s"))
      phases += std::string(job.renders.empty() ? ", report view " : ", render ") +
                Seconds(stats["time_render_s"]);
    phases += ", write " + Seconds(stats["time_write_s"]);
    std::fprintf(stderr, "beamrad: time: %s (total %s)\n", phases.c_str(),
                 Seconds(stats["time_total_s"]).c_str());
    for (const std::string& out : job.outputs)
      std::fprintf(stderr, "beamrad: wrote %s\n", out.c_str());
    if (!job.stats_path.empty())
      std::fprintf(stderr, "beamrad: wrote %s\n", job.stats_path.c_str());
    if (!job.sensors_out.empty())
      std::fprintf(stderr, "beamrad: wrote %s\n", job.sensors_out.c_str());
    if (!job.workplane_out.empty())
      std::fprintf(stderr, "beamrad: wrote %s\n", job.workplane_out.c_str());
    if (!job.falsecolor_path.empty())
      std::fprintf(stderr, "beamrad: wrote %s\n", job.falsecolor_path.c_str());
    if (stats.contains("report"))
      for (const auto& path : stats["report"]["files"])
        std::fprintf(stderr, "beamrad: wrote %s\n", path.get<std::string>().c_str());
    if (!job.renders.empty())
      std::fprintf(stderr,
                   "beamrad: rendered %s in %.2f s (%s, %.1f%% of the pixels uniform; %s)\n",
                   job.renders.front().c_str(), stats["time_render_s"].get<double>(),
                   stats["render_mode"].get<std::string>().c_str(),
                   100 * stats["pixels_uniform_fraction"].get<double>(),
                   preview ? "--preview: a quick check, not final quality"
                           : "final quality; --preview checks a model 25 to 50 times faster");
    for (size_t i = 1; i < job.renders.size(); ++i)
      std::fprintf(stderr, "beamrad: wrote %s\n", job.renders[i].c_str());
  }
  static std::string Seconds(const nlohmann::json& value) {
    char buffer[32];
    std::snprintf(buffer, sizeof buffer, "%.2f s", value.get<double>());
    return buffer;
  }

  beamrad::SolveJobOptions job;
  std::string cull = "auto";
  bool preview = false;
  CLI::Option *size_option = nullptr, *aa_option = nullptr, *penumbra_option = nullptr;
  std::vector<std::string> emit_rules;
  bool explicit_stats = false;
  std::string workplane_spec;
  std::string render_size = "800x600", render_mode = "beams", background;
  std::string render_crop;
  std::string solve_max_memory;
  CLI::Option* checkpoint_every = nullptr;
};

}  // namespace

std::unique_ptr<Command> MakeSolveCommand() {
  return std::make_unique<SolveCommand>();
}

}  // namespace beamrad::apps
