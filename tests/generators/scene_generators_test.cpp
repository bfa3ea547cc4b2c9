// tests/generators/scene_generators_test.cpp — the office-floor, cubes and city
// generators (radiosity/scene_generators.h): each scene is written to a temp
// dir, read back with LoadScene and checked for its counts, its orientation
// (faces point into the air), its construction (sealed room, furniture clear
// of walls and of each other, buildings on their blocks) and determinism.
#include "generators/scene_generators.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "beams/math.h"
#include "io/scene_io.h"
#include "mesh/mesh.h"
#include "scene/scene.h"
#include "util/error.h"

namespace beamrad {
namespace {

std::string TempDir(const std::string& name) {
  const std::string dir = ::testing::TempDir() + "beamrad_generators/" + name + "/";
  std::filesystem::create_directories(dir);
  return dir;
}

std::string Generate(const std::string& kind, const GeneratorOptions& options,
                     const std::string& dir_name, const std::string& file = "scene.obj") {
  const std::string path = TempDir(dir_name) + file;
  GenerateScene(kind, options, path);
  return path;
}

std::string ReadBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  EXPECT_TRUE(in.good()) << path;
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string MtlPath(const std::string& obj) {
  return obj.substr(0, obj.size() - 4) + ".mtl";
}

Vec3 Centroid(const std::vector<Vec3>& polygon) {
  return PolygonCentroidOfVertices(polygon);
}

AABB BoundsOf(const std::vector<Vec3>& points) {
  AABB box;
  for (const Vec3& p : points) box.Extend(p);
  return box;
}

bool IsEmitter(const Scene& scene, const Surface& s) {
  return scene.materials[s.material].IsEmitter();
}

// Möller–Trumbore against a convex polygon's fan; the distance or -1.
double RayHitsPolygon(const Vec3& origin, const Vec3& dir, const std::vector<Vec3>& poly) {
  double best = -1;
  for (size_t i = 1; i + 1 < poly.size(); ++i) {
    const Vec3 e1 = poly[i] - poly[0], e2 = poly[i + 1] - poly[0];
    const Vec3 p = Cross(dir, e2);
    const double det = Dot(e1, p);
    if (std::abs(det) < 1e-14) continue;
    const Vec3 s = origin - poly[0];
    const double u = Dot(s, p) / det;
    const Vec3 q = Cross(s, e1);
    const double v = Dot(dir, q) / det;
    const double t = Dot(e2, q) / det;
    if (u >= 0 && v >= 0 && u + v <= 1 && t > 1e-9 && (best < 0 || t < best)) best = t;
  }
  return best;
}

// --- errors and determinism ---------------------------------------------------------

TEST(Generators, RejectsBadKindOptionsAndPath) {
  const std::string dir = TempDir("errors");
  GeneratorOptions options;
  EXPECT_THROW(GenerateScene("castle", options, dir + "a.obj"), UsageError);
  EXPECT_THROW(GenerateScene("cubes", options, dir + "a.ply"), UsageError);
  EXPECT_THROW(GenerateScene("cubes", options, dir + ".obj"), UsageError);
  GeneratorOptions bad = options;
  bad.rooms_x = 0;
  EXPECT_THROW(GenerateScene("office-floor", bad, dir + "a.obj"), UsageError);
  EXPECT_THROW(PlanOfficeFloor(bad), UsageError);
  bad = options;
  bad.rooms_y = 65;
  EXPECT_THROW(GenerateScene("office-floor", bad, dir + "a.obj"), UsageError);
  bad = options;
  bad.cubes = 0;
  EXPECT_THROW(GenerateScene("cubes", bad, dir + "a.obj"), UsageError);
  bad = options;
  bad.blocks = -1;
  EXPECT_THROW(GenerateScene("city", bad, dir + "a.obj"), UsageError);
  EXPECT_FALSE(std::filesystem::exists(dir + "a.obj"));
  EXPECT_FALSE(std::filesystem::exists(dir + "a.mtl"));
  EXPECT_EQ(GeneratorKinds(), (std::vector<std::string>{"office-floor", "cubes", "city"}));
}

TEST(Generators, SameSeedGivesIdenticalFilesAndOtherSeedsDiffer) {
  for (const std::string& kind : GeneratorKinds()) {
    GeneratorOptions options;
    options.seed = 42;
    const std::string a = Generate(kind, options, "det_a_" + kind, "scene.obj");
    const std::string b = Generate(kind, options, "det_b_" + kind, "scene.obj");
    options.seed = 43;
    const std::string c = Generate(kind, options, "det_c_" + kind, "scene.obj");
    const std::string obj_a = ReadBytes(a);
    EXPECT_GT(obj_a.size(), 1000u) << kind;
    EXPECT_EQ(obj_a, ReadBytes(b)) << kind;
    EXPECT_EQ(ReadBytes(MtlPath(a)), ReadBytes(MtlPath(b))) << kind;
    EXPECT_NE(obj_a, ReadBytes(c)) << kind;
    EXPECT_NE(obj_a.find("\nmtllib scene.mtl\n"), std::string::npos) << kind;
    EXPECT_NE(obj_a.find("\n# camera: "), std::string::npos) << kind;
  }
}

// --- cubes ----------------------------------------------------------------------------

TEST(Generators, CubesAreTheSurveysRandomCubesInAClosedRoom) {
  const Scene scene = LoadScene(Generate("cubes", GeneratorOptions(), "cubes"));
  EXPECT_EQ(scene.warnings, 0);
  ASSERT_EQ(scene.surfaces.size(), 12360u + 6u);
  const AABB room = scene.Bounds();
  EXPECT_EQ(room.lo, Vec3(0.0));
  EXPECT_EQ(room.hi, Vec3(30, 30, 15));
  const Vec3 room_centre = room.Center();

  std::map<std::string, std::vector<const Surface*>> groups;
  for (const Surface& s : scene.surfaces) groups[s.name].push_back(&s);
  ASSERT_EQ(groups["room"].size(), 6u);
  for (const Surface* s : groups["room"]) {
    const AABB b = BoundsOf(s->polygon);
    int on_bounds = 0;
    for (int axis = 0; axis < 3; ++axis)
      on_bounds += b.Extent()[axis] == 0 && (b.lo[axis] == 0 || b.lo[axis] == room.hi[axis]);
    EXPECT_EQ(on_bounds, 1);
    EXPECT_GT(Dot(s->normal, room_centre - Centroid(s->polygon)), 0) << "room faces point in";
    EXPECT_FALSE(IsEmitter(scene, *s));
  }
  EXPECT_EQ(groups.size(), 2060u + 1u);
  int emitting_cubes = 0;
  double total = 0;
  for (const auto& [name, faces] : groups) {
    if (name == "room") continue;
    ASSERT_EQ(faces.size(), 6u) << name;
    AABB cube;
    for (const Surface* s : faces) cube.Extend(BoundsOf(s->polygon));
    const Vec3 e = cube.Extent();
    EXPECT_NEAR(e.x, e.y, 1e-9) << name;
    EXPECT_NEAR(e.x, e.z, 1e-9) << name;
    EXPECT_GE(e.x, 0.2 - 1e-9) << name;
    EXPECT_LE(e.x, 1.2 + 1e-9) << name;
    total += e.x;
    EXPECT_GE(std::min({cube.lo.x, cube.lo.y, cube.lo.z}), 0.05 - 1e-9) << name;
    EXPECT_LE(std::max({cube.hi.x - 30, cube.hi.y - 30, cube.hi.z - 15}), -0.05 + 1e-9) << name;
    const int emitting = int(std::count_if(faces.begin(), faces.end(),
                                           [&](const Surface* s) { return IsEmitter(scene, *s); }));
    EXPECT_TRUE(emitting == 0 || emitting == 6) << name;
    emitting_cubes += emitting == 6;
    for (const Surface* s : faces) {
      EXPECT_NEAR(s->area, e.x * e.x, 1e-9) << name;
      EXPECT_GT(Dot(s->normal, Centroid(s->polygon) - cube.Center()), 0) << name << " faces out";
    }
  }
  EXPECT_EQ(emitting_cubes, 8);
  EXPECT_NEAR(total / 2060, 0.7, 0.03) << "edges uniform in [0.2, 1.2]";

  GeneratorOptions few;
  few.cubes = 3;
  const Scene small = LoadScene(Generate("cubes", few, "cubes_few"));
  EXPECT_EQ(small.surfaces.size(), 3u * 6 + 6);
  int emitters = 0;
  for (const Surface& s : small.surfaces) emitters += IsEmitter(small, s);
  EXPECT_EQ(emitters, 18) << "min(8, cubes) cubes emit";
}

// --- city -----------------------------------------------------------------------------

TEST(Generators, CityHasTheSurveysPolygonCountAndSitsOnItsBlocks) {
  const Scene scene = LoadScene(Generate("city", GeneratorOptions(), "city"));
  EXPECT_EQ(scene.warnings, 0);
  const double count = double(scene.surfaces.size());
  EXPECT_NEAR(count, 9114, 0.01 * 9114);
  EXPECT_EQ(scene.surfaces.size(), 54u * 13 * 13 - 13 + 2);
  const double size = 13 * 40 + 14 * 12;

  std::map<std::string, std::vector<const Surface*>> groups;
  for (const Surface& s : scene.surfaces) groups[s.name].push_back(&s);
  ASSERT_EQ(groups["sky"].size(), 1u);
  const Surface& sky = *groups["sky"][0];
  EXPECT_TRUE(IsEmitter(scene, sky));
  EXPECT_NEAR(sky.normal.z, -1, 1e-12);
  EXPECT_NEAR(sky.area, size * size, 1e-6);
  EXPECT_EQ(BoundsOf(sky.polygon).lo.z, 200);
  EXPECT_EQ(scene.Bounds().hi.z, 200);

  ASSERT_EQ(groups["ground"].size(), 27u * 27);
  double ground_area = 0;
  std::vector<AABB> blocks;
  for (const Surface* s : groups["ground"]) {
    EXPECT_NEAR(s->normal.z, 1, 1e-12);
    EXPECT_EQ(BoundsOf(s->polygon).hi.z, 0);
    EXPECT_FALSE(IsEmitter(scene, *s));
    ground_area += s->area;
    if (scene.materials[s->material].name == "pavement") blocks.push_back(BoundsOf(s->polygon));
  }
  EXPECT_NEAR(ground_area, size * size, 1e-6);
  ASSERT_EQ(blocks.size(), 169u);

  std::vector<AABB> buildings;
  for (const auto& [name, faces] : groups) {
    if (name.rfind("building_", 0) != 0) continue;
    ASSERT_EQ(faces.size(), 5u) << name;
    AABB box;
    for (const Surface* s : faces) box.Extend(BoundsOf(s->polygon));
    EXPECT_EQ(box.lo.z, 0) << name;
    EXPECT_GE(box.hi.z, 6) << name;
    EXPECT_LE(box.hi.z, 66) << name;
    int roofs = 0;
    for (const Surface* s : faces) {
      EXPECT_FALSE(IsEmitter(scene, *s));
      const Vec3 out = Centroid(s->polygon) - box.Center();
      if (s->normal.z > 0.5) {
        ++roofs;
        EXPECT_EQ(BoundsOf(s->polygon).lo.z, box.hi.z) << name;
      } else {
        EXPECT_NEAR(s->normal.z, 0, 1e-12) << name;
        EXPECT_GT(Dot(s->normal, Vec3(out.x, out.y, 0)), 0) << name << " walls face out";
      }
    }
    EXPECT_EQ(roofs, 1) << name;
    const bool on_a_block = std::any_of(blocks.begin(), blocks.end(), [&](const AABB& b) {
      return box.lo.x >= b.lo.x + 1 - 1e-9 && box.hi.x <= b.hi.x - 1 + 1e-9 &&
             box.lo.y >= b.lo.y + 0.5 - 1e-9 && box.hi.y <= b.hi.y - 0.5 + 1e-9;
    });
    EXPECT_TRUE(on_a_block) << name << " stands in a street";
    buildings.push_back(box);
  }
  ASSERT_EQ(buildings.size(), 10u * 169 - 13);
  std::sort(buildings.begin(), buildings.end(),
            [](const AABB& a, const AABB& b) { return a.lo.x < b.lo.x; });
  int overlaps = 0;
  for (size_t i = 0; i < buildings.size(); ++i)
    for (size_t j = i + 1; j < buildings.size() && buildings[j].lo.x < buildings[i].hi.x; ++j)
      overlaps += buildings[i].lo.y < buildings[j].hi.y && buildings[j].lo.y < buildings[i].hi.y;
  EXPECT_EQ(overlaps, 0);

  GeneratorOptions small;
  small.blocks = 2;
  EXPECT_EQ(LoadScene(Generate("city", small, "city_small")).surfaces.size(), 54u * 4 - 2 + 2);
}

// --- office floor ---------------------------------------------------------------------

AABB Box(const Vec3& lo, const Vec3& hi) {
  AABB box;
  box.lo = lo;
  box.hi = hi;
  return box;
}

bool InsideSolid(const OfficeFloorPlan& plan, const Vec3& p) {
  for (const OfficeSolid& s : plan.solids) {
    // Closed box, with a margin: a start point on a solid's edge is not in the air either.
    const AABB box = Box(s.box.lo - Vec3(1e-6), s.box.hi + Vec3(1e-6));
    if (box.Contains(p)) return true;
  }
  return false;
}

// From points on each face's front, along its normal, the first face met must
// be met from its front and at least 5 mm away — except the back of a
// single-sided luminaire 1 cm below the ceiling. Start points whose front is
// inside a solid (the floor under a cabinet) are not in the air and skipped.
void ExpectFacesLookIntoTheAir(const Scene& scene, const OfficeFloorPlan& plan) {
  int rays = 0, failures = 0;
  for (size_t i = 0; i < scene.surfaces.size() && failures < 10; ++i) {
    const Surface& f = scene.surfaces[i];
    const Vec3 n = f.normal;
    const Vec3 c = Centroid(f.polygon);
    std::vector<Vec3> starts = {c};
    for (const Vec3& p : f.polygon) starts.push_back(c + 0.7 * (p - c));
    for (const Vec3& start : starts) {
      if (InsideSolid(plan, start + 1e-4 * n)) continue;
      const Vec3 origin = start + 1e-7 * n;
      double nearest = -1;
      const Surface* hit = nullptr;
      for (size_t j = 0; j < scene.surfaces.size(); ++j) {
        if (j == i) continue;
        const double t = RayHitsPolygon(origin, n, scene.surfaces[j].polygon);
        if (t > 0 && (nearest < 0 || t < nearest)) {
          nearest = t;
          hit = &scene.surfaces[j];
        }
      }
      ++rays;
      if (!hit) {
        ADD_FAILURE() << f.source << " (" << f.name << ") looks out of the building";
        ++failures;
        continue;
      }
      const bool from_front = Dot(hit->normal, n) < 0;
      if (!(from_front || IsEmitter(scene, *hit)) || !(nearest > 0.005)) {
        ADD_FAILURE() << f.source << " (" << f.name << ") meets " << hit->source << " ("
                      << hit->name << ") " << (from_front ? "from the front" : "from behind")
                      << " after " << nearest << " m";
        ++failures;
      }
    }
  }
  EXPECT_GT(rays, int(scene.surfaces.size()));
}

struct AirRegion {
  double area = 0;
  int luminaires = 0;  ///< emitter centroids above the region
};

// Cuts the scene at height z, rasterises the cut segments on a 5 cm grid and
// flood-fills the free cells: the enclosed regions (not reaching the grid's
// border, i.e. not outside the building or inside its wall network) of at
// least `min_area` m², with the number of emitters above each.
std::vector<AirRegion> EnclosedAirRegions(const Scene& scene, double z, double min_area) {
  const double cell = 0.05;
  const AABB bounds = scene.Bounds();
  const Vec3 origin = bounds.lo - Vec3(3 * cell);
  const int nx = int(std::ceil(bounds.Extent().x / cell)) + 6;
  const int ny = int(std::ceil(bounds.Extent().y / cell)) + 6;
  std::vector<int> label(size_t(nx) * ny, 0);  // 0 free, -1 wall, > 0 region
  auto at = [&](double x, double y) {
    const int i = std::clamp(int(std::floor((x - origin.x) / cell)), 0, nx - 1);
    const int j = std::clamp(int(std::floor((y - origin.y) / cell)), 0, ny - 1);
    return size_t(j) * nx + i;
  };
  for (const Surface& s : scene.surfaces) {
    std::vector<Vec3> cut;
    for (size_t k = 0; k < s.polygon.size(); ++k) {
      const Vec3& a = s.polygon[k];
      const Vec3& b = s.polygon[(k + 1) % s.polygon.size()];
      if ((a.z - z) * (b.z - z) < 0) cut.push_back(a + (b - a) * ((z - a.z) / (b.z - a.z)));
    }
    if (cut.size() < 2) continue;
    const int steps = int(std::ceil(Length(cut[1] - cut[0]) / (cell / 4))) + 1;
    for (int k = 0; k <= steps; ++k) {
      const Vec3 p = cut[0] + (cut[1] - cut[0]) * (double(k) / steps);
      label[at(p.x, p.y)] = -1;
    }
  }
  std::vector<AirRegion> regions;
  std::vector<bool> touches_border;
  for (size_t start = 0; start < label.size(); ++start) {
    if (label[start] != 0) continue;
    const int id = int(regions.size()) + 1;
    regions.push_back({});
    touches_border.push_back(false);
    std::vector<size_t> stack = {start};
    label[start] = id;
    while (!stack.empty()) {
      const size_t c = stack.back();
      stack.pop_back();
      regions.back().area += cell * cell;
      const int i = int(c % nx), j = int(c / nx);
      if (i == 0 || j == 0 || i == nx - 1 || j == ny - 1) touches_border.back() = true;
      const int di[4] = {1, -1, 0, 0}, dj[4] = {0, 0, 1, -1};
      for (int d = 0; d < 4; ++d) {
        const int a = i + di[d], b = j + dj[d];
        if (a < 0 || b < 0 || a >= nx || b >= ny) continue;
        const size_t next = size_t(b) * nx + a;
        if (label[next] == 0) {
          label[next] = id;
          stack.push_back(next);
        }
      }
    }
  }
  auto kept = [&](int id) {
    return id > 0 && !touches_border[id - 1] && regions[id - 1].area >= min_area;
  };
  // An emitter is above the region under its centre or, if furniture stands
  // there, under one of its (slightly inset) corners.
  for (const Surface& s : scene.surfaces) {
    if (!IsEmitter(scene, s)) continue;
    const Vec3 c = Centroid(s.polygon);
    std::vector<Vec3> samples = {c};
    for (const Vec3& p : s.polygon) samples.push_back(c + 0.9 * (p - c));
    for (const Vec3& p : samples) {
      const int id = label[at(p.x, p.y)];
      if (kept(id)) {
        ++regions[id - 1].luminaires;
        break;
      }
    }
  }
  std::vector<AirRegion> out;
  for (size_t r = 0; r < regions.size(); ++r)
    if (kept(int(r) + 1)) out.push_back(regions[r]);
  std::sort(out.begin(), out.end(),
            [](const AirRegion& a, const AirRegion& b) { return a.area < b.area; });
  return out;
}

class OfficeFloor : public ::testing::TestWithParam<uint64_t> {};

TEST_P(OfficeFloor, IsWellFormedWithOneSealedLitRoom) {
  GeneratorOptions options;
  options.seed = GetParam();
  const std::string path =
      Generate("office-floor", options, "office_" + std::to_string(GetParam()));
  const Scene scene = LoadScene(path);
  const OfficeFloorPlan plan = PlanOfficeFloor(options);
  EXPECT_EQ(scene.warnings, 0);
  EXPECT_GT(scene.surfaces.size(), 500u);
  EXPECT_LT(scene.surfaces.size(), 700u);
  ASSERT_TRUE(scene.HasEmitters());

  // The plan: 12 rooms, one sealed (the last) but lit, some others unlit, panels somewhere.
  ASSERT_EQ(plan.rooms.size(), 12u);
  int sealed = 0, lit = 0, panels = 0;
  for (const OfficeRoom& r : plan.rooms) {
    sealed += r.sealed;
    lit += r.lit;
    panels += r.panel;
  }
  EXPECT_EQ(sealed, 1);
  EXPECT_TRUE(plan.rooms[plan.sealed_room].sealed);
  EXPECT_TRUE(plan.rooms[plan.sealed_room].lit);
  EXPECT_EQ(lit, 12 - 3) << "(11 + 1) / 4 open rooms unlit";
  EXPECT_EQ(panels, 4);
  EXPECT_EQ(plan.luminaires.size(), size_t(2 * lit));
  int emitters = 0;
  for (const Surface& s : scene.surfaces) {
    if (!IsEmitter(scene, s)) continue;
    ++emitters;
    EXPECT_NEAR(s.normal.z, -1, 1e-12);
    EXPECT_NEAR(s.area, 1.2 * 0.3, 1e-9);
    EXPECT_NEAR(BoundsOf(s.polygon).lo.z, 2.79, 1e-12);
  }
  EXPECT_EQ(emitters, 2 * lit);

  // Direct illuminance mid-room at desk height in the sealed room: the
  // documented 335 lx (Lambert's contour integral, point to polygon; 179 lm/W).
  const AABB& sealed_room = plan.rooms[plan.sealed_room].interior;
  const Vec3 desk(sealed_room.Center().x, sealed_room.Center().y, 0.74);
  double lux = 0;
  for (const Surface& s : scene.surfaces) {
    if (!IsEmitter(scene, s) || !sealed_room.Contains(Centroid(s.polygon))) continue;
    double form_factor = 0;
    for (size_t i = 0; i < s.polygon.size(); ++i) {
      const Vec3 a = s.polygon[i] - desk, b = s.polygon[(i + 1) % s.polygon.size()] - desk;
      const double gamma = std::acos(std::clamp(Dot(a, b) / (Length(a) * Length(b)), -1.0, 1.0));
      form_factor += gamma * Normalize(Cross(a, b)).z;
    }
    lux += 179 * scene.materials[s.material].Exitance().g * std::abs(form_factor) / (2 * M_PI);
  }
  EXPECT_NEAR(lux, 335, 2);
  for (const OfficeDoor& d : plan.doors) {
    EXPECT_NE(d.room_a, plan.sealed_room);
    EXPECT_NE(d.room_b, plan.sealed_room);
    EXPECT_NEAR(d.opening.Extent().z, 2.1, 1e-12);
    EXPECT_NEAR(std::max(d.opening.Extent().x, d.opening.Extent().y), 0.9, 1e-9);
    EXPECT_NEAR(std::min(d.opening.Extent().x, d.opening.Extent().y), 0.15, 1e-9);
  }
  EXPECT_GE(plan.doors.size(), 10u) << "a spanning tree of the 11 open rooms";
  EXPECT_LT(plan.doors.size(), 15u) << "not every one of the 15 open pairs";

  // Faces per group: closed desk tops on four legs, blocks open at the bottom
  // only, six-faced panels, walls split in three around each door.
  std::map<std::string, int> faces_in;
  for (const Surface& s : scene.surfaces) ++faces_in[s.name];
  std::map<int, int> doors_of;
  for (const OfficeDoor& d : plan.doors) {
    ++doors_of[d.room_a];
    ++doors_of[d.room_b];
  }
  int desks = 0, door_groups = 0;
  for (const auto& [name, count] : faces_in) {
    const std::string part = name.substr(name.rfind('_') + 1);
    if (name.rfind("door", 0) == 0) {
      EXPECT_EQ(count, 4) << name;
      ++door_groups;
      continue;
    }
    const std::map<std::string, int> expected = {
        {"floor", 1},         {"ceiling", 1}, {"luminaire", 2}, {"panel", 6},
        {"desk0", 6 + 4 * 4}, {"cabinet", 5}, {"chair0", 5}};
    if (part == "walls") {
      const int ix = std::stoi(name.substr(4)), iy = std::stoi(name.substr(name.find('_') + 1));
      EXPECT_EQ(count, 4 + 2 * doors_of[iy * 4 + ix]) << name;
    } else {
      ASSERT_TRUE(expected.count(part)) << name;
      EXPECT_EQ(count, expected.at(part)) << name;
    }
    desks += part == "desk0";
  }
  EXPECT_EQ(door_groups, int(plan.doors.size()));
  EXPECT_EQ(desks, 12);

  // Furniture: inside its room, 0.1 m from the walls, pieces 0.15 m apart.
  std::map<int, AABB> pieces;
  std::map<int, int> piece_room;
  for (const OfficeSolid& s : plan.solids) {
    const AABB& in = plan.rooms[s.room].interior;
    EXPECT_GE(s.box.lo.x, in.lo.x + 0.1 - 1e-9);
    EXPECT_GE(s.box.lo.y, in.lo.y + 0.1 - 1e-9);
    EXPECT_LE(s.box.hi.x, in.hi.x - 0.1 + 1e-9);
    EXPECT_LE(s.box.hi.y, in.hi.y - 0.1 + 1e-9);
    EXPECT_GE(s.box.lo.z, 0);
    EXPECT_LT(s.box.hi.z, 2.8);
    pieces[s.piece].Extend(s.box);
    piece_room[s.piece] = s.room;
  }
  EXPECT_GE(pieces.size(), 12u * 3 + 4) << "a desk, a cabinet and a chair per room, 4 panels";
  for (const auto& [p, a] : pieces) {
    for (const auto& [q, b] : pieces) {
      if (q <= p || piece_room[p] != piece_room[q]) continue;
      const bool apart = a.lo.x >= b.hi.x + 0.15 - 1e-9 || b.lo.x >= a.hi.x + 0.15 - 1e-9 ||
                         a.lo.y >= b.hi.y + 0.15 - 1e-9 || b.lo.y >= a.hi.y + 0.15 - 1e-9 ||
                         a.lo.z >= b.hi.z || b.lo.z >= a.hi.z;
      EXPECT_TRUE(apart) << "pieces " << p << " and " << q;
    }
  }

  // Geometry, from the loaded scene alone: at 1.05 m the air splits into
  // exactly two enclosed regions, the sealed room (one room's area, its own
  // two luminaires above it) and all the others together.
  const std::vector<AirRegion> regions = EnclosedAirRegions(scene, 1.05, 4.0);
  ASSERT_EQ(regions.size(), 2u);
  EXPECT_GT(regions[0].area, 11.0);
  EXPECT_LT(regions[0].area, 14.0);
  EXPECT_EQ(regions[0].luminaires, 2);
  EXPECT_GT(regions[1].area, 11 * 11.0);
  EXPECT_LT(regions[1].area, 11 * 14.0 + 2);
  EXPECT_EQ(regions[1].luminaires, 2 * (lit - 1));

  ExpectFacesLookIntoTheAir(scene, plan);
}

INSTANTIATE_TEST_SUITE_P(Seeds, OfficeFloor, ::testing::Values(1, 2, 3));

TEST(Generators, DefaultOfficeFloorMeshesToAboutTwentyThousandElements) {
  const Scene scene = LoadScene(Generate("office-floor", GeneratorOptions(), "office_mesh"));
  const Mesh mesh = BuildMesh(scene, MeshOptions(), RayEpsilon(scene));
  EXPECT_GE(mesh.elements.size(), 15000u);
  EXPECT_LE(mesh.elements.size(), 30000u);
  std::cout << "office-floor: " << scene.surfaces.size() << " surfaces, " << mesh.patches.size()
            << " patches, " << mesh.elements.size() << " elements\n";
}

TEST(Generators, OfficeFloorOfOtherSizes) {
  GeneratorOptions one;
  one.rooms_x = one.rooms_y = 1;
  const OfficeFloorPlan single = PlanOfficeFloor(one);
  ASSERT_EQ(single.rooms.size(), 1u);
  EXPECT_TRUE(single.rooms[0].sealed && single.rooms[0].lit && single.rooms[0].panel);
  EXPECT_TRUE(single.doors.empty());
  const Scene scene = LoadScene(Generate("office-floor", one, "office_1x1"));
  EXPECT_EQ(EnclosedAirRegions(scene, 1.05, 4.0).size(), 1u);

  GeneratorOptions row;  // a corridor of rooms: the sealed one at the end
  row.rooms_x = 1;
  row.rooms_y = 5;
  const OfficeFloorPlan plan = PlanOfficeFloor(row);
  EXPECT_EQ(plan.doors.size(), 3u) << "a chain of 4 open rooms has no loops";
  const Scene corridor = LoadScene(Generate("office-floor", row, "office_1x5"));
  const std::vector<AirRegion> regions = EnclosedAirRegions(corridor, 1.05, 4.0);
  ASSERT_EQ(regions.size(), 2u);
  EXPECT_LT(regions[0].area, 14.0);
  EXPECT_GT(regions[1].area, 4 * 11.0);
  ExpectFacesLookIntoTheAir(corridor, plan);
}

}  // namespace
}  // namespace beamrad
