// radiosity/generators/generator_internal.h — what the scene generators share:
// the portable random numbers, axis-aligned faces (box_faces.cpp), the OBJ and
// MTL text (obj_text.cpp), and the three generators (office_floor.cpp,
// cubes.cpp, city.cpp) that scene_generators.cpp dispatches to. Not a public
// interface: included only by the files of generators/.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <map>
#include <random>
#include <string>
#include <vector>

#include "beams/math.h"
#include "generators/scene_generators.h"
#include "util/rgb.h"

namespace beamrad::generator_internal {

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
inline double Snap(double x, double step) {
  return std::round(x / step) * step;
}

// --- axis-aligned faces (box_faces.cpp) -------------------------------------------

using Polygon = std::vector<Vec3>;
constexpr int kX = 0, kY = 1, kZ = 2;

/// Rectangle in the plane p[axis] = value. lo/hi bound the two other axes in
/// cyclic order (axis+1, axis+2), so that e[axis+1] × e[axis+2] = e[axis];
/// `sign` (±1) is the direction of the front normal along `axis`. Corners
/// counter-clockwise seen from the front (scenes/make_office.py's rect()).
Polygon Rect(int axis, double value, Vec2 lo, Vec2 hi, int sign);

Polygon WallX(double x, int sign, double y0, double y1, double z0, double z1);
Polygon WallY(double y, int sign, double x0, double x1, double z0, double z1);
Polygon PlaneZ(double z, int sign, double x0, double x1, double y0, double y1);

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
std::vector<Polygon> BoxFaces(const AABB& box, unsigned faces = kAllFaces);

/// Inner faces of a closed box room: floor, ceiling, then the four walls.
std::vector<Polygon> RoomFaces(const AABB& room);

AABB Box(const Vec3& lo, const Vec3& hi);

// --- OBJ / MTL text (obj_text.cpp) -----------------------------------------------

/// Fixed 6 decimals, trailing zeros dropped, no "-0"; locale-independent.
std::string FormatNumber(double x);

struct MaterialSpec {
  std::string name;
  Rgb kd;
  Rgb ke{0.0};
};

class ObjBuilder {
 public:
  /// Starts a new `g` / `usemtl` block when either changes.
  void Use(const std::string& group, const std::string& material) {
    group_ = group;
    material_ = material;
  }
  void Face(const Polygon& polygon);
  void Faces(const std::vector<Polygon>& polygons) {
    for (const Polygon& p : polygons) Face(p);
  }
  int face_count() const { return faces_; }

  /// The whole OBJ: `header` comment lines (without "# "), counts, mtllib, vertices, faces.
  std::string Text(const std::vector<std::string>& header, const std::string& mtl_name) const;

 private:
  std::string group_, material_, written_group_, written_material_;
  std::map<std::string, int> index_;
  std::vector<std::string> vertices_;
  std::string body_;
  int faces_ = 0;
};

/// The MTL file: a `title` comment, then one newmtl block per material.
std::string MtlText(const std::string& title, const std::vector<MaterialSpec>& materials);

/// The `camera: eye,target` header line (scene_generators.h).
std::string CameraLine(const Vec3& eye, const Vec3& target);

// --- the generators: faces into *obj, the OBJ header lines, the materials --------

void WriteOfficeFloor(const GeneratorOptions& options, ObjBuilder* obj,
                      std::vector<std::string>* header, std::vector<MaterialSpec>* materials);
void WriteCubes(const GeneratorOptions& options, ObjBuilder* obj, std::vector<std::string>* header,
                std::vector<MaterialSpec>* materials);
void WriteCity(const GeneratorOptions& options, ObjBuilder* obj, std::vector<std::string>* header,
               std::vector<MaterialSpec>* materials);

}  // namespace beamrad::generator_internal
