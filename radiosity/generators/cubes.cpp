// radiosity/generators/cubes.cpp — the cubes scene (scene_generators.h, "cubes"):
// random axis-aligned cubes in a closed room, a few of them emitting.
#include "generators/generator_internal.h"
#include "util/error.h"

namespace beamrad::generator_internal {

constexpr double kCubeRoomXY = 30.0, kCubeRoomZ = 15.0, kCubeMargin = 0.05;
constexpr double kCubeMin = 0.2, kCubeMax = 1.2, kCubeKe = 40.0;
constexpr int kCubeEmitters = 8;

void WriteCubes(const GeneratorOptions& options, ObjBuilder* obj, std::vector<std::string>* header,
                std::vector<MaterialSpec>* materials) {
  if (options.cubes < 1 || options.cubes > 1'000'000)
    throw UsageError("--cubes " + std::to_string(options.cubes) + ": must lie in 1-1000000");
  Random rng(options.seed);
  const AABB room = Box(Vec3(0.0), Vec3(kCubeRoomXY, kCubeRoomXY, kCubeRoomZ));
  obj->Use("room", "room");
  obj->Faces(RoomFaces(room));
  const int cubes = options.cubes, emitters = std::min(kCubeEmitters, cubes);
  int next_emitter = 0;  // emitter k is cube floor(k · cubes / emitters)
  for (int c = 0; c < cubes; ++c) {
    const double size = Snap(rng.Uniform(kCubeMin, kCubeMax), 0.001);
    Vec3 lo;
    for (int axis = 0; axis < 3; ++axis) {
      const double span = room.hi[axis] - 2 * kCubeMargin - size;
      lo[axis] = Snap(kCubeMargin + span * rng.Uniform(), 0.001);
    }
    const bool emits =
        next_emitter < emitters && c == int(int64_t(next_emitter) * cubes / emitters);
    if (emits) ++next_emitter;
    obj->Use("cube_" + std::to_string(c), emits ? "cube_light" : "cube");
    obj->Faces(BoxFaces(Box(lo, lo + Vec3(size))));
  }
  *header = {"cubes scene written by beamrad gen (seed " + std::to_string(options.seed) + ", " +
                 std::to_string(cubes) + " cubes, " + std::to_string(emitters) + " emitting).",
             "Metres, Z up. Random axis-aligned cubes (edge 0.2-1.2 m) in a closed 30 x 30 x 15 m",
             "room (inner faces): the random-cubes scene of Hasenfratz & Ghazanfarpour 1998.",
             CameraLine(Vec3(1, 1, 7.5), Vec3(15, 15, 7.5))};
  *materials = {{"room", Rgb(0.6)}, {"cube", Rgb(0.5)}, {"cube_light", Rgb(0.8), Rgb(kCubeKe)}};
}

}  // namespace beamrad::generator_internal
