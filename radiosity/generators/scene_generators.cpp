// radiosity/generators/scene_generators.cpp — office-floor, cubes and city generators
// (documented in scene_generators.h).
#include "generators/scene_generators.h"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <map>
#include <random>
#include <stdexcept>
#include <utility>

#include "util/atomic_file.h"
#include "util/error.h"

namespace beamrad {
namespace {

// --- random numbers: portable mapping of mt19937_64 -------------------------

class Random {
 public:
  explicit Random(uint64_t seed) : engine_(seed) {}
  /// Uniform in [0, 1): the top 53 bits of one draw.
  double Uniform() { return double(engine_() >> 11) * 0x1.0p-53; }
  double Uniform(double lo, double hi) { return lo + (hi - lo) * Uniform(); }
  /// Uniform integer in [0, n), n ≥ 1.
  int Index(int n) { return std::min(n - 1, int(Uniform() * n)); }
  /// Uniform in [lo, hi] on a grid of `step`, counted from lo.
  double Grid(double lo, double hi, double step) {
    const int steps = int(std::floor((hi - lo) / step + 1e-9));
    return lo + step * Index(steps + 1);
  }

 private:
  std::mt19937_64 engine_;
};

/// Round to a multiple of `step` (keeps printed coordinates short and exact).
double Snap(double x, double step) {
  return std::round(x / step) * step;
}

// --- axis-aligned faces ------------------------------------------------------

using Polygon = std::vector<Vec3>;
constexpr int kX = 0, kY = 1, kZ = 2;

/// Rectangle in the plane p[axis] = value. lo/hi bound the two other axes in
/// cyclic order (axis+1, axis+2), so that e[axis+1] × e[axis+2] = e[axis];
/// `sign` (±1) is the direction of the front normal along `axis`. Corners
/// counter-clockwise seen from the front (scenes/make_office.py's rect()).
Polygon Rect(int axis, double value, Vec2 lo, Vec2 hi, int sign) {
  const int b = (axis + 1) % 3, c = (axis + 2) % 3;
  Polygon corners;
  for (const Vec2& uv : {Vec2(lo.x, lo.y), Vec2(hi.x, lo.y), Vec2(hi.x, hi.y), Vec2(lo.x, hi.y)}) {
    Vec3 p(0.0);
    p[axis] = value;
    p[b] = uv.x;
    p[c] = uv.y;
    corners.push_back(p);
  }
  if (sign < 0) std::reverse(corners.begin(), corners.end());
  if (!(NewellNormal(corners)[axis] * sign > 0))
    throw std::logic_error("scene generator: degenerate or flipped rectangle");
  return corners;
}

Polygon WallX(double x, int sign, double y0, double y1, double z0, double z1) {
  return Rect(kX, x, Vec2(y0, z0), Vec2(y1, z1), sign);
}
Polygon WallY(double y, int sign, double x0, double x1, double z0, double z1) {
  return Rect(kY, y, Vec2(z0, x0), Vec2(z1, x1), sign);
}
Polygon PlaneZ(double z, int sign, double x0, double x1, double y0, double y1) {
  return Rect(kZ, z, Vec2(x0, y0), Vec2(x1, y1), sign);
}

enum BoxFace : unsigned {
  kMinusX = 1,
  kPlusX = 2,
  kMinusY = 4,
  kPlusY = 8,
  kMinusZ = 16,
  kPlusZ = 32
};
constexpr unsigned kAllFaces = 63;

/// Outward faces of an axis-aligned box, those in `faces` only.
std::vector<Polygon> BoxFaces(const AABB& box, unsigned faces = kAllFaces) {
  const Vec3& lo = box.lo;
  const Vec3& hi = box.hi;
  std::vector<Polygon> out;
  if (faces & kMinusX) out.push_back(WallX(lo.x, -1, lo.y, hi.y, lo.z, hi.z));
  if (faces & kPlusX) out.push_back(WallX(hi.x, +1, lo.y, hi.y, lo.z, hi.z));
  if (faces & kMinusY) out.push_back(WallY(lo.y, -1, lo.x, hi.x, lo.z, hi.z));
  if (faces & kPlusY) out.push_back(WallY(hi.y, +1, lo.x, hi.x, lo.z, hi.z));
  if (faces & kMinusZ) out.push_back(PlaneZ(lo.z, -1, lo.x, hi.x, lo.y, hi.y));
  if (faces & kPlusZ) out.push_back(PlaneZ(hi.z, +1, lo.x, hi.x, lo.y, hi.y));
  return out;
}

/// Inner faces of a closed box room: floor, ceiling, then the four walls.
std::vector<Polygon> RoomFaces(const AABB& room) {
  const Vec3& lo = room.lo;
  const Vec3& hi = room.hi;
  return {PlaneZ(lo.z, +1, lo.x, hi.x, lo.y, hi.y), PlaneZ(hi.z, -1, lo.x, hi.x, lo.y, hi.y),
          WallX(lo.x, +1, lo.y, hi.y, lo.z, hi.z),  WallX(hi.x, -1, lo.y, hi.y, lo.z, hi.z),
          WallY(lo.y, +1, lo.x, hi.x, lo.z, hi.z),  WallY(hi.y, -1, lo.x, hi.x, lo.z, hi.z)};
}

AABB Box(const Vec3& lo, const Vec3& hi) {
  AABB b;
  b.lo = lo;
  b.hi = hi;
  return b;
}

// --- OBJ / MTL text -----------------------------------------------------------

/// Fixed 6 decimals, trailing zeros dropped, no "-0"; locale-independent.
std::string FormatNumber(double x) {
  char buffer[64];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, x, std::chars_format::fixed, 6);
  std::string s(buffer, result.ptr);
  if (s.find('.') != std::string::npos) {
    while (s.back() == '0') s.pop_back();
    if (s.back() == '.') s.pop_back();
  }
  if (s == "-0") s = "0";
  return s;
}

struct MaterialSpec {
  std::string name;
  Vec3 kd;
  Vec3 ke{0.0};
};

class ObjBuilder {
 public:
  /// Starts a new `g` / `usemtl` block when either changes.
  void Use(const std::string& group, const std::string& material) {
    group_ = group;
    material_ = material;
  }
  void Face(const Polygon& polygon) {
    if (group_ != written_group_ || material_ != written_material_) {
      body_ += "\ng " + group_ + "\nusemtl " + material_ + "\n";
      written_group_ = group_;
      written_material_ = material_;
    }
    body_ += "f";
    for (const Vec3& p : polygon) {
      const std::string key = FormatNumber(p.x) + " " + FormatNumber(p.y) + " " + FormatNumber(p.z);
      auto [it, added] = index_.emplace(key, int(vertices_.size()) + 1);
      if (added) vertices_.push_back(key);
      body_ += " " + std::to_string(it->second);
    }
    body_ += "\n";
    ++faces_;
  }
  void Faces(const std::vector<Polygon>& polygons) {
    for (const Polygon& p : polygons) Face(p);
  }
  int face_count() const { return faces_; }

  /// The whole OBJ: `header` comment lines (without "# "), counts, mtllib, vertices, faces.
  std::string Text(const std::vector<std::string>& header, const std::string& mtl_name) const {
    std::string out;
    for (const std::string& line : header) out += "# " + line + "\n";
    out += "# " + std::to_string(vertices_.size()) + " vertices, " + std::to_string(faces_) +
           " faces.\n\nmtllib " + mtl_name + "\n\n";
    for (const std::string& v : vertices_) out += "v " + v + "\n";
    return out + body_;
  }

 private:
  std::string group_, material_, written_group_, written_material_;
  std::map<std::string, int> index_;
  std::vector<std::string> vertices_;
  std::string body_;
  int faces_ = 0;
};

std::string MtlText(const std::string& title, const std::vector<MaterialSpec>& materials) {
  std::string out = "# " + title +
                    "\n# Kd: diffuse reflectance (linear RGB). Ke: emitted radiance, "
                    "W sr^-1 m^-2 per channel.\n\n";
  for (const MaterialSpec& m : materials) {
    out += "newmtl " + m.name + "\n";
    out += "Kd " + FormatNumber(m.kd.x) + " " + FormatNumber(m.kd.y) + " " + FormatNumber(m.kd.z) +
           "\n";
    if (m.ke.x > 0 || m.ke.y > 0 || m.ke.z > 0)
      out += "Ke " + FormatNumber(m.ke.x) + " " + FormatNumber(m.ke.y) + " " +
             FormatNumber(m.ke.z) + "\n";
    out += "\n";
  }
  return out;
}

std::string CameraLine(const Vec3& eye, const Vec3& target) {
  std::string s = "camera: ";
  const double values[6] = {eye.x, eye.y, eye.z, target.x, target.y, target.z};
  for (int i = 0; i < 6; ++i) s += (i ? "," : "") + FormatNumber(values[i]);
  return s;
}

std::string Base(const std::string& path) {
  const size_t slash = path.rfind('/');
  return slash == std::string::npos ? path : path.substr(slash + 1);
}

// --- office-floor ---------------------------------------------------------------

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

}  // namespace

OfficeFloorPlan PlanOfficeFloor(const GeneratorOptions& options) {
  ValidateOfficeOptions(options);
  const int nx = options.rooms_x, ny = options.rooms_y, n = nx * ny;
  Random rng(options.seed);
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
  plan.sealed_room = n - 1;
  plan.rooms[plan.sealed_room].sealed = true;

  // Doors: a random spanning tree of the open rooms (Kruskal over shuffled
  // neighbour pairs), then about a quarter of the unused pairs as loops.
  std::vector<Neighbours> pairs;
  for (int iy = 0; iy < ny; ++iy) {
    for (int ix = 0; ix < nx; ++ix) {
      const int a = iy * nx + ix;
      if (a == plan.sealed_room) continue;
      if (ix + 1 < nx && a + 1 != plan.sealed_room) pairs.push_back({a, a + 1, true});
      if (iy + 1 < ny && a + nx != plan.sealed_room) pairs.push_back({a, a + nx, false});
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
  for (const Neighbours& p : door_pairs) {
    const AABB& ra = plan.rooms[p.a].interior;
    OfficeDoor door;
    door.room_a = p.a;
    door.room_b = p.b;
    if (p.in_x) {
      const double d0 =
          rng.Grid(ra.lo.y + kDoorFromCorner, ra.hi.y - kDoorFromCorner - kDoorWidth, 0.01);
      door.opening =
          Box(Vec3(ra.hi.x, Snap(d0, 0.01), 0),
              Vec3(plan.rooms[p.b].interior.lo.x, Snap(d0 + kDoorWidth, 0.01), kDoorHeight));
    } else {
      const double d0 =
          rng.Grid(ra.lo.x + kDoorFromCorner, ra.hi.x - kDoorFromCorner - kDoorWidth, 0.01);
      door.opening =
          Box(Vec3(Snap(d0, 0.01), ra.hi.y, 0),
              Vec3(Snap(d0 + kDoorWidth, 0.01), plan.rooms[p.b].interior.lo.y, kDoorHeight));
    }
    plan.doors.push_back(door);
  }

  // Unlit rooms: (m+1)/4 of the m open rooms; acoustic panels in max(1, n/3) rooms.
  std::vector<int> open;
  for (int i = 0; i < n; ++i)
    if (i != plan.sealed_room) open.push_back(i);
  for (size_t i = open.size(); i > 1; --i) std::swap(open[i - 1], open[rng.Index(int(i))]);
  const size_t unlit = (open.size() + 1) / 4;
  for (OfficeRoom& room : plan.rooms) room.lit = true;
  for (size_t i = 0; i < unlit; ++i) plan.rooms[open[i]].lit = false;
  std::vector<int> all(n);
  for (int i = 0; i < n; ++i) all[i] = i;
  for (size_t i = all.size(); i > 1; --i) std::swap(all[i - 1], all[rng.Index(int(i))]);
  for (int i = 0; i < std::max(1, n / 3); ++i) plan.rooms[all[i]].panel = true;

  int piece = 0;
  for (int r = 0; r < n; ++r) {
    OfficeRoom& room = plan.rooms[r];
    const AABB& in = room.interior;
    const double cx = Snap(0.5 * (in.lo.x + in.hi.x), 0.01);
    if (room.lit) {
      for (double f : {0.25, 0.75}) {
        const double cy = Snap(in.lo.y + f * kRoomY, 0.01);
        const double z = kHeight - kLumDrop;
        plan.luminaires.push_back(
            Box(Vec3(Snap(cx - kLumLength / 2, 0.01), Snap(cy - kLumWidth / 2, 0.01), z),
                Vec3(Snap(cx + kLumLength / 2, 0.01), Snap(cy + kLumWidth / 2, 0.01), z)));
      }
    }
    if (room.panel) {
      const double cy = Snap(in.lo.y + 0.5 * kRoomY, 0.01);
      plan.solids.push_back({Box(Vec3(Snap(cx - kPanelX / 2, 0.01), Snap(cy - kPanelY / 2, 0.01),
                                      kHeight - kPanelDrop - kPanelThick),
                                 Vec3(Snap(cx + kPanelX / 2, 0.01), Snap(cy + kPanelY / 2, 0.01),
                                      kHeight - kPanelDrop)),
                             r, piece++, "panel"});
    }

    // Keep the doorways clear: the opening widened by 0.2 m, 1 m into the room.
    std::vector<AABB> zones;
    for (const OfficeDoor& door : plan.doors) {
      if (door.room_a != r && door.room_b != r) continue;
      AABB zone = Inflate2D(door.opening, 0.2);
      const bool in_x = door.opening.Extent().x < door.opening.Extent().y;
      (in_x ? zone.lo.x : zone.lo.y) -= kDoorZoneDepth;
      (in_x ? zone.hi.x : zone.hi.y) += kDoorZoneDepth;
      zones.push_back(zone);
    }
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
        plan.solids.push_back(
            {Box(Vec3(f.lo.x, f.lo.y, kDeskTop - kDeskThick), Vec3(f.hi.x, f.hi.y, kDeskTop)), r,
             piece, what});
        for (int sx = 0; sx < 2; ++sx) {
          for (int sy = 0; sy < 2; ++sy) {
            const double x0 = sx ? f.hi.x - kLegInset - kLeg : f.lo.x + kLegInset;
            const double y0 = sy ? f.hi.y - kLegInset - kLeg : f.lo.y + kLegInset;
            plan.solids.push_back(
                {Box(Vec3(Snap(x0, 0.01), Snap(y0, 0.01), 0),
                     Vec3(Snap(x0 + kLeg, 0.01), Snap(y0 + kLeg, 0.01), kDeskTop - kDeskThick)),
                 r, piece, what});
          }
        }
      } else {
        const double h = what == "chair" ? kChairHeight : kCabinetHeight;
        plan.solids.push_back({Box(f.lo, Vec3(f.hi.x, f.hi.y, h)), r, piece, what});
      }
      ++piece;
    }
  }
  return plan;
}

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
  *materials = {{"walls", Vec3(0.6)},
                {"floor", Vec3(0.2)},
                {"ceiling", Vec3(0.7)},
                {"desk", Vec3(0.55, 0.38, 0.22)},
                {"chair", Vec3(0.15, 0.2, 0.35)},
                {"cabinet", Vec3(0.5)},
                {"acoustic_panel", Vec3(0.8)},
                {"luminaire", Vec3(0.8), Vec3(kLumKe)}};
}

// --- cubes ------------------------------------------------------------------------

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
  *materials = {{"room", Vec3(0.6)}, {"cube", Vec3(0.5)}, {"cube_light", Vec3(0.8), Vec3(kCubeKe)}};
}

// --- city -------------------------------------------------------------------------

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
  *materials = {{"street", Vec3(0.1)},
                {"pavement", Vec3(0.3)},
                {"facade_a", Vec3(0.45, 0.42, 0.38)},
                {"facade_b", Vec3(0.35, 0.35, 0.37)},
                {"facade_c", Vec3(0.55, 0.5, 0.44)},
                {"roof", Vec3(0.2)},
                {"sky", Vec3(0.0), Vec3(kSkyKe)}};
}

}  // namespace

std::vector<std::string> GeneratorKinds() {
  return {"office-floor", "cubes", "city"};
}

void GenerateScene(const std::string& kind, const GeneratorOptions& options,
                   const std::string& obj_path) {
  const std::string base = Base(obj_path);
  if (base.size() <= 4 ||
      !(base.substr(base.size() - 4) == ".obj" || base.substr(base.size() - 4) == ".OBJ"))
    throw UsageError("gen: output '" + obj_path + "' must be a .obj file");
  ObjBuilder obj;
  std::vector<std::string> header;
  std::vector<MaterialSpec> materials;
  if (kind == "office-floor") {
    WriteOfficeFloor(options, &obj, &header, &materials);
  } else if (kind == "cubes") {
    WriteCubes(options, &obj, &header, &materials);
  } else if (kind == "city") {
    WriteCity(options, &obj, &header, &materials);
  } else {
    throw UsageError("gen: unknown scene kind '" + kind +
                     "' (expected office-floor, cubes or city)");
  }
  const std::string stem = obj_path.substr(0, obj_path.size() - 4);
  const std::string mtl_name = base.substr(0, base.size() - 4) + ".mtl";
  // The MTL first: an OBJ never names an MTL that is not there.
  WriteStringAtomically(
      stem + ".mtl",
      MtlText(mtl_name + " - written by beamrad gen " + kind + " (do not edit).", materials));
  WriteStringAtomically(obj_path, obj.Text(header, mtl_name));
}

}  // namespace beamrad
