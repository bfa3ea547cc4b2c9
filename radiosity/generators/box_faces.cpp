// radiosity/generators/box_faces.cpp — the generators' faces: axis-aligned
// rectangles counter-clockwise seen from their front, the outward faces of a
// box and the inner faces of a box room.
#include <stdexcept>

#include "generators/generator_internal.h"

namespace beamrad::generator_internal {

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

std::vector<Polygon> BoxFaces(const AABB& box, unsigned faces) {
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

}  // namespace beamrad::generator_internal
