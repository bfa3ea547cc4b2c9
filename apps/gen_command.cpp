// apps/gen_command.cpp — `beamrad gen`: options and the call into the libraries.
#include <cstdio>
#include <string>

#include "commands.h"
#include "generators/scene_generators.h"
#include "util/atomic_file.h"
#include "util/error.h"

namespace beamrad::apps {
namespace {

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

// "4x3" → (4, 3).
bool ParseRooms(const std::string& text, int* x, int* y) {
  char sep = 0, extra = 0;
  return std::sscanf(text.c_str(), "%d%c%d%c", x, &sep, y, &extra) == 3 &&
         (sep == 'x' || sep == 'X');
}

class GenCommand final : public Command {
 public:
  void Add(CLI::App& parent) override {
    CLI::App* gen = app_ = parent.add_subcommand("gen", kGenHelp);
    gen->add_option("kind", gen_kind, "office-floor | cubes | city")->required();
    gen->add_option("-o,--output", gen_output, "Output .obj (the .mtl is written beside it)")
        ->required();
    gen->add_option("--seed", gen_options.seed, "Random seed")->capture_default_str();
    gen->add_option("--rooms", gen_rooms, "office-floor: rooms as NxM")->capture_default_str();
    gen->add_option("--cubes", gen_options.cubes, "cubes: number of cubes")->capture_default_str();
    gen->add_option("--blocks", gen_options.blocks, "city: blocks per side (0: default 13)")
        ->capture_default_str();
  }

  int Run() override {
    if (!ParseRooms(gen_rooms, &gen_options.rooms_x, &gen_options.rooms_y))
      throw beamrad::UsageError("--rooms must look like 4x3, got '" + gen_rooms + "'");
    beamrad::CreateParentDirectories(gen_output);
    beamrad::GenerateScene(gen_kind, gen_options, gen_output);
    std::fprintf(stderr, "beamrad: wrote %s\n", gen_output.c_str());
    return 0;
  }

 private:
  beamrad::GeneratorOptions gen_options;
  std::string gen_kind, gen_output, gen_rooms = "4x3";
};

}  // namespace

std::unique_ptr<Command> MakeGenCommand() {
  return std::make_unique<GenCommand>();
}

}  // namespace beamrad::apps
