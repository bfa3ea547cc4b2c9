// tests/measure/rooms_test.cpp — rooms found in building models (rooms.h) and the work planes
// laid over them: checked against the generator's own plan of the office floor and against
// hand-built rooms (thin walls, L shapes, no ceiling, names).
#include "measure/rooms.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <string>

#include "../common/cli_util.h"
#include "generators/scene_generators.h"
#include "io/scene_io.h"
#include "util/error.h"

namespace beamrad {
namespace {

using testing::ScratchDir;

Scene GeneratedFloor(const ScratchDir& dir, int nx, int ny, uint64_t seed, OfficeFloorPlan* plan) {
  GeneratorOptions options;
  options.rooms_x = nx;
  options.rooms_y = ny;
  options.seed = seed;
  const std::string path = dir.File("floor" + std::to_string(seed) + ".obj");
  GenerateScene("office-floor", options, path);
  *plan = PlanOfficeFloor(options);
  return LoadScene(path);
}

// The generated office floor: one room per generator room, at its interior, with its name and
// its floor's exact area.
TEST(Rooms, OfficeFloorRoomsAreTheGeneratorsRooms) {
  ScratchDir dir;
  for (const auto& [nx, ny, seed] : {std::tuple{3, 2, 1}, std::tuple{4, 3, 7}}) {
    OfficeFloorPlan plan;
    const Scene scene = GeneratedFloor(dir, nx, ny, uint64_t(seed), &plan);
    const RoomModel rooms = FindRooms(scene, "floor.obj", RoomOptions());
    ASSERT_EQ(rooms.rooms.size(), plan.rooms.size()) << nx << "x" << ny;
    ASSERT_EQ(rooms.levels.size(), 1u);
    EXPECT_NEAR(rooms.levels[0].height, 2.8, 1e-9);
    for (const OfficeRoom& want : plan.rooms) {
      const Vec3 c = 0.5 * (want.interior.lo + want.interior.hi);
      const int r = RoomAt(rooms, 0, c.x, c.y);
      ASSERT_GE(r, 0) << "no room at the centre of room" << want.ix << "_" << want.iy;
      const Room& got = rooms.rooms[size_t(r)];
      EXPECT_EQ(got.name, "room" + std::to_string(want.ix) + "_" + std::to_string(want.iy));
      EXPECT_EQ(got.name_source, "model");
      const Vec3 e = want.interior.Extent();
      EXPECT_NEAR(got.area_m2, e.x * e.y, 1e-9) << got.name;
      // Its cells fill the interior to within the raster cell the walls' slice takes.
      EXPECT_NEAR(got.lo.x, want.interior.lo.x, 0.051) << got.name;
      EXPECT_NEAR(got.hi.x, want.interior.hi.x, 0.051) << got.name;
      EXPECT_NEAR(got.lo.y, want.interior.lo.y, 0.051) << got.name;
      EXPECT_NEAR(got.hi.y, want.interior.hi.y, 0.051) << got.name;
    }
  }
}

// The bundled office: the office and the room behind its doorway, each floor's exact area.
TEST(Rooms, BundledOfficeHasItsTwoRooms) {
  const Scene scene = LoadScene(std::string(BEAMRAD_SOURCE_DIR) + "/scenes/office.obj");
  const RoomModel rooms = FindRooms(scene, "office.obj", RoomOptions());
  ASSERT_EQ(rooms.rooms.size(), 2u);
  EXPECT_NEAR(rooms.rooms[0].area_m2, 4.0 * 3.5, 1e-9);
  EXPECT_NEAR(rooms.rooms[1].area_m2, 3.0 * 3.5, 1e-9);
  EXPECT_EQ(RoomAt(rooms, 0, 2.0, 1.75), 0);    // the office
  EXPECT_EQ(RoomAt(rooms, 0, 5.6, 1.75), 1);    // behind the partition
  EXPECT_EQ(RoomAt(rooms, 0, 4.075, 0.5), -1);  // inside the 0.15 m partition
}

// Work planes on the room floors only: every point 0.8 m above the floor (z = 0), at least
// the border band inside its room's walls, never inside or on a piece of furniture (the
// cabinets are 1.9 m tall, the chair seats at 0.8 m).
TEST(Rooms, WorkPlanePointsLieOnRoomFloorsOnlyAndNeverOnFurniture) {
  ScratchDir dir;
  OfficeFloorPlan plan;
  const Scene scene = GeneratedFloor(dir, 4, 3, 3, &plan);
  const RoomModel rooms = FindRooms(scene, "floor.obj", RoomOptions());
  const double border = 0.5, height = 0.8;
  const std::vector<WorkplaneGrid> grids =
      BuildRoomWorkplaneGrids(scene, rooms, "floor.obj", height, 0, border);
  ASSERT_EQ(grids.size(), plan.rooms.size());
  size_t in_reach_of_furniture = 0, dropped = 0;
  for (const WorkplaneGrid& grid : grids) {
    ASSERT_GE(grid.room, 0);
    dropped += grid.dropped_in_furniture;
    const Room& room = rooms.rooms[size_t(grid.room)];
    const OfficeRoom* owner = nullptr;
    for (const OfficeRoom& r : plan.rooms)
      if (room.name == "room" + std::to_string(r.ix) + "_" + std::to_string(r.iy)) owner = &r;
    ASSERT_NE(owner, nullptr) << room.name;
    EXPECT_GT(grid.points.size(), 20u) << room.name;
    for (const Sensor& s : grid.points) {
      const Vec3& p = s.position;
      EXPECT_NEAR(p.z, height, 1e-12);
      EXPECT_GE(p.x, owner->interior.lo.x + border - 0.06) << room.name;
      EXPECT_LE(p.x, owner->interior.hi.x - border + 0.06) << room.name;
      EXPECT_GE(p.y, owner->interior.lo.y + border - 0.06) << room.name;
      EXPECT_LE(p.y, owner->interior.hi.y - border + 0.06) << room.name;
      for (const OfficeSolid& solid : plan.solids) {
        if (solid.what == "panel") continue;
        const AABB& b = solid.box;
        const bool over = p.x > b.lo.x && p.x < b.hi.x && p.y > b.lo.y && p.y < b.hi.y;
        if (!over) continue;
        ++in_reach_of_furniture;
        EXPECT_FALSE(p.z > b.lo.z && p.z <= b.hi.z + 0.01)
            << "point (" << p.x << ", " << p.y << ", " << p.z << ") in or on a " << solid.what
            << " of " << room.name;
      }
    }
  }
  EXPECT_GT(dropped, 0u) << "no cabinet or chair stood in any grid: the test checks nothing";
  EXPECT_GT(in_reach_of_furniture, 0u) << "no point over a desk: the test checks nothing";
}

// A hand-built storey: rooms given as axis-aligned boxes of floor, ceiling and walls.
struct Builder {
  std::string obj = "mtllib m.mtl\nusemtl white\n";
  int vertices = 0;
  void Quad(const std::string& group, Vec3 a, Vec3 b, Vec3 c, Vec3 d) {
    obj += "g " + group + "\n";
    for (const Vec3& p : {a, b, c, d})
      obj +=
          "v " + std::to_string(p.x) + " " + std::to_string(p.y) + " " + std::to_string(p.z) + "\n";
    obj += "f " + std::to_string(vertices + 1) + " " + std::to_string(vertices + 2) + " " +
           std::to_string(vertices + 3) + " " + std::to_string(vertices + 4) + "\n";
    vertices += 4;
  }
  void Floor(const std::string& name, double x0, double y0, double x1, double y1, double z = 0) {
    Quad(name, {x0, y0, z}, {x1, y0, z}, {x1, y1, z}, {x0, y1, z});
  }
  void Ceiling(double x0, double y0, double x1, double y1, double z) {
    Quad("ceiling", {x0, y0, z}, {x0, y1, z}, {x1, y1, z}, {x1, y0, z});
  }
  // A wall of zero thickness in the plane x = const from y0 to y1, z0 to z1 (facing −x).
  void WallX(double x, double y0, double y1, double z0, double z1) {
    Quad("wall", {x, y0, z0}, {x, y0, z1}, {x, y1, z1}, {x, y1, z0});
  }
  Scene Load(const ScratchDir& dir, const std::string& name, bool two_sided = false) const {
    std::ofstream(dir.File("m.mtl")) << "newmtl white\nKd 0.5 0.5 0.5\n";
    std::ofstream(dir.File(name)) << obj;
    LoadOptions options;
    options.two_sided = two_sided;
    return LoadScene(dir.File(name), options);
  }
};

// A single-polygon wall with a doorway (2.1 m head, ceiling 2.8 m) separates two rooms; the
// same wall stopping at 2.5 m under a 2.8 m ceiling does not: one room. Each room's work plane
// keeps the band along the thin wall too.
TEST(Rooms, ThinWallAboveTheDoorSeparatesLowPartitionDoesNot) {
  ScratchDir dir;
  for (const bool full_height : {true, false}) {
    Builder b;
    b.Floor("Floor kitchen", 0, 0, 3, 4);
    b.Floor("office_floor", 3, 0, 7, 4);
    b.Ceiling(0, 0, 7, 4, 2.8);
    const double top = full_height ? 2.8 : 2.5;
    b.WallX(3, 0, 1.5, 0, top);
    b.WallX(3, 1.5, 2.4, 2.1, top);  // over the doorway
    b.WallX(3, 2.4, 4, 0, top);
    const Scene scene = b.Load(dir, full_height ? "two.obj" : "one.obj");
    const RoomModel rooms = FindRooms(scene, "two.obj", RoomOptions());
    if (!full_height) {
      ASSERT_EQ(rooms.rooms.size(), 1u);
      EXPECT_NEAR(rooms.rooms[0].area_m2, 28, 1e-9);
      EXPECT_EQ(rooms.rooms[0].name, "office");  // its largest floor's name
      continue;
    }
    ASSERT_EQ(rooms.rooms.size(), 2u);
    EXPECT_EQ(rooms.rooms[0].name, "kitchen");
    EXPECT_EQ(rooms.rooms[1].name, "office");
    EXPECT_NEAR(rooms.rooms[0].area_m2, 12, 1e-9);
    EXPECT_NEAR(rooms.rooms[1].area_m2, 16, 1e-9);
    const auto grids = BuildRoomWorkplaneGrids(scene, rooms, "two.obj", 0.8, 0.25, 0.5);
    ASSERT_EQ(grids.size(), 2u);
    for (const Sensor& s : grids[0].points) EXPECT_LE(s.position.x, 3 - 0.5 + 0.05);
    for (const Sensor& s : grids[1].points) EXPECT_GE(s.position.x, 3 + 0.5 - 0.05);
  }
}

// An L-shaped room: one room; the border band follows the inner corner's walls as well, so no
// point lies within the band of the re-entrant walls.
TEST(Rooms, LShapedRoomKeepsTheBandAlongEveryWall) {
  ScratchDir dir;
  Builder b;
  b.Floor("hall", 0, 0, 6, 2);
  b.Floor("hall", 0, 2, 2, 6);
  b.Ceiling(0, 0, 6, 2, 3);
  b.Ceiling(0, 2, 2, 6, 3);
  // The re-entrant walls: y = 2 for x in [2, 6] and x = 2 for y in [2, 6].
  b.Quad("wall", {2, 2, 0}, {2, 2, 3}, {6, 2, 3}, {6, 2, 0});
  b.WallX(2, 2, 6, 0, 3);
  const Scene scene = b.Load(dir, "l.obj");
  const RoomModel rooms = FindRooms(scene, "l.obj", RoomOptions());
  ASSERT_EQ(rooms.rooms.size(), 1u);
  EXPECT_EQ(rooms.rooms[0].name, "hall");
  EXPECT_NEAR(rooms.rooms[0].area_m2, 20, 1e-9);
  const auto grids = BuildRoomWorkplaneGrids(scene, rooms, "l.obj", 0.8, 0.2, 0.5);
  ASSERT_EQ(grids.size(), 1u);
  // The L's outline; every point keeps the band (to the raster cell) from every side of it,
  // the re-entrant walls at (2, 2) included.
  const Vec2 outline[] = {{0, 0}, {6, 0}, {6, 2}, {2, 2}, {2, 6}, {0, 6}};
  size_t near_corner = 0;
  for (const Sensor& s : grids[0].points) {
    const Vec2 p(s.position.x, s.position.y);
    double nearest = 1e300;
    for (size_t k = 0; k < 6; ++k) {
      const Vec2 a = outline[k], b = outline[(k + 1) % 6];
      const double t = std::clamp(glm::dot(p - a, b - a) / glm::dot(b - a, b - a), 0.0, 1.0);
      nearest = std::min(nearest, glm::length(p - (a + t * (b - a))));
    }
    EXPECT_GE(nearest, 0.5 - 0.05) << "(" << p.x << ", " << p.y << ") in the band";
    near_corner += glm::length(p - Vec2(2, 2)) < 1.0;
  }
  EXPECT_GT(near_corner, 0u);
  EXPECT_GT(grids[0].points.size(), 50u);
}

// Two-sided sheets (MGF's default, --two-sided): the ceiling's upper side is no floor, so a
// two-storey model has its two rooms, not a third on the roof; the slab between the storeys is
// the upper room's floor on its upper side.
TEST(Rooms, TopOfATwoSidedRoofIsNoRoom) {
  ScratchDir dir;
  Builder b;
  b.Floor("ground", 0, 0, 5, 4);
  b.Floor("upper", 0, 0, 5, 4, 3.0);  // the slab: the ground room's ceiling from below
  b.Ceiling(0, 0, 5, 4, 6.0);         // the roof
  const Scene scene = b.Load(dir, "storeys.obj", /*two_sided=*/true);
  const RoomModel rooms = FindRooms(scene, "storeys.obj", RoomOptions());
  ASSERT_EQ(rooms.rooms.size(), 2u);
  EXPECT_EQ(rooms.rooms[0].name, "ground");
  EXPECT_EQ(rooms.rooms[1].name, "upper");
  EXPECT_NEAR(rooms.levels[0].height, 3.0, 1e-9);
  EXPECT_NEAR(rooms.levels[1].height, 3.0, 1e-9);
}

// No ceiling at all (an open model): the slice is at 2.3 m and the height reads 0.
TEST(Rooms, OpenModelSlicesAtTheDefaultHeight) {
  ScratchDir dir;
  Builder b;
  b.Floor("terrace", 0, 0, 5, 5);
  const Scene scene = b.Load(dir, "open.obj");
  const RoomModel rooms = FindRooms(scene, "open.obj", RoomOptions());
  ASSERT_EQ(rooms.rooms.size(), 1u);
  EXPECT_EQ(rooms.levels[0].height, 0);
  EXPECT_NEAR(rooms.levels[0].slice_z, kDefaultSliceHeight, 1e-12);
  EXPECT_EQ(rooms.rooms[0].name, "terrace");
}

// Names: --room-name by id or by name; a rename of nothing, or a pattern matching no floor, is
// a usage error; --room-floors selects the calculation surfaces by name.
TEST(Rooms, RenamesAndFloorPatterns) {
  ScratchDir dir;
  Builder b;
  b.Floor("Floor kitchen", 0, 0, 3, 4);
  b.Floor("office_floor", 3, 0, 7, 4);
  b.Floor("desk_top", 4, 1, 5.5, 2, 0.74);
  b.Ceiling(0, 0, 7, 4, 2.8);
  b.WallX(3, 0, 4, 0, 2.8);
  const Scene scene = b.Load(dir, "n.obj");
  RoomOptions options;
  options.renames = {"1=Pantry", "office=Studio"};
  const RoomModel rooms = FindRooms(scene, "n.obj", options);
  ASSERT_EQ(rooms.rooms.size(), 2u);
  EXPECT_EQ(rooms.rooms[0].name, "Pantry");
  EXPECT_EQ(rooms.rooms[1].name, "Studio");
  EXPECT_EQ(rooms.rooms[1].name_source, "user");
  options.renames = {"9=Nowhere"};
  EXPECT_THROW(FindRooms(scene, "n.obj", options), UsageError);
  options.renames = {"no equals sign"};
  EXPECT_THROW(FindRooms(scene, "n.obj", options), UsageError);

  RoomOptions desks;
  desks.floor_patterns = {"desk*"};
  const RoomModel on_desk = FindRooms(scene, "n.obj", desks);
  ASSERT_EQ(on_desk.rooms.size(), 1u);
  EXPECT_NEAR(on_desk.rooms[0].floor_z, 0.74, 1e-9);
  EXPECT_NEAR(on_desk.rooms[0].area_m2, 1.5, 1e-9);
  desks.floor_patterns = {"carpet*,rug"};
  EXPECT_THROW(FindRooms(scene, "n.obj", desks), UsageError);
}

// A room too small for the border band (here a 1.2 × 0.9 m closet; a model read on its side or
// in the wrong unit finds only such slivers): the error names what it found and the up-axis,
// unit and floor options, not only the border (issue 19); a narrower band gets its points.
TEST(Rooms, NoRoomForAPointSaysWhatItFoundAndNamesTheFrameOptions) {
  ScratchDir dir;
  Builder b;
  b.Floor("closet_floor", 0, 0, 1.2, 0.9);
  b.Ceiling(0, 0, 1.2, 0.9, 2.5);
  const Scene scene = b.Load(dir, "closet.obj");
  const RoomModel rooms = FindRooms(scene, "closet.obj", RoomOptions());
  ASSERT_EQ(rooms.rooms.size(), 1u);
  std::string message;
  try {
    BuildRoomWorkplaneGrids(scene, rooms, "closet.obj", 0.8, 0.25, 0.5);
  } catch (const InputError& e) {
    message = e.what();
  }
  ASSERT_FALSE(message.empty()) << "a 0.9 m wide room has no point 0.5 m from its walls";
  EXPECT_NE(message.find("closet.obj"), std::string::npos) << message;
  EXPECT_NE(message.find("found 1 room, the largest 'closet' of 1.08 m²"), std::string::npos)
      << message;
  EXPECT_NE(message.find("--up y"), std::string::npos) << message;
  EXPECT_NE(message.find("--scale"), std::string::npos) << message;
  EXPECT_NE(message.find("--room-floors"), std::string::npos) << message;
  EXPECT_FALSE(BuildRoomWorkplaneGrids(scene, rooms, "closet.obj", 0.8, 0.25, 0.2).empty());
}
}  // namespace
}  // namespace beamrad
