// radiosity/scene/two_sided.cpp — AddBackSides and ReversedSurface (scene.h, "Sides").
#include <algorithm>
#include <cstring>
#include <unordered_map>
#include <utility>
#include <vector>

#include "scene/scene.h"

namespace beamrad {
namespace {

// An order-independent hash of a polygon's vertices (exact bits), so that a face and its
// reversal, whatever vertex they start at, fall in the same bucket.
uint64_t VertexSetHash(const std::vector<Vec3>& polygon) {
  uint64_t sum = 0, mix = 0;
  for (const Vec3& p : polygon) {
    uint64_t h = 0x9e3779b97f4a7c15ull;
    for (double c : {p.x, p.y, p.z}) {
      uint64_t bits;
      std::memcpy(&bits, &c, sizeof bits);
      h = (h ^ bits) * 0x100000001b3ull;
      h ^= h >> 29;
    }
    sum += h;
    mix ^= h * 0xbf58476d1ce4e5b9ull;
  }
  return sum ^ (mix << 1) ^ polygon.size();
}

// True when b has a's vertices in the opposite cyclic order (exactly).
bool IsReversal(const std::vector<Vec3>& a, const std::vector<Vec3>& b) {
  const size_t n = a.size();
  if (b.size() != n || n == 0) return false;
  auto same = [](const Vec3& p, const Vec3& q) { return p.x == q.x && p.y == q.y && p.z == q.z; };
  for (size_t start = 0; start < n; ++start) {
    if (!same(a[0], b[start])) continue;
    bool match = true;
    for (size_t i = 1; i < n && match; ++i) match = same(a[i], b[(start + n - i) % n]);
    if (match) return true;
  }
  return false;
}

}  // namespace

Surface ReversedSurface(const Surface& front) {
  Surface back = front;
  const uint32_t n = uint32_t(front.polygon.size());
  std::reverse(back.polygon.begin(), back.polygon.end());
  back.normal = -front.normal;
  // Vertex i of the front is vertex n − 1 − i of the back; a triangle keeps its winding
  // around the new normal when two of its corners swap.
  for (auto& t : back.triangles) t = {n - 1 - t[0], n - 1 - t[2], n - 1 - t[1]};
  back.twin = Surface::kNoTwin;
  back.back = false;
  return back;
}

size_t AddBackSides(Scene* scene) {
  const uint32_t input = uint32_t(scene->surfaces.size());
  std::unordered_multimap<uint64_t, uint32_t> by_vertices;
  bool any = false;
  for (uint32_t s = 0; s < input; ++s) {
    const Surface& surface = scene->surfaces[s];
    any |= scene->materials[surface.material].two_sided && !surface.TwoSided();
  }
  if (!any) return 0;
  for (uint32_t s = 0; s < input; ++s)
    by_vertices.emplace(VertexSetHash(scene->surfaces[s].polygon), s);
  size_t added = 0;
  for (uint32_t s = 0; s < input; ++s) {
    if (scene->surfaces[s].TwoSided() || !scene->materials[scene->surfaces[s].material].two_sided)
      continue;
    uint32_t partner = Surface::kNoTwin;
    for (auto [it, end] = by_vertices.equal_range(VertexSetHash(scene->surfaces[s].polygon));
         it != end; ++it)
      if (it->second != s && !scene->surfaces[it->second].TwoSided() &&
          IsReversal(scene->surfaces[s].polygon, scene->surfaces[it->second].polygon)) {
        partner = it->second;
        break;
      }
    if (partner != Surface::kNoTwin) {  // the sheet's other face is in the input
      scene->surfaces[s].twin = partner;
      scene->surfaces[partner].twin = s;
      continue;
    }
    Surface back = ReversedSurface(scene->surfaces[s]);
    back.twin = s;
    back.back = true;
    scene->surfaces[s].twin = uint32_t(scene->surfaces.size());
    scene->surfaces.push_back(std::move(back));
    ++added;
  }
  return added;
}

}  // namespace beamrad
