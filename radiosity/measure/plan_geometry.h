// radiosity/measure/plan_geometry.h — surfaces seen from above: the plan-view tests shared by
// the floor rule (workplane.cpp) and the room finder (rooms.cpp).
#pragma once

#include <string>
#include <vector>

#include "beams/math.h"
#include "scene/scene.h"

namespace beamrad {

/// |normal·z| above this: a horizontal surface (floors, ceilings, desk tops).
constexpr double kHorizontalNormalZ = 0.99;

/// 2D cross product of (b − a) × (c − a).
inline double Orient2(double ax, double ay, double bx, double by, double cx, double cy) {
  return (bx - ax) * (cy - ay) - (by - ay) * (cx - ax);
}

/// Whether (x, y) lies in the xy projection of the surface (inclusive).
bool ProjectionContains(const Surface& surface, double x, double y);

/// Whether (x, y) lies in the xy projection of triangle abc (inclusive, to 1e-12 relative).
bool TriangleXYContains(const Vec3& a, const Vec3& b, const Vec3& c, double x, double y);

/// Height of the surface's plane at (x, y); the surface must not be vertical.
double PlaneZ(const Surface& surface, double x, double y);

/// The centroids of the surface's triangles and the points halfway from them to the
/// triangles' corners.
std::vector<Vec3> PlanSamplePoints(const Surface& surface);

/// The surface's name, or "surface N".
std::string SurfaceLabel(const Scene& scene, uint32_t surface);

}  // namespace beamrad
