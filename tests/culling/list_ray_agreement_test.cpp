// The list ray test of the pyramids (beams/shaft.h SegmentHitsPiece) against
// Embree on a real scene: random shadow-ray-like segments between points of
// the bundled office's surfaces (offset by the ray epsilon, shortened at the
// target end like the solver's rays). Every ray the list test decides must
// agree with Embree; the ones it leaves ambiguous (ε-grazing: an end point or
// the crossing within the margin of a piece's plane or edge) are counted.
#include <gtest/gtest.h>

#include <random>

#include "beams/shaft.h"
#include "io/scene_io.h"
#include "mesh/mesh.h"
#include "visibility/visibility.h"

namespace beamrad {
namespace {

TEST(ListRayAgreement, DecidedRaysAgreeWithEmbreeOnTheBundledOffice) {
  const Scene scene = LoadScene(std::string(BEAMRAD_SOURCE_DIR) + "/scenes/office.obj");
  const double eps = RayEpsilon(scene);
  const auto embree = MakeEmbreeVisibility(scene, eps);
  struct Item {
    ListPiece piece;
    uint32_t surface;
    std::vector<Vec3> triangle;
  };
  std::vector<Item> items;
  for (uint32_t s = 0; s < scene.surfaces.size(); ++s)
    for (const auto& t : scene.surfaces[s].triangles) {
      const auto& p = scene.surfaces[s].polygon;
      Item it;
      it.surface = s;
      it.triangle = {p[t[0]], p[t[1]], p[t[2]]};
      if (MakeListPiece(it.triangle, &it.piece)) items.push_back(it);
    }
  const AABB bounds = scene.Bounds();
  const double largest = std::max(Length(bounds.lo), Length(bounds.hi));
  const double margin = 2e-6 * (largest + bounds.Diagonal());  // as radiosity/pyramid_culler.cpp
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(0, 1);
  auto point_on = [&](const Item& it) {
    double a = u(rng), b = u(rng);
    if (a + b > 1) {
      a = 1 - a;
      b = 1 - b;
    }
    return it.triangle[0] + a * (it.triangle[1] - it.triangle[0]) +
           b * (it.triangle[2] - it.triangle[0]);
  };
  uint64_t rays = 0, decided = 0, disagree = 0, ambiguous = 0, blocked = 0;
  std::uniform_int_distribution<size_t> pick(0, items.size() - 1);
  while (rays < 200000) {
    const Item& from = items[pick(rng)];
    const Item& to = items[pick(rng)];
    if (from.surface == to.surface) continue;
    const Vec3 origin = point_on(from) + eps * scene.surfaces[from.surface].normal;
    const Vec3 target = point_on(to);
    const Vec3 d = target - origin;
    const double len = Length(d);
    if (!(len > eps)) continue;
    ++rays;
    const Vec3 end = origin + (1.0 - eps / len) * d;
    bool hit = false, unsure = false;
    for (const Item& it : items) {
      if (it.surface == to.surface) continue;  // the solver's rays ignore their target surface
      const SegmentHit h = SegmentHitsPiece(origin, end, it.piece, margin);
      if (h == SegmentHit::kHit) {
        hit = true;
        break;
      }
      unsure |= h == SegmentHit::kAmbiguous;
    }
    const bool exact = embree->Occluded(origin, target, to.surface);
    blocked += exact;
    if (!hit && unsure) {
      ++ambiguous;
      continue;
    }
    ++decided;
    disagree += hit != exact;
  }
  RecordProperty("rays", std::to_string(rays));
  RecordProperty("ambiguous", std::to_string(ambiguous));
  std::printf(
      "list ray test vs Embree: %llu rays, %llu blocked, %llu decided, %llu disagree, "
      "%llu ambiguous (%.4f %%)\n",
      (unsigned long long)rays, (unsigned long long)blocked, (unsigned long long)decided,
      (unsigned long long)disagree, (unsigned long long)ambiguous,
      100.0 * double(ambiguous) / double(rays));
  EXPECT_GT(blocked, rays / 10);
  // Not one decided ray disagrees (the issue asks for 99.99 %)...
  EXPECT_EQ(disagree, 0u);
  // ...and the ε-grazing rest, handed to Embree, stays a small part. Most of
  // it are rays ending near a surface coplanar with their target (the wall
  // panel next to the one aimed at): their end lies ray_epsilon·sinθ from
  // that plane, within the margin for sinθ < margin / ray_epsilon ≈ 0.17.
  EXPECT_LE(double(ambiguous), 0.05 * double(rays));
}

}  // namespace
}  // namespace beamrad
