// radiosity/generators/office_floor.cpp — the office-floor scene
// (scene_generators.h, "office-floor"): PlanOfficeFloor draws the rooms, doors,
// lights, panels and furniture; WriteOfficeFloor turns the plan into faces.
#include <utility>

#include "generators/generator_internal.h"
#include "util/error.h"

namespace beamrad {
namespace generator_internal {
namespace {

constexpr double kRoomX = 4.0, kRoomY = 3.5, kHeight = 2.8, kWall = 0.15;
constexpr double kDoorWidth = 0.9, kDoorHeight = 2.1, kDoorFromCorner = 0.3;
constexpr double kLumLength = 1.2, kLumWidth = 0.3, kLumDrop = 0.01, kLumKe = 16.0;
constexpr double kPanelX = 2.4, kPanelY = 0.9, kPanelThick = 0.03, kPanelDrop = 0.27;
constexpr double kDeskX = 1.4, kDeskY = 0.7, kDeskTop = 0.74, kDeskThick = 0.03;
constexpr double kLeg = 0.05, kLegInset = 0.03;
constexpr double kChairSide = 0.5, kChairHeight = 0.8;
constexpr double kCabinetX = 1.0, kCabinetY = 0.45, kCabinetHeight = 1.9;
constexpr double kWallClearance = 0.1, kPieceClearance = 0.15, kDoorZoneDepth = 1.0;
constexpr int kPlacementTries = 200;

struct Neighbours {
  int a, b;   // room indices, a < b
  bool in_x;  // b is a's +x neighbour (else its +y neighbour)
};

bool Overlap2D(const AABB& a, const AABB& b) {
  return a.lo.x < b.hi.x && b.lo.x < a.hi.x && a.lo.y < b.hi.y && b.lo.y < a.hi.y;
}

AABB Inflate2D(const AABB& box, double d) {
  return Box(box.lo - Vec3(d, d, 0), box.hi + Vec3(d, d, 0));
}

void ValidateOfficeOptions(const GeneratorOptions& o) {
  if (o.rooms_x < 1 || o.rooms_x > 64 || o.rooms_y < 1 || o.rooms_y > 64)
    throw UsageError("--rooms " + std::to_string(o.rooms_x) + "x" + std::to_string(o.rooms_y) +
                     ": each count must lie in 1-64");
}

// Places one piece's footprint (size sx × sy, maybe turned) in `room`, clear of
// `taken` and `zones`; returns false when no place is found.
bool PlaceFootprint(Random& rng, const AABB& room, double sx, double sy,
                    const std::vector<AABB>& taken, const std::vector<AABB>& zones, AABB* out) {
  for (int attempt = 0; attempt < kPlacementTries; ++attempt) {
    const bool turned = rng.Uniform() < 0.5;
    const double w = turned ? sy : sx, d = turned ? sx : sy;
    const double x_hi = room.hi.x - kWallClearance - w, y_hi = room.hi.y - kWallClearance - d;
    const double x = rng.Grid(room.lo.x + kWallClearance, x_hi, 0.01);
    const double y = rng.Grid(room.lo.y + kWallClearance, y_hi, 0.01);
    const AABB footprint =
        Box(Vec3(Snap(x, 0.01), Snap(y, 0.01), 0), Vec3(Snap(x + w, 0.01), Snap(y + d, 0.01), 0));
    bool free = true;
    for (const AABB& t : taken) free = free && !Overlap2D(Inflate2D(t, kPieceClearance), footprint);
    for (const AABB& z : zones) free = free && !Overlap2D(z, footprint);
    if (free) {
      *out = footprint;
      return true;
    }
  }
  return false;
}

/// The rooms of the grid, row by row, the last one sealed (no draws).
OfficeFloorPlan PlanRooms(int nx, int ny) {
  OfficeFloorPlan plan;
  for (int iy = 0; iy < ny; ++iy) {
    for (int ix = 0; ix < nx; ++ix) {
      OfficeRoom room;
      room.ix = ix;
      room.iy = iy;
      const Vec3 lo(Snap(ix * (kRoomX + kWall), 0.01), Snap(iy * (kRoomY + kWall), 0.01), 0.0);
      room.interior = Box(lo, Vec3(Snap(lo.x + kRoomX, 0.01), Snap(lo.y + kRoomY, 0.01), kHeight));
      plan.rooms.push_back(room);
    }
  }
  plan.sealed_room = nx * ny - 1;
  plan.rooms[plan.sealed_room].sealed = true;
  return plan;
}

/// The neighbour pairs that get a door: a random spanning tree of the open
/// rooms (Kruskal over shuffled neighbour pairs), then about a quarter of the
/// unused pairs as loops; sorted by room.
std::vector<Neighbours> DoorPairs(int nx, int ny, int sealed_room, Random& rng) {
  const int n = nx * ny;
  std::vector<Neighbours> pairs;
  for (int iy = 0; iy < ny; ++iy) {
    for (int ix = 0; ix < nx; ++ix) {
      const int a = iy * nx + ix;
      if (a == sealed_room) continue;
      if (ix + 1 < nx && a + 1 != sealed_room) pairs.push_back({a, a + 1, true});
      if (iy + 1 < ny && a + nx != sealed_room) pairs.push_back({a, a + nx, false});
    }
  }
  for (size_t i = pairs.size(); i > 1; --i) std::swap(pairs[i - 1], pairs[rng.Index(int(i))]);
  std::vector<int> parent(n);
  for (int i = 0; i < n; ++i) parent[i] = i;
  auto root = [&](int i) {
    while (parent[i] != i) i = parent[i] = parent[parent[i]];
    return i;
  };
  std::vector<Neighbours> door_pairs, spare;
  for (const Neighbours& p : pairs) {
    const int ra = root(p.a), rb = root(p.b);
    if (ra != rb) {
      parent[ra] = rb;
      door_pairs.push_back(p);
    } else {
      spare.push_back(p);
    }
  }
  for (const Neighbours& p : spare)
    if (rng.Uniform() < 0.25) door_pairs.push_back(p);
  std::sort(door_pairs.begin(), door_pairs.end(), [](const Neighbours& l, const Neighbours& r) {
    return std::make_pair(l.a, l.b) < std::make_pair(r.a, r.b);
  });
  return door_pairs;
}

/// A door for each pair, at a random place along the wall between the two rooms.
void PlanDoors(const std::vector<Neighbours>& door_pairs, Random& rng, OfficeFloorPlan* plan) {
  for (const Neighbours& p : door_pairs) {
    const AABB& ra = plan->rooms[p.a].interior;
    OfficeDoor door;
    door.room_a = p.a;
    door.room_b = p.b;
    if (p.in_x) {
      const double d0 =
          rng.Grid(ra.lo.y + kDoorFromCorner, ra.hi.y - kDoorFromCorner - kDoorWidth, 0.01);
      door.opening =
          Box(Vec3(ra.hi.x, Snap(d0, 0.01), 0),
              Vec3(plan->rooms[p.b].interior.lo.x, Snap(d0 + kDoorWidth, 0.01), kDoorHeight));
    } else {
      const double d0 =
          rng.Grid(ra.lo.x + kDoorFromCorner, ra.hi.x - kDoorFromCorner - kDoorWidth, 0.01);
      door.opening =
          Box(Vec3(Snap(d0, 0.01), ra.hi.y, 0),
              Vec3(Snap(d0 + kDoorWidth, 0.01), plan->rooms[p.b].interior.lo.y, kDoorHeight));
    }
    plan->doors.push_back(door);
  }
}

/// Unlit rooms: (m+1)/4 of the m open rooms; acoustic panels in max(1, n/3) rooms.
void ChooseUnlitAndPanelRooms(Random& rng, OfficeFloorPlan* plan) {
  const int n = int(plan->rooms.size());
  std::vector<int> open;
  for (int i = 0; i < n; ++i)
    if (i != plan->sealed_room) open.push_back(i);
  for (size_t i = open.size(); i > 1; --i) std::swap(open[i - 1], open[rng.Index(int(i))]);
  const size_t unlit = (open.size() + 1) / 4;
  for (OfficeRoom& room : plan->rooms) room.lit = true;
  for (size_t i = 0; i < unlit; ++i) plan->rooms[open[i]].lit = false;
  std::vector<int> all(n);
  for (int i = 0; i < n; ++i) all[i] = i;
  for (size_t i = all.size(); i > 1; --i) std::swap(all[i - 1], all[rng.Index(int(i))]);
  for (int i = 0; i < std::max(1, n / 3); ++i) plan->rooms[all[i]].panel = true;
}

/// Room r's two ceiling luminaires (if lit) and its acoustic panel (if any).
void PlanCeiling(int r, OfficeFloorPlan* plan, int* piece) {
  const OfficeRoom& room = plan->rooms[r];
  const AABB& in = room.interior;
  const double cx = Snap(0.5 * (in.lo.x + in.hi.x), 0.01);
  if (room.lit) {
    for (double f : {0.25, 0.75}) {
      const double cy = Snap(in.lo.y + f * kRoomY, 0.01);
      const double z = kHeight - kLumDrop;
      plan->luminaires.push_back(
          Box(Vec3(Snap(cx - kLumLength / 2, 0.01), Snap(cy - kLumWidth / 2, 0.01), z),
              Vec3(Snap(cx + kLumLength / 2, 0.01), Snap(cy + kLumWidth / 2, 0.01), z)));
    }
  }
  if (room.panel) {
    const double cy = Snap(in.lo.y + 0.5 * kRoomY, 0.01);
    plan->solids.push_back({Box(Vec3(Snap(cx - kPanelX / 2, 0.01), Snap(cy - kPanelY / 2, 0.01),
                                     kHeight - kPanelDrop - kPanelThick),
                                Vec3(Snap(cx + kPanelX / 2, 0.01), Snap(cy + kPanelY / 2, 0.01),
                                     kHeight - kPanelDrop)),
                            r, (*piece)++, "panel"});
  }
}

/// Keep the doorways of room r clear: each opening widened by 0.2 m, 1 m into the room.
std::vector<AABB> DoorZones(const OfficeFloorPlan& plan, int r) {
  std::vector<AABB> zones;
  for (const OfficeDoor& door : plan.doors) {
    if (door.room_a != r && door.room_b != r) continue;
    AABB zone = Inflate2D(door.opening, 0.2);
    const bool in_x = door.opening.Extent().x < door.opening.Extent().y;
    (in_x ? zone.lo.x : zone.lo.y) -= kDoorZoneDepth;
    (in_x ? zone.hi.x : zone.hi.y) += kDoorZoneDepth;
    zones.push_back(zone);
  }
  return zones;
}

/// Room r's desk (top and four legs), cabinet and chair, placed in that order.
void PlanFurniture(int r, Random& rng, OfficeFloorPlan* plan, int* piece) {
  const AABB& in = plan->rooms[r].interior;
  const std::vector<AABB> zones = DoorZones(*plan, r);
  std::vector<AABB> taken;
  struct Kind {
    const char* what;
    double sx, sy;
  };
  const Kind kinds[] = {{"desk", kDeskX, kDeskY},
                        {"cabinet", kCabinetX, kCabinetY},
                        {"chair", kChairSide, kChairSide}};
  for (const Kind& kind : kinds) {
    AABB f;
    if (!PlaceFootprint(rng, in, kind.sx, kind.sy, taken, zones, &f)) continue;
    taken.push_back(f);
    const std::string what = kind.what;
    if (what == "desk") {
      plan->solids.push_back(
          {Box(Vec3(f.lo.x, f.lo.y, kDeskTop - kDeskThick), Vec3(f.hi.x, f.hi.y, kDeskTop)), r,
           *piece, what});
      for (int sx = 0; sx < 2; ++sx) {
        for (int sy = 0; sy < 2; ++sy) {
          const double x0 = sx ? f.hi.x - kLegInset - kLeg : f.lo.x + kLegInset;
          const double y0 = sy ? f.hi.y - kLegInset - kLeg : f.lo.y + kLegInset;
          plan->solids.push_back(
              {Box(Vec3(Snap(x0, 0.01), Snap(y0, 0.01), 0),
                   Vec3(Snap(x0 + kLeg, 0.01), Snap(y0 + kLeg, 0.01), kDeskTop - kDeskThick)),
               r, *piece, what});
        }
      }
    } else {
      const double h = what == "chair" ? kChairHeight : kCabinetHeight;
      plan->solids.push_back({Box(f.lo, Vec3(f.hi.x, f.hi.y, h)), r, *piece, what});
    }
    ++*piece;
  }
}

}  // namespace
}  // namespace generator_internal

// The steps draw from one random sequence in a fixed order (door pairs, door
// positions, unlit and panel rooms, then room by room its furniture), which
// fixes every generated file: keep the order when changing a step.
OfficeFloorPlan PlanOfficeFloor(const GeneratorOptions& options) {
  using namespace generator_internal;
  ValidateOfficeOptions(options);
  const int nx = options.rooms_x, ny = options.rooms_y;
  Random rng(options.seed);
  OfficeFloorPlan plan = PlanRooms(nx, ny);
  PlanDoors(DoorPairs(nx, ny, plan.sealed_room, rng), rng, &plan);
  ChooseUnlitAndPanelRooms(rng, &plan);
  int piece = 0;
  for (int r = 0; r < int(plan.rooms.size()); ++r) {
    PlanCeiling(r, &plan, &piece);
    PlanFurniture(r, rng, &plan, &piece);
  }
  return plan;
}

namespace generator_internal {
namespace {

// Writes the inner faces of room `r`: walls split around its doors.
void OfficeRoomShell(const OfficeFloorPlan& plan, int r, const std::string& prefix,
                     ObjBuilder* obj) {
  const AABB& in = plan.rooms[r].interior;
  const Vec3& lo = in.lo;
  const Vec3& hi = in.hi;
  obj->Use(prefix + "floor", "floor");
  obj->Face(PlaneZ(0, +1, lo.x, hi.x, lo.y, hi.y));
  obj->Use(prefix + "ceiling", "ceiling");
  obj->Face(PlaneZ(kHeight, -1, lo.x, hi.x, lo.y, hi.y));
  obj->Use(prefix + "walls", "walls");
  // Sides: -x, +x, -y, +y. A side has at most one door (one neighbour).
  for (int side = 0; side < 4; ++side) {
    const bool wall_in_x = side < 2;  // the plane x = const
    const bool at_max = side % 2 == 1;
    const int sign = at_max ? -1 : +1;
    const double plane = wall_in_x ? (at_max ? hi.x : lo.x) : (at_max ? hi.y : lo.y);
    const double a = wall_in_x ? lo.y : lo.x, b = wall_in_x ? hi.y : hi.x;
    const OfficeDoor* door = nullptr;
    for (const OfficeDoor& d : plan.doors) {
      if (d.room_a != r && d.room_b != r) continue;
      const bool door_in_x = d.opening.Extent().x < d.opening.Extent().y;
      const double face = wall_in_x ? (at_max ? d.opening.lo.x : d.opening.hi.x)
                                    : (at_max ? d.opening.lo.y : d.opening.hi.y);
      if (door_in_x == wall_in_x && face == plane) door = &d;
    }
    auto wall = [&](double u0, double u1, double z0) {
      return wall_in_x ? WallX(plane, sign, u0, u1, z0, kHeight)
                       : WallY(plane, sign, u0, u1, z0, kHeight);
    };
    if (!door) {
      obj->Face(wall(a, b, 0));
      continue;
    }
    const double d0 = wall_in_x ? door->opening.lo.y : door->opening.lo.x;
    const double d1 = wall_in_x ? door->opening.hi.y : door->opening.hi.x;
    obj->Face(wall(a, d0, 0));
    obj->Face(wall(d0, d1, kDoorHeight));
    obj->Face(wall(d1, b, 0));
  }
}

// The four reveal faces of a doorway, facing into the opening.
void DoorReveals(const OfficeDoor& door, const std::string& group, ObjBuilder* obj) {
  const Vec3& lo = door.opening.lo;
  const Vec3& hi = door.opening.hi;
  obj->Use(group, "walls");
  if (door.opening.Extent().x < door.opening.Extent().y) {  // through a wall x = const
    obj->Face(WallY(lo.y, +1, lo.x, hi.x, 0, kDoorHeight));
    obj->Face(WallY(hi.y, -1, lo.x, hi.x, 0, kDoorHeight));
  } else {
    obj->Face(WallX(lo.x, +1, lo.y, hi.y, 0, kDoorHeight));
    obj->Face(WallX(hi.x, -1, lo.y, hi.y, 0, kDoorHeight));
  }
  obj->Face(PlaneZ(kDoorHeight, -1, lo.x, hi.x, lo.y, hi.y));
  obj->Use(group, "floor");
  obj->Face(PlaneZ(0, +1, lo.x, hi.x, lo.y, hi.y));
}

}  // namespace

void WriteOfficeFloor(const GeneratorOptions& options, ObjBuilder* obj,
                      std::vector<std::string>* header, std::vector<MaterialSpec>* materials) {
  const OfficeFloorPlan plan = PlanOfficeFloor(options);
  const int n = int(plan.rooms.size());
  auto room_name = [&](int r) {
    return "room" + std::to_string(plan.rooms[r].ix) + "_" + std::to_string(plan.rooms[r].iy);
  };
  size_t next_luminaire = 0;
  for (int r = 0; r < n; ++r) {
    const std::string prefix = room_name(r) + "_";
    OfficeRoomShell(plan, r, prefix, obj);
    int desks = 0, chairs = 0;
    int last_piece = -1;
    std::string group;
    for (const OfficeSolid& s : plan.solids) {
      if (s.room != r) continue;
      if (s.piece != last_piece) {
        last_piece = s.piece;
        if (s.what == "desk")
          group = prefix + "desk" + std::to_string(desks++);
        else if (s.what == "chair")
          group = prefix + "chair" + std::to_string(chairs++);
        else
          group = prefix + s.what;
        obj->Use(group, s.what == "panel" ? "acoustic_panel" : s.what);
        if (s.what == "desk") {
          obj->Faces(BoxFaces(s.box));  // the top; the legs follow
          continue;
        }
      }
      if (s.what == "desk") {
        obj->Faces(BoxFaces(s.box, kMinusX | kPlusX | kMinusY | kPlusY));  // a leg
      } else if (s.what == "panel") {
        obj->Faces(BoxFaces(s.box));
      } else {
        obj->Faces(BoxFaces(s.box, kAllFaces & ~kMinusZ));  // stands on the floor
      }
    }
    if (plan.rooms[r].lit) {
      obj->Use(prefix + "luminaire", "luminaire");
      for (int k = 0; k < 2; ++k) {
        const AABB& l = plan.luminaires[next_luminaire++];
        obj->Face(PlaneZ(l.lo.z, -1, l.lo.x, l.hi.x, l.lo.y, l.hi.y));
      }
    }
  }
  for (size_t d = 0; d < plan.doors.size(); ++d)
    DoorReveals(plan.doors[d], "door" + std::to_string(d), obj);

  std::string unlit;
  for (int r = 0; r < n; ++r)
    if (!plan.rooms[r].lit) unlit += " " + room_name(r);
  int camera_room = 0;
  while (camera_room + 1 < n && !(plan.rooms[camera_room].lit && !plan.rooms[camera_room].sealed))
    ++camera_room;
  const AABB& first = plan.rooms[camera_room].interior;
  *header = {"office-floor scene written by beamrad gen (seed " + std::to_string(options.seed) +
                 ", " + std::to_string(options.rooms_x) + " x " + std::to_string(options.rooms_y) +
                 " rooms).",
             "Metres, Z up. Rooms 4.0 x 3.5 x 2.8 m behind 0.15 m walls with 0.9 x 2.1 m doorways;",
             "faces are counter-clockwise seen from the air. See radiosity/scene_generators.h.",
             "sealed room (no door, own luminaires): " + room_name(plan.sealed_room),
             "rooms without luminaires (lit through doors):" + (unlit.empty() ? " none" : unlit),
             std::to_string(plan.doors.size()) + " doors, " +
                 std::to_string(plan.luminaires.size()) + " luminaires.",
             CameraLine(first.lo + Vec3(0.3, 0.3, 1.65), first.lo + Vec3(3.2, 2.3, 0.95))};
  *materials = {{"walls", Rgb(0.6)},
                {"floor", Rgb(0.2)},
                {"ceiling", Rgb(0.7)},
                {"desk", Rgb(0.55, 0.38, 0.22)},
                {"chair", Rgb(0.15, 0.2, 0.35)},
                {"cabinet", Rgb(0.5)},
                {"acoustic_panel", Rgb(0.8)},
                {"luminaire", Rgb(0.8), Rgb(kLumKe)}};
}

}  // namespace generator_internal
}  // namespace beamrad
