// radiosity/generators/city.cpp — the city scene (scene_generators.h, "city"):
// box buildings on a street grid under an emitting sky rectangle.
#include "generators/generator_internal.h"
#include "util/error.h"

namespace beamrad::generator_internal {

constexpr int kDefaultBlocks = 13;
constexpr double kBlock = 40.0, kStreet = 12.0, kSkyHeight = 200.0, kSkyKe = 20.0;
constexpr int kLotsX = 2, kLotsY = 5;

void WriteCity(const GeneratorOptions& options, ObjBuilder* obj, std::vector<std::string>* header,
               std::vector<MaterialSpec>* materials) {
  if (options.blocks < 0 || options.blocks > 200)
    throw UsageError("--blocks " + std::to_string(options.blocks) +
                     ": must lie in 1-200 (0: the default)");
  const int blocks = options.blocks > 0 ? options.blocks : kDefaultBlocks;
  Random rng(options.seed);
  const double size = blocks * kBlock + (blocks + 1) * kStreet;
  // Cell boundaries along either axis: street, block, street, …, street.
  std::vector<double> lines = {0.0};
  for (int k = 0; k < 2 * blocks + 1; ++k)
    lines.push_back(lines.back() + (k % 2 ? kBlock : kStreet));
  for (int j = 0; j < 2 * blocks + 1; ++j) {
    for (int i = 0; i < 2 * blocks + 1; ++i) {
      obj->Use("ground", i % 2 && j % 2 ? "pavement" : "street");
      obj->Face(PlaneZ(0, +1, lines[i], lines[i + 1], lines[j], lines[j + 1]));
    }
  }
  // One empty lot (a square) per block row.
  std::vector<int> empty_lot(blocks);  // bx · lots + lot, per row by
  const int lots = kLotsX * kLotsY;
  for (int by = 0; by < blocks; ++by) empty_lot[by] = rng.Index(blocks * lots);
  const char* facades[] = {"facade_a", "facade_b", "facade_c"};
  const double centre = size / 2;
  int buildings = 0;
  for (int by = 0; by < blocks; ++by) {
    for (int bx = 0; bx < blocks; ++bx) {
      const double x0 = lines[2 * bx + 1], y0 = lines[2 * by + 1];
      for (int lot = 0; lot < lots; ++lot) {
        if (bx * lots + lot == empty_lot[by]) continue;
        const double lx = x0 + (lot % kLotsX) * (kBlock / kLotsX);
        const double ly = y0 + (lot / kLotsX) * (kBlock / kLotsY);
        const double bx0 = Snap(lx + rng.Uniform(1.0, 4.0), 0.1);
        const double bx1 = Snap(lx + kBlock / kLotsX - rng.Uniform(1.0, 4.0), 0.1);
        const double by0 = Snap(ly + rng.Uniform(0.5, 1.5), 0.1);
        const double by1 = Snap(ly + kBlock / kLotsY - rng.Uniform(0.5, 1.5), 0.1);
        const double dx = (0.5 * (bx0 + bx1) - centre) / centre;
        const double dy = (0.5 * (by0 + by1) - centre) / centre;
        const double central = std::max(0.0, 1.0 - std::sqrt(dx * dx + dy * dy));
        const double height = Snap(rng.Uniform(6.0, 36.0) + 30.0 * central * rng.Uniform(), 0.5);
        const std::string group = "building_" + std::to_string(buildings++);
        const AABB box = Box(Vec3(bx0, by0, 0), Vec3(bx1, by1, height));
        obj->Use(group, facades[rng.Index(3)]);
        obj->Faces(BoxFaces(box, kMinusX | kPlusX | kMinusY | kPlusY));
        obj->Use(group, "roof");
        obj->Faces(BoxFaces(box, kPlusZ));
      }
    }
  }
  obj->Use("sky", "sky");
  obj->Face(PlaneZ(kSkyHeight, -1, 0, size, 0, size));
  *header = {"city scene written by beamrad gen (seed " + std::to_string(options.seed) + ", " +
                 std::to_string(blocks) + " x " + std::to_string(blocks) + " blocks, " +
                 std::to_string(buildings) + " buildings).",
             "Metres, Z up. 40 m blocks, 12 m streets, box buildings; one emitting sky rectangle",
             "200 m up: the virtual city of Hasenfratz & Ghazanfarpour 1998. Mesh it coarsely",
             "(e.g. --patch-size 8 --mesh-size 2).",
             CameraLine(Vec3(-0.1 * size, -0.1 * size, 120), Vec3(centre, centre, 0))};
  *materials = {{"street", Rgb(0.1)},
                {"pavement", Rgb(0.3)},
                {"facade_a", Rgb(0.45, 0.42, 0.38)},
                {"facade_b", Rgb(0.35, 0.35, 0.37)},
                {"facade_c", Rgb(0.55, 0.5, 0.44)},
                {"roof", Rgb(0.2)},
                {"sky", Rgb(0.0), Rgb(kSkyKe)}};
}

}  // namespace beamrad::generator_internal
