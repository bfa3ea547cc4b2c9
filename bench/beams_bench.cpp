// bench/beams_bench.cpp — micro-benchmarks of the occluder-beam geometry (ALGORITHMS.md §3):
// umbra construction, point / AABB classification, clipping a beam to the scene box, voxel
// enumeration of a beam, grid build and occluder ranking.
//
// Run: ./build/bench/beamrad_microbench [--benchmark_filter=Voxel]
// Scene: a 10 × 10 × 3 m room; a 0.5 m square light on the ceiling shooting down at a 1.2 m
// table top 0.75 m above the floor — the configuration the survey's §5.2 culling is meant for.
#include <benchmark/benchmark.h>

#include <cmath>
#include <random>
#include <vector>

#include "beams/occluders.h"
#include "beams/polytope.h"
#include "beams/umbra.h"
#include "beams/voxel_grid.h"

namespace beamrad {
namespace {

constexpr double kEps = 1e-9 * 14.0;  // 1e-9 × room diagonal (§3.2)
const AABB kRoom{Vec3(0.0), Vec3(10.0, 10.0, 3.0)};

// Regular n-gon of circumradius r in the plane z = height, counter-clockwise about `up` (+z or
// -z).
std::vector<Vec3> RegularPolygon(int n, double r, const Vec3& center, bool facing_down) {
  std::vector<Vec3> p;
  for (int i = 0; i < n; ++i) {
    const double t = 2 * M_PI * (facing_down ? -i : i) / n + M_PI / n;
    p.push_back(center + Vec3(r * std::cos(t), r * std::sin(t), 0.0));
  }
  return p;
}

std::vector<Vec3> Light(int n = 4) {
  return RegularPolygon(n, 0.35, {5, 5, 2.99}, true);
}
std::vector<Vec3> Table(int n = 4) {
  return RegularPolygon(n, 0.85, {5.2, 4.9, 0.75}, false);
}

ConvexPolytope TableUmbra() {
  return *BuildUmbra(Light(), Table(), kEps);
}

std::vector<Vec3> RandomPoints(size_t count) {
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> x(3.5, 6.5), z(0.0, 1.0);
  std::vector<Vec3> pts(count);
  for (Vec3& p : pts) p = Vec3(x(rng), x(rng), z(rng));
  return pts;
}

void BM_BuildUmbra(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const std::vector<Vec3> e = Light(n), o = Table(n);
  for (auto _ : state) {
    auto u = BuildUmbra(e, o, kEps);
    benchmark::DoNotOptimize(u);
  }
}
BENCHMARK(BM_BuildUmbra)->Arg(3)->Arg(4)->Arg(8)->Arg(16);

void BM_ContainsPoint(benchmark::State& state) {
  const ConvexPolytope u = TableUmbra();
  const std::vector<Vec3> pts = RandomPoints(4096);
  size_t i = 0, inside = 0;
  for (auto _ : state) {
    inside += ContainsPoint(u, pts[i], kEps);
    i = (i + 1) & 4095;
  }
  benchmark::DoNotOptimize(inside);
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_ContainsPoint);

void BM_ClassifyAABB(benchmark::State& state) {
  const ConvexPolytope u = TableUmbra();
  const std::vector<Vec3> pts = RandomPoints(4096);
  size_t i = 0, counts = 0;
  for (auto _ : state) {
    const AABB box{pts[i], pts[i] + Vec3(0.1)};
    counts += static_cast<size_t>(ClassifyAABB(u, box, kEps));
    i = (i + 1) & 4095;
  }
  benchmark::DoNotOptimize(counts);
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_ClassifyAABB);

void BM_ClippedBounds(benchmark::State& state) {
  const ConvexPolytope u = TableUmbra();
  for (auto _ : state) {
    AABB b = ClippedBounds(u, kRoom, kEps);
    benchmark::DoNotOptimize(b);
  }
}
BENCHMARK(BM_ClippedBounds);

// Voxel enumeration of the table's umbra in an n³ grid over the room; counters report how many
// voxels the beam visits and how many of them are fully inside.
void BM_VoxelEnumerate(benchmark::State& state) {
  VoxelGrid grid(kRoom);
  grid.Build(static_cast<int>(state.range(0)));
  const ConvexPolytope u = TableUmbra();
  size_t visited = 0, inside = 0;
  for (auto _ : state) {
    visited = 0;
    inside = 0;
    grid.ForEachVoxelInPolytope(u, kEps, [&](uint32_t, bool full) {
      ++visited;
      inside += full;
    });
    benchmark::DoNotOptimize(visited);
  }
  state.counters["voxels"] = static_cast<double>(visited);
  state.counters["inside"] = static_cast<double>(inside);
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(visited));
}
BENCHMARK(BM_VoxelEnumerate)->Arg(16)->Arg(32)->Arg(64)->Arg(128);

// Grid build with n receiver elements (0.1 m floor tiles and random small boxes), automatic
// resolution.
void BM_GridBuild(benchmark::State& state) {
  const size_t n = static_cast<size_t>(state.range(0));
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> x(0.0, 9.9), z(0.0, 2.9);
  std::vector<AABB> boxes(n);
  for (AABB& b : boxes) {
    const Vec3 lo(x(rng), x(rng), z(rng));
    b = {lo, lo + Vec3(0.1)};
  }
  for (auto _ : state) {
    VoxelGrid grid(kRoom);
    for (size_t i = 0; i < n; ++i) grid.Add(static_cast<uint32_t>(i), boxes[i]);
    grid.Build();
    benchmark::DoNotOptimize(grid.entry_count());
  }
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(n));
}
BENCHMARK(BM_GridBuild)->Arg(1000)->Arg(100000);

void BM_RankOccluders(benchmark::State& state) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> x(0.5, 9.5), z(0.2, 2.5);
  std::vector<OccluderCandidate> candidates(static_cast<size_t>(state.range(0)));
  uint32_t id = 0;
  for (OccluderCandidate& c : candidates) {
    c.id = id++;
    c.vertices = RegularPolygon(4, 0.4, {x(rng), x(rng), z(rng)}, false);
  }
  const std::vector<Vec3> shooter = Light();
  OccluderRankOptions opt;
  opt.eps = kEps;
  opt.k = 8;
  for (auto _ : state) {
    auto r = RankOccluders(shooter, candidates, opt);
    benchmark::DoNotOptimize(r);
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
}
BENCHMARK(BM_RankOccluders)->Arg(1000);

}  // namespace
}  // namespace beamrad

BENCHMARK_MAIN();
