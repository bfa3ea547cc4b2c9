// radiosity/measure/shell_orientation.cpp — surfaces facing the other way from the neighbours
// they share edges with (orientation.h, FindFlippedSurfaces).
#include <algorithm>
#include <cmath>
#include <map>
#include <tuple>

#include "measure/orientation.h"

namespace beamrad {
namespace {

using VertexKey = std::tuple<int64_t, int64_t, int64_t>;

VertexKey Quantise(const Vec3& p, double step) {
  return {int64_t(std::llround(p.x / step)), int64_t(std::llround(p.y / step)),
          int64_t(std::llround(p.z / step))};
}

struct EdgeUse {
  uint32_t surface;
  bool forward;  // traversed from the smaller key to the larger
};

}  // namespace

std::vector<uint32_t> FindFlippedSurfaces(const Scene& scene, size_t* shell_count) {
  const AABB box = scene.Bounds();
  const double step = std::max(1e-9, 1e-7 * Length(box.hi - box.lo));
  std::map<std::pair<VertexKey, VertexKey>, std::vector<EdgeUse>> edges;
  const uint32_t n = uint32_t(scene.surfaces.size());
  for (uint32_t s = 0; s < n; ++s) {
    const Surface& surface = scene.surfaces[s];
    if (surface.TwoSided()) continue;  // both sides are fronts: no orientation to get wrong
    for (size_t k = 0; k < surface.polygon.size(); ++k) {
      const VertexKey a = Quantise(surface.polygon[k], step);
      const VertexKey b = Quantise(surface.polygon[(k + 1) % surface.polygon.size()], step);
      if (a == b) continue;
      edges[{std::min(a, b), std::max(a, b)}].push_back({s, a < b});
    }
  }
  // Neighbours across manifold edges: same orientation when they run the edge in opposite
  // directions (parity 0), opposite orientation otherwise (parity 1).
  std::vector<std::vector<std::pair<uint32_t, int>>> neighbours(n);
  for (const auto& [key, uses] : edges) {
    if (uses.size() != 2 || uses[0].surface == uses[1].surface) continue;
    const int parity = uses[0].forward == uses[1].forward ? 1 : 0;
    neighbours[uses[0].surface].push_back({uses[1].surface, parity});
    neighbours[uses[1].surface].push_back({uses[0].surface, parity});
  }
  std::vector<int> side(n, -1);
  std::vector<uint32_t> flipped;
  size_t shells = 0;
  for (uint32_t start = 0; start < n; ++start) {
    if (side[start] >= 0 || neighbours[start].empty()) continue;
    std::vector<uint32_t> members{start}, stack{start};
    side[start] = 0;
    bool orientable = true;
    while (!stack.empty()) {
      const uint32_t s = stack.back();
      stack.pop_back();
      for (const auto& [t, parity] : neighbours[s]) {
        const int want = side[s] ^ parity;
        if (side[t] < 0) {
          side[t] = want;
          members.push_back(t);
          stack.push_back(t);
        } else if (side[t] != want) {
          orientable = false;  // a Möbius-like patchwork: no side is the wrong one
        }
      }
    }
    if (!orientable || members.size() < 3) continue;
    ++shells;
    // The smaller class (by area) is the one facing the wrong way.
    double area[2] = {0, 0};
    for (uint32_t s : members) area[side[s]] += scene.surfaces[s].area;
    const int wrong = area[1] < area[0] ? 1 : 0;
    if (area[wrong] == 0 || area[0] == area[1]) continue;
    for (uint32_t s : members)
      if (side[s] == wrong) flipped.push_back(s);
  }
  std::sort(flipped.begin(), flipped.end());
  if (shell_count) *shell_count = shells;
  return flipped;
}

std::string FlippedSurfacesWarning(const Scene& scene, const std::vector<uint32_t>& flipped) {
  if (flipped.empty()) return "";
  std::string names;
  for (size_t i = 0; i < flipped.size() && i < 3; ++i) {
    const Surface& s = scene.surfaces[flipped[i]];
    names += (i ? ", '" : "'") +
             (s.name.empty() ? "surface " + std::to_string(flipped[i]) : s.name) + "' (" +
             s.source + ")";
  }
  if (flipped.size() > 3) names += ", …";
  return "beamrad: warning: " + std::to_string(flipped.size()) +
         " surface(s) face the other way from the neighbours they share edges with: " + names +
         "; flip them in the model (their front is the counter-clockwise side) or solve with "
         "--two-sided (README, Orientation)";
}

}  // namespace beamrad
