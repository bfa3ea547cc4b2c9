// bench/shaft_bench.cpp — micro-benchmarks of the shadow-pyramid kernels (ALGORITHMS.md §2, §4):
// building a polygon shaft, collecting its candidates from a voxel grid, and the list ray test
// against those candidates versus Embree's rtcOccluded1 on the same triangles.
//
// Run: ./build/bench/beamrad_microbench --benchmark_filter='Shaft|List|Embree'
// Scene: the room of beams_bench.cpp (10 × 10 × 3 m) filled with 2 000 random 0.3 m squares;
// the ceiling light shoots at a 1 m floor patch.
#include <benchmark/benchmark.h>
#include <embree3/rtcore.h>

#include <cmath>
#include <random>
#include <vector>

#include "beams/shaft.h"
#include "beams/voxel_grid.h"

namespace beamrad {
namespace {

struct Clutter {
  std::vector<std::vector<Vec3>> squares;
  std::vector<ListPiece> pieces;
  VoxelGrid grid{AABB{Vec3(0.0), Vec3(10.0, 10.0, 3.0)}};
};

const Clutter& Room() {
  static const Clutter clutter = [] {
    Clutter c;
    std::mt19937_64 rng(5);
    std::uniform_real_distribution<double> x(0.2, 9.8), z(0.2, 2.6), a(-1, 1);
    for (int i = 0; i < 2000; ++i) {
      const Vec3 center(x(rng), x(rng), z(rng));
      const Vec3 n = Normalize(Vec3(a(rng), a(rng), a(rng)));
      const Vec3 u =
          Normalize(Cross(std::fabs(n.x) < 0.9 ? Vec3(1, 0, 0) : Vec3(0, 1, 0), n)) * 0.15;
      const Vec3 v = Cross(n, u);
      c.squares.push_back({center - u - v, center + u - v, center + u + v, center - u + v});
      ListPiece p;
      MakeListPiece(c.squares.back(), &p);
      c.pieces.push_back(p);
      c.grid.Add(uint32_t(i), p.bounds);
    }
    c.grid.Build();
    return c;
  }();
  return clutter;
}

const std::vector<Vec3> kLight = {
    {4.75, 4.75, 2.99}, {4.75, 5.25, 2.99}, {5.25, 5.25, 2.99}, {5.25, 4.75, 2.99}};
const std::vector<Vec3> kPatch = {{2, 2, 0.001}, {3, 2, 0.001}, {3, 3, 0.001}, {2, 3, 0.001}};

void BM_BuildPolygonShaft(benchmark::State& state) {
  for (auto _ : state) {
    Shaft s = BuildPolygonShaft(kLight, {0, 0, -1}, kPatch, {0, 0, 1}, 1e-9, 1e-9);
    benchmark::DoNotOptimize(s);
  }
}
BENCHMARK(BM_BuildPolygonShaft);

std::vector<uint32_t> Candidates(const Shaft& shaft) {
  const Clutter& c = Room();
  std::vector<uint32_t> out;
  std::vector<uint8_t> seen(c.pieces.size(), 0);
  c.grid.ForEachVoxelInBoundedPolytope(shaft.polytope, shaft.bounds, 0, [&](uint32_t voxel, bool) {
    for (uint32_t id : c.grid.Items(voxel)) {
      if (seen[id]) continue;
      seen[id] = 1;
      if (ClassifyPolygon(shaft.polytope, c.squares[id], 0) != Containment::kOutside)
        out.push_back(id);
    }
  });
  return out;
}

void BM_ShaftCandidates(benchmark::State& state) {
  const Shaft shaft = BuildPolygonShaft(kLight, {0, 0, -1}, kPatch, {0, 0, 1}, 1e-9, 1e-9);
  size_t count = 0;
  for (auto _ : state) {
    const std::vector<uint32_t> list = Candidates(shaft);
    count = list.size();
    benchmark::DoNotOptimize(list.data());
  }
  state.counters["candidates"] = double(count);
}
BENCHMARK(BM_ShaftCandidates);

// Segments from random points of the patch to random points of the light.
std::vector<std::pair<Vec3, Vec3>> Segments(size_t n) {
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> t(0, 1);
  std::vector<std::pair<Vec3, Vec3>> s(n);
  for (auto& [a, b] : s) {
    a = Vec3(2 + t(rng), 2 + t(rng), 0.001);
    b = Vec3(4.75 + 0.5 * t(rng), 4.75 + 0.5 * t(rng), 2.99);
  }
  return s;
}

void BM_ListRayTest(benchmark::State& state) {
  const Shaft shaft = BuildPolygonShaft(kLight, {0, 0, -1}, kPatch, {0, 0, 1}, 1e-9, 1e-9);
  const std::vector<uint32_t> list = Candidates(shaft);
  const auto segments = Segments(4096);
  const Clutter& c = Room();
  size_t i = 0, blocked = 0;
  for (auto _ : state) {
    const auto& [a, b] = segments[i++ & 4095];
    bool hit = false;
    for (uint32_t id : list)
      if (SegmentHitsPiece(a, b, c.pieces[id], 1e-6) == SegmentHit::kHit) {
        hit = true;
        break;
      }
    blocked += hit;
    benchmark::DoNotOptimize(hit);
  }
  state.counters["candidates"] = double(list.size());
  state.counters["blocked"] = double(blocked) / double(state.iterations());
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_ListRayTest);

void BM_EmbreeOccluded(benchmark::State& state) {
  const Clutter& c = Room();
  RTCDevice device = rtcNewDevice(nullptr);
  RTCScene scene = rtcNewScene(device);
  RTCGeometry geom = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
  float* v = static_cast<float*>(rtcSetNewGeometryBuffer(
      geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), 4 * c.squares.size()));
  unsigned* idx = static_cast<unsigned*>(
      rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                              3 * sizeof(unsigned), 2 * c.squares.size()));
  for (size_t s = 0; s < c.squares.size(); ++s) {
    for (int k = 0; k < 4; ++k)
      for (int a = 0; a < 3; ++a) v[3 * (4 * s + k) + a] = float(c.squares[s][k][a]);
    const unsigned b = unsigned(4 * s);
    const unsigned tri[6] = {b, b + 1, b + 2, b, b + 2, b + 3};
    for (int k = 0; k < 6; ++k) idx[6 * s + k] = tri[k];
  }
  rtcCommitGeometry(geom);
  rtcAttachGeometry(scene, geom);
  rtcReleaseGeometry(geom);
  rtcSetSceneFlags(scene, RTC_SCENE_FLAG_ROBUST);
  rtcCommitScene(scene);
  const auto segments = Segments(4096);
  size_t i = 0, blocked = 0;
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  for (auto _ : state) {
    const auto& [a, b] = segments[i++ & 4095];
    RTCRay ray;
    ray.org_x = float(a.x);
    ray.org_y = float(a.y);
    ray.org_z = float(a.z);
    ray.dir_x = float(b.x - a.x);
    ray.dir_y = float(b.y - a.y);
    ray.dir_z = float(b.z - a.z);
    ray.tnear = 0;
    ray.tfar = 1;
    ray.time = 0;
    ray.mask = 0xFFFFFFFFu;
    ray.id = 0;
    ray.flags = 0;
    rtcOccluded1(scene, &context, &ray);
    blocked += ray.tfar < 0;
  }
  state.counters["blocked"] = double(blocked) / double(state.iterations());
  state.SetItemsProcessed(state.iterations());
  rtcReleaseScene(scene);
  rtcReleaseDevice(device);
}
BENCHMARK(BM_EmbreeOccluded);

}  // namespace
}  // namespace beamrad
