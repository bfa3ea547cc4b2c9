// apps/beamrad.cpp — the beamrad command-line tool.
//
// Thin: it parses options with CLI11 and calls the libraries. Exit codes:
// 0 success, 1 bad input (file named with its line) or more than --max-memory,
// 2 bad usage, 130 / 143 `solve` stopped by SIGINT / SIGTERM (after writing its
// --checkpoint).
#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "culling/culling.h"
#include "display/render.h"
#include "display/vtk_view.h"
#include "generators/scene_generators.h"
#include "measure/workplane.h"
#include "pipeline/bench_job.h"
#include "pipeline/memory_budget.h"
#include "pipeline/solve_job.h"
#include "util/atomic_file.h"
#include "util/error.h"
#include "util/version.h"

namespace {

constexpr const char* kSolveHelp = R"(Solve progressive radiosity on a scene and write the lit mesh.

Reads an OBJ+MTL (Kd = reflectance, Ke = emitted radiance W/sr/m^2), PLY or OFF
scene in metres, meshes it into patches (shooters) and elements (receivers),
shoots light from the patch with the most unshot power until the unshot
fraction drops below --converge, and writes the radiosity at every element
vertex: .vtp for ParaView (Colors, radiosity, irradiance, illuminance_lux),
.ply with vertex colours for MeshLab, illuminance at --sensors points, and
JSON statistics.

Without -o and --stats it writes out/<scene>.vtp, out/<scene>.ply and
out/<scene>.json. Without SCENE it solves the bundled office.

Checkpoints: with --checkpoint FILE the solver state is written to FILE
(atomically) every --checkpoint-every seconds, between shots. Ctrl-C (SIGINT)
or SIGTERM stops the solve after the current shot, writes FILE, writes no other
output and exits with 130 (SIGINT) or 143 (SIGTERM); a second Ctrl-C kills at
once. The same command plus --resume FILE continues to exactly the result of an
uninterrupted run; a checkpoint from another scene, mesh or solver setting is
refused (exit 1).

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
  beamrad solve room.obj --workplane 0.8 --workplane-out grid.csv --falsecolor plan.png
  beamrad solve model.obj --scale 0.001 --up y     # millimetres, Y up
  beamrad solve big.obj --checkpoint out/big.ckpt   # Ctrl-C, then:
  beamrad solve big.obj --checkpoint out/big.ckpt --resume out/big.ckpt)";

constexpr const char* kGenHelp = R"(Generate a standard test scene as OBJ+MTL (metres, Z up).

Kinds:
  office-floor  --rooms NxM rooms (default 4x3) with 0.2 m walls, doors,
                desks, chairs, cabinets, ceiling luminaires in some rooms,
                suspended panels, and one sealed room (~21 000 elements at the
                default mesh size)
  cubes         --cubes N cubes (default 2060, 12 360 polygons) of random size
                and position in a box, a few of them emitting
  city          --blocks N blocks per side (default 13, ~9 100 polygons) of
                buildings on a street grid under an emitting sky panel; solve
                it with --patch-size 16 --mesh-size 4

The same kind, options and --seed always give the same files.

Examples:
  beamrad gen office-floor -o out/floor.obj
  beamrad gen cubes --seed 7 -o out/cubes.obj
  beamrad gen city -o out/city.obj && beamrad solve out/city.obj --patch-size 16 --mesh-size 4)";

constexpr const char* kBenchHelp =
    R"(Run every culling mode on the same mesh and report the speedups.

For each SCENE (default: the bundled office) the mesh, the Embree scene and the
source samples are built once; each mode in --modes is solved --repeat times
(interleaved with the others), and the table gives the median wall time of the
solve, the speedup versus --cull none, rays cast, vertex-shots culled, time in
the beams and in the ray loop, and the largest per-vertex relative difference
of the radiosity versus none. It exits 1 if any mode differs from none by more
than --tolerance. It also casts the solver's own recorded shadow rays with bare
rtcOccluded1 calls and prints the solver's rays/s as a fraction of that.

Examples:
  beamrad gen office-floor -o out/floor.obj
  beamrad bench out/floor.obj --modes none,beams --repeat 3 --json out/bench.json
  beamrad bench out/floor.obj --grid 10,30,60,90      # voxel resolution sweep)";

constexpr const char* kViewHelp =
    R"(Render an exported solution (.vtp from beamrad solve) into a PNG with VTK.

--array Colors shows the tone-mapped vertex colours as they are (direct RGB);
--array illuminance_lux (or another point array) maps it through the false-colour
scale of --falsecolor, with a colour bar in lux. Surfaces are unlit and
one-sided (back faces culled), so the automatic camera, from above the -x,-y
corner, looks into the rooms. --camera takes eye and target (and up, default
+z) in metres; the vertical field of view is 50 degrees.

VTK renders through X: without a display, run it under a virtual X server
(Debian package xvfb), e.g.  xvfb-run -a beamrad view out/office.vtp -o out/office.png

Examples:
  xvfb-run -a beamrad view out/office.vtp -o out/office.png
  xvfb-run -a beamrad view out/office.vtp -o out/lux.png --array illuminance_lux --size 1200x900
  xvfb-run -a beamrad view out/office.vtp -o out/desk.png --camera 0.35,0.3,1.65,3.2,2.3,0.95)";

// "a,b,c" → {"a", "b", "c"}.
std::vector<std::string> SplitList(const std::string& text) {
  std::vector<std::string> parts;
  std::string current;
  for (char c : text) {
    if (c == ',') {
      parts.push_back(current);
      current.clear();
    } else {
      current += c;
    }
  }
  parts.push_back(current);
  return parts;
}

// "4x3" → (4, 3).
bool ParseRooms(const std::string& text, int* x, int* y) {
  char sep = 0, extra = 0;
  return std::sscanf(text.c_str(), "%d%c%d%c", x, &sep, y, &extra) == 3 &&
         (sep == 'x' || sep == 'X');
}

}  // namespace

int main(int argc, char** argv) {
  using beamrad::SolveJobOptions;
  CLI::App app{"beamrad — radiosity for architectural scenes, with occluder-beam culling"};
  app.set_version_flag("--version", std::string("beamrad ") + beamrad::Version());
  app.require_subcommand(1);

  SolveJobOptions job;
  std::string cull = "none";
  std::vector<std::string> emit_rules;
  bool explicit_stats = false;
  CLI::App* solve = app.add_subcommand("solve", kSolveHelp);
  solve->add_option("scene", job.scene_path,
                    "Scene file (.obj, .ply, .off); default: the bundled office");
  solve->add_option("-o,--output", job.outputs, "Output mesh (.vtp, .ply); repeatable");
  solve->add_option("--stats", job.stats_path, "Write statistics as JSON to this file");
  solve->add_option("--mesh-size", job.mesh.mesh_size, "Element (receiver) size in metres")
      ->capture_default_str();
  solve->add_option("--patch-size", job.mesh.patch_size, "Patch (shooter) size in metres")
      ->capture_default_str();
  solve
      ->add_option("--converge", job.solver.converge,
                   "Stop when unshot power / emitted power falls below this")
      ->capture_default_str();
  solve->add_option("--max-shots", job.solver.max_shots, "Stop after this many shots (0: no limit)")
      ->check([](const std::string& v) {  // else "-1" wraps to 2^64 - 1
        return v.find('-') == std::string::npos ? std::string() : "must be ≥ 0, got " + v;
      })
      ->capture_default_str();
  solve
      ->add_option("--cull", cull,
                   "Visibility culling before rays: none | beams | pyramids | all (all give the "
                   "same answer)")
      ->capture_default_str();
  solve
      ->add_option("--grid", job.cull_options.grid,
                   "Voxel grid resolution N (N^3) for the culling stages; 0: automatic")
      ->capture_default_str();
  solve
      ->add_option("--occluders", job.cull_options.occluders,
                   "Occluder beams (umbrae) built per shot by --cull beams")
      ->capture_default_str();
  solve
      ->add_option(
          "--pyramid-max-candidates", job.cull_options.pyramid_max_candidates,
          "PYSHA N_max: receivers whose shadow pyramid lists more candidates use full-scene rays")
      ->capture_default_str();
  solve
      ->add_option("--pyramid-min-rays", job.cull_options.pyramid_min_rays,
                   "PYSHA R_min: receivers needing fewer rays use full-scene rays")
      ->capture_default_str();
  solve
      ->add_option("--threads", job.threads,
                   "Worker threads (0: all cores); results do not depend on it")
      ->capture_default_str();
  solve->add_option("--seed", job.solver.seed, "Seed of the source-sample jitter")
      ->capture_default_str();
  solve
      ->add_option("--kappa", job.solver.sampling.kappa,
                   "Source subdivision: split a source piece while sqrt(area) > kappa * distance")
      ->capture_default_str();
  solve
      ->add_option(
          "--luminaires", job.luminaire_files,
          "Luminaire placement file (IES/EULUMDAT luminaires; README, Luminaires); repeatable")
      ->allow_extra_args(false);  // one value per occurrence: a scene path after it stays the scene
  solve
      ->add_option("--luminaire", job.luminaire_statements,
                   "One luminaire or grid, e.g. 'lamp.ies at 2 3 2.7 pitch 30' or "
                   "'grid lamp.ldt 3x4 over 0 0 6 8 at 2.7'; repeatable")
      ->allow_extra_args(false);
  solve->add_option("--sensors", job.sensors_in, "Sensor points CSV (header x,y,z,nx,ny,nz)");
  solve->add_option("--sensors-out", job.sensors_out,
                    "Write irradiance (W/m^2) and illuminance (lux) at the sensors to this CSV");
  std::string workplane_spec;
  solve->add_option("--workplane", workplane_spec,
                    "HEIGHT[,SPACING]: illuminance grids HEIGHT m above every floor, spacing in m "
                    "(default EN 12464-1: 0.2*5^log10(d)); E_avg/E_min/E_max/U0 in the statistics");
  solve->add_option(
      "--workplane-out", job.workplane_out,
      "Write the work-plane points (grid,x,y,z,nx,ny,nz,E_r,E_g,E_b,illuminance_lux) to this CSV");
  solve->add_option("--falsecolor", job.falsecolor_path,
                    "Write a plan-view false-colour PNG of the work planes (else of the floors), "
                    "with a lux legend");
  solve->add_option("--render", job.renders,
                    "Render the solved scene to this image (.png tone-mapped sRGB, .pfm/.hdr "
                    "linear radiance); repeatable");
  solve->add_option("--camera", job.camera,
                    "ex,ey,ez,tx,ty,tz[,ux,uy,uz]: eye, target (and up) in metres; default: the "
                    "scene's '# camera:' comment, else automatic");
  solve->add_option("--fov", job.fov_deg,
                    "Vertical field of view in degrees (default: the scene's '# fov:', else 50; 60 "
                    "with the automatic camera)");
  std::string render_size = "800x600", render_mode = "beams", background;
  solve->add_option("--size", render_size, "Rendered image size WxH")->capture_default_str();
  solve
      ->add_option("--aa-depth", job.render.aa_depth,
                   "Antialiasing levels below the pixel: leaves of 1/2^D pixel per side (3: 8x8 = "
                   "1/64 pixel)")
      ->capture_default_str();
  solve
      ->add_option("--render-mode", render_mode,
                   "beams (pyramidal beam tracing) | supersample ((2^D)^2 jittered rays per pixel, "
                   "the reference)")
      ->capture_default_str();
  solve->add_option("--background", background,
                    "R,G,B radiance where no surface is seen (default 0,0,0)");
  solve
      ->add_option("--penumbra-refine", job.render.penumbra_refine,
                   "Beams: extra source-subdivision levels (4x the shadow samples each) where a "
                   "shadow pyramid is partial; 0: the supersample reference's sampling")
      ->check(CLI::Range(0, 3))
      ->capture_default_str();
  std::string render_crop;
  solve->add_option("--render-crop", render_crop,
                    "x,y,w,h: render only these pixels (the rest stays black)");
  solve->add_flag("--wireframe", job.render.wireframe,
                  "Darken the element edges in the rendered image");
  solve->add_option("--scale", job.load.scale, "Multiply input coordinates by this to get metres")
      ->capture_default_str();
  solve->add_option("--up", job.load.up, "Input up axis: x, y, z, -x, -y or -z")
      ->capture_default_str();
  solve->add_option(
      "--emit", emit_rules,
      "PLY/OFF emitter rule (see the README), e.g. 'color=255,255,255:10,10,10'; repeatable");
  solve->add_option("--exposure", job.exposure,
                    "Tone-map exposure for Colors (default: automatic)");
  solve->add_flag("-q,--quiet", job.quiet, "No progress bar");
  solve->add_option("--checkpoint", job.checkpoint_path,
                    "Write the solver state to this file periodically and on SIGINT/SIGTERM");
  CLI::Option* checkpoint_every =
      solve
          ->add_option("--checkpoint-every", job.checkpoint_every,
                       "Seconds between checkpoints (0: after every shot)")
          ->capture_default_str();
  solve->add_option("--resume", job.resume_path,
                    "Continue from this checkpoint (same scene and settings)");
  std::string solve_max_memory;
  solve
      ->add_option("--max-memory", solve_max_memory,
                   "SIZE (e.g. 8G, 512M, bytes): refuse a solve estimated to need more; "
                   "default 80% of the physical memory (or cgroup limit)")
      ->type_name("SIZE");
  // Tests: behave as if SIGINT arrived once this many shots are done.
  solve->add_option("--stop-after-shots", job.stop_after_shots)->group("");

  beamrad::GeneratorOptions gen_options;
  std::string gen_kind, gen_output, gen_rooms = "4x3";
  CLI::App* gen = app.add_subcommand("gen", kGenHelp);
  gen->add_option("kind", gen_kind, "office-floor | cubes | city")->required();
  gen->add_option("-o,--output", gen_output, "Output .obj (the .mtl is written beside it)")
      ->required();
  gen->add_option("--seed", gen_options.seed, "Random seed")->capture_default_str();
  gen->add_option("--rooms", gen_rooms, "office-floor: rooms as NxM")->capture_default_str();
  gen->add_option("--cubes", gen_options.cubes, "cubes: number of cubes")->capture_default_str();
  gen->add_option("--blocks", gen_options.blocks, "city: blocks per side (0: default 13)")
      ->capture_default_str();

  beamrad::BenchOptions bench_options;
  std::string bench_modes = "none,beams", bench_grids = "0", bench_json;
  bool bench_no_raw = false, bench_quiet = false;
  CLI::App* bench = app.add_subcommand("bench", kBenchHelp);
  bench->add_option("scenes", bench_options.scenes, "Scene files; default: the bundled office");
  bench->add_option("--modes", bench_modes, "Comma-separated culling modes")->capture_default_str();
  bench->add_option("--repeat", bench_options.repeat, "Solves per mode (median reported)")
      ->capture_default_str();
  bench
      ->add_option("--grid", bench_grids,
                   "Comma-separated voxel resolutions to sweep (0: automatic)")
      ->capture_default_str();
  bench->add_option("--json", bench_json, "Write the full report as JSON to this file");
  bench
      ->add_option("--tolerance", bench_options.tolerance,
                   "Largest allowed per-vertex relative difference versus none")
      ->capture_default_str();
  bench->add_option("--mesh-size", bench_options.mesh.mesh_size, "Element size in metres")
      ->capture_default_str();
  bench->add_option("--patch-size", bench_options.mesh.patch_size, "Patch size in metres")
      ->capture_default_str();
  bench->add_option("--converge", bench_options.solver.converge, "Convergence target")
      ->capture_default_str();
  bench->add_option("--max-shots", bench_options.solver.max_shots, "Shot limit (0: none)")
      ->capture_default_str();
  bench->add_option("--occluders", bench_options.cull.occluders, "Umbrae per shot for beams")
      ->capture_default_str();
  bench
      ->add_option("--pyramid-max-candidates", bench_options.cull.pyramid_max_candidates,
                   "PYSHA N_max for pyramids and all")
      ->capture_default_str();
  bench
      ->add_option("--pyramid-min-rays", bench_options.cull.pyramid_min_rays,
                   "PYSHA R_min for pyramids and all")
      ->capture_default_str();
  bench->add_option("--threads", bench_options.threads, "Worker threads (0: all cores)")
      ->capture_default_str();
  bench->add_option("--seed", bench_options.solver.seed, "Source-sample seed")
      ->capture_default_str();
  bench->add_option("--scale", bench_options.load.scale, "Input units to metres")
      ->capture_default_str();
  bench->add_option("--up", bench_options.load.up, "Input up axis")->capture_default_str();
  std::string bench_max_memory;
  bench
      ->add_option(
          "--max-memory", bench_max_memory,
          "SIZE (e.g. 8G, 512M): refuse a scene estimated to need more (default 80% of RAM)")
      ->type_name("SIZE");
  bench->add_flag("--no-raw-embree", bench_no_raw,
                  "Skip the raw rtcOccluded1 throughput measurement");
  bench->add_flag("-q,--quiet", bench_quiet, "No progress line");

  beamrad::ViewOptions view_options;
  std::string view_camera, view_size = "800x600";
  CLI::App* view = app.add_subcommand("view", kViewHelp);
  view->add_option("solution", view_options.input, "Solution mesh (.vtp written by beamrad solve)")
      ->required();
  view->add_option("-o,--output", view_options.output, "PNG to write")->required();
  view->add_option("--camera", view_camera,
                   "ex,ey,ez,tx,ty,tz[,ux,uy,uz]: eye, target, up (default: automatic)");
  view->add_option("--array", view_options.array,
                   "Point array to colour by: Colors | illuminance_lux | ...")
      ->capture_default_str();
  view->add_option("--size", view_size, "Image size WxH in pixels")->capture_default_str();

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);  // --help, --version
    // One line, like every other error (CLI11 adds a "Run with --help" line).
    std::fprintf(stderr, "beamrad: usage error: %s (see --help)\n", e.what());
    return 2;
  }

  try {
    if (gen->parsed()) {
      if (!ParseRooms(gen_rooms, &gen_options.rooms_x, &gen_options.rooms_y))
        throw beamrad::UsageError("--rooms must look like 4x3, got '" + gen_rooms + "'");
      beamrad::GenerateScene(gen_kind, gen_options, gen_output);
      std::fprintf(stderr, "beamrad: wrote %s\n", gen_output.c_str());
    }
    if (bench->parsed()) {
      bench_options.modes.clear();
      for (const std::string& m : SplitList(bench_modes))
        bench_options.modes.push_back(beamrad::ParseCullMode(m));
      bench_options.grids.clear();
      for (const std::string& g : SplitList(bench_grids)) {
        size_t used = 0;
        int n = -1;
        try {
          n = std::stoi(g, &used);
        } catch (const std::exception&) {
          used = 0;
        }
        if (used != g.size() || n < 0 || n > 512)
          throw beamrad::UsageError("--grid: '" + g + "' is not a resolution in [0, 512]");
        bench_options.grids.push_back(n);
      }
      if (!bench_max_memory.empty())
        bench_options.max_memory = beamrad::ParseMemorySize(bench_max_memory);
      bench_options.raw_embree = !bench_no_raw;
      bench_options.progress = !bench_quiet;
      const beamrad::BenchResult result = beamrad::RunBench(bench_options);
      std::fputs(beamrad::FormatBenchTable(result.report).c_str(), stdout);
      if (!bench_json.empty()) {
        const std::filesystem::path dir = std::filesystem::path(bench_json).parent_path();
        if (!dir.empty()) std::filesystem::create_directories(dir);
        beamrad::WriteStringAtomically(bench_json, result.report.dump(2) + "\n");
      }
      if (!result.agree) {
        std::fprintf(
            stderr,
            "beamrad: bench: a culling mode disagrees with --cull none beyond --tolerance\n");
        return 1;
      }
    }
    if (view->parsed()) {
      if (!view_camera.empty()) beamrad::ParseCamera(view_camera, &view_options);
      beamrad::ParseImageSize(view_size, &view_options.width, &view_options.height);
      beamrad::RenderView(view_options);
      std::fprintf(stderr, "beamrad: wrote %s\n", view_options.output.c_str());
    }
    if (solve->parsed()) {
      job.cull = beamrad::ParseCullMode(cull);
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
      for (const std::string& rule : emit_rules)
        job.load.emitters.push_back(beamrad::ParseEmitterRule(rule));
      explicit_stats = !job.stats_path.empty();
      if (job.outputs.empty() && !explicit_stats) {
        const std::string scene =
            job.scene_path.empty() ? beamrad::DefaultScenePath() : job.scene_path;
        const std::string stem = std::filesystem::path(scene).stem().string();
        job.outputs = {"out/" + stem + ".vtp", "out/" + stem + ".ply"};
        job.stats_path = "out/" + stem + ".json";
      }
      const nlohmann::json stats = beamrad::RunSolveJob(job);
      if (!job.quiet) {
        std::fprintf(
            stderr, "beamrad: %s: %d elements, %d vertices, %d shots, unshot %.3g%%, %.2f s\n",
            stats["scene"].get<std::string>().c_str(), stats["elements"].get<int>(),
            stats["vertices"].get<int>(), stats["shots"].get<int>(),
            100 * stats["unshot_fraction"].get<double>(), stats["time_total_s"].get<double>());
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
        if (!job.renders.empty())
          std::fprintf(stderr,
                       "beamrad: rendered %s in %.2f s (%s, %.1f%% of the pixels uniform)\n",
                       job.renders.front().c_str(), stats["time_render_s"].get<double>(),
                       stats["render_mode"].get<std::string>().c_str(),
                       100 * stats["pixels_uniform_fraction"].get<double>());
        for (size_t i = 1; i < job.renders.size(); ++i)
          std::fprintf(stderr, "beamrad: wrote %s\n", job.renders[i].c_str());
      }
    }
  } catch (const beamrad::Interrupted& e) {
    std::fprintf(stderr, "beamrad: %s\n", e.what());
    return e.ExitCode();
  } catch (const beamrad::UsageError& e) {
    std::fprintf(stderr, "beamrad: usage error: %s\n", e.what());
    return 2;
  } catch (const beamrad::InputError& e) {
    std::fprintf(stderr, "beamrad: error: %s\n", e.what());
    return 1;
  } catch (const beamrad::ResourceError& e) {  // more than --max-memory
    std::fprintf(stderr, "beamrad: error: %s\n", e.what());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "beamrad: error: %s\n", e.what());
    return 1;
  }
  return 0;
}
