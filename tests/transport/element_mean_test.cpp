// The element mean of an emitter's shot (ALGORITHMS.md §1.1b, solver.h): the vertices' mean
// plus the centroid's part, against the area mean of the closed-form irradiance.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "formfactor/form_factor.h"
#include "solve_helpers.h"
#include "tests/common/test_scenes.h"
#include "transport/solver.h"

namespace beamrad {
namespace {

using testing::SceneBuilder;

// A 6 × 4 × 3 m box, a 1 × 1 m emitter flush in the ceiling (the ceiling cut around it), and
// only the emitter's shot: its light on the walls falls to 0 at the ceiling and is concave
// there, where the vertices' mean (the trapezoid rule) reads the top elements low.
struct FlushRoom {
  std::unique_ptr<testing::Solved> solved;
  std::vector<Vec3> lamp;
  double exitance = 0;
};

FlushRoom SolveFlushRoom(double mesh_size) {
  const double lx = 6, ly = 4, h = 3, ke = 10;
  SceneBuilder b;
  const uint32_t grey = b.AddMaterial("grey", Rgb(0.5));
  const uint32_t lamp = b.AddMaterial("lamp", Rgb(0.0), Rgb(ke));
  b.AddRect(2, 0, Vec3(0, 0, 0), Vec3(lx, ly, 0), +1, grey);
  for (int axis = 0; axis < 2; ++axis) {
    const Vec3 hi(lx, ly, h);
    b.AddRect(axis, 0, Vec3(0.0), hi, +1, grey);
    b.AddRect(axis, hi[axis], Vec3(0.0), hi, -1, grey);
  }
  const double x0 = 2.5, x1 = 3.5, y0 = 1.5, y1 = 2.5;
  b.AddRect(2, h, Vec3(x0, y0, h), Vec3(x1, y1, h), -1, lamp);
  b.AddRect(2, h, Vec3(0, 0, h), Vec3(x0, ly, h), -1, grey);
  b.AddRect(2, h, Vec3(x1, 0, h), Vec3(lx, ly, h), -1, grey);
  b.AddRect(2, h, Vec3(x0, 0, h), Vec3(x1, y0, h), -1, grey);
  b.AddRect(2, h, Vec3(x0, y1, h), Vec3(x1, ly, h), -1, grey);
  SolverOptions options;
  options.max_shots = 1;  // the emitter's shot alone: direct light
  FlushRoom room;
  room.solved = testing::SolveScene(b.scene(), mesh_size, 1.0, options);
  room.lamp = {Vec3(x0, y0, h), Vec3(x1, y0, h), Vec3(x1, y1, h), Vec3(x0, y1, h)};
  room.exitance = M_PI * ke;
  return room;
}

// The area mean over an element of π Ke F(y → lamp) (nothing occludes in the empty box):
// an n × n midpoint rule in the element's bilinear parameters (parallelograms: exact area
// weights), or on a triangle's barycentric lattice.
double ExactElementMean(const FlushRoom& room, uint32_t e, int n = 48) {
  const Mesh& mesh = room.solved->mesh;
  const Element& el = mesh.elements[e];
  const Vec3 normal = room.solved->scene.surfaces[el.surface].normal;
  auto at = [&](const Vec3& y) {
    return room.exitance * PointToPolygonFormFactor(y, normal, room.lamp);
  };
  const Vec3 p0 = mesh.vertices[el.v[0]].position, p1 = mesh.vertices[el.v[1]].position;
  const Vec3 p2 = mesh.vertices[el.v[2]].position;
  double sum = 0;
  int count = 0;
  if (el.count == 4) {
    const Vec3 a = p1 - p0, c = mesh.vertices[el.v[3]].position - p0;
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j, ++count)
        sum += at(p0 + ((i + 0.5) / n) * a + ((j + 0.5) / n) * c);
  } else {
    for (int i = 0; i < n; ++i)
      for (int j = 0; i + j < n; ++j, ++count) {
        const double s = (i + 1.0 / 3) / n, t = (j + 1.0 / 3) / n;
        sum += at(p0 + s * (p1 - p0) + t * (p2 - p0));
        if (i + j + 1 < n) {
          sum += at(p0 + (s + 1.0 / (3 * n)) * (p1 - p0) + (t + 1.0 / (3 * n)) * (p2 - p0));
          ++count;
        }
      }
  }
  return sum / count;
}

TEST(ElementMean, TheCentroidCorrectsTheTrapezoidUnderAFlushEmitter) {
  const FlushRoom room = SolveFlushRoom(0.25);
  const Mesh& mesh = room.solved->mesh;
  const ProgressiveSolver& solver = *room.solved->solver;
  ASSERT_EQ(solver.Shots(), 1u);
  EXPECT_GT(solver.Statistics().centroid_shots, 0u);
  // Every wall element of the top row (within one element of the ceiling).
  double vertex_error = 0, element_error = 0, worst_element = 0;
  int checked = 0;
  for (uint32_t e = 0; e < mesh.elements.size(); ++e) {
    const Element& el = mesh.elements[e];
    if (std::fabs(room.solved->scene.surfaces[el.surface].normal.z) > 0.5) continue;
    double top = -1;
    Rgb vertex_mean(0.0);
    for (int k = 0; k < el.count; ++k) {
      top = std::max(top, mesh.vertices[el.v[k]].position.z);
      vertex_mean += solver.DirectIrradiance()[el.v[k]] / double(el.count);
    }
    double bottom = 10;
    for (int k = 0; k < el.count; ++k) bottom = std::min(bottom, mesh.vertices[el.v[k]].position.z);
    if (top < 3 - 1e-9 || bottom < 3 - 0.26) continue;
    const double exact = ExactElementMean(room, e);
    ASSERT_GT(exact, 0);
    const double with_centroid = solver.ElementIrradiance(e).g;
    vertex_error += std::fabs(vertex_mean.g / exact - 1);
    element_error += std::fabs(with_centroid / exact - 1);
    worst_element = std::max(worst_element, std::fabs(with_centroid / exact - 1));
    ++checked;
  }
  ASSERT_GT(checked, 40);
  vertex_error /= checked;
  element_error /= checked;
  // The trapezoid reads these elements low by percents; the quadrature is exact to cubics.
  EXPECT_GT(vertex_error, 0.005) << "the vertex mean is not the problem this test is about";
  std::printf(
      "top-row wall elements: %d, mean |error| vertex mean %.3f %%, with the centroid %.3f %%\n",
      checked, 100 * vertex_error, 100 * element_error);
  EXPECT_LT(element_error, 0.2 * vertex_error)
      << "mean |error| " << element_error << " against " << vertex_error << " over " << checked;
  EXPECT_LT(worst_element, 0.01);
}

TEST(ElementMean, BookedPowerIsTheElementMeans) {
  // What the shot booked (absorbed + the elements' unshot) is Σ_e A_e ElementIrradiance(e):
  // the bookkeeping and the element means the sensors read are one thing.
  const FlushRoom room = SolveFlushRoom(0.5);
  const Mesh& mesh = room.solved->mesh;
  const ProgressiveSolver& solver = *room.solved->solver;
  const EnergyBalance energy = solver.Energy();
  double booked = 0;
  for (uint32_t e = 0; e < mesh.elements.size(); ++e)
    booked += solver.ElementIrradiance(e).g * mesh.elements[e].area;
  const double received =
      energy.absorbed.g + energy.unshot.g;  // the emitter is shot: unshot is ρ E
  // The closure may scale a shot's receipts (solver.h); the emitter's shot in a closed box
  // closes, so booked · scale = received with scale in the statistics' range.
  const SolverStatistics& st = solver.Statistics();
  EXPECT_GE(received, std::min(1.0, st.closure_scale_min) * booked * (1 - 1e-9));
  EXPECT_LE(received, std::max(1.0, st.closure_scale_max) * booked * (1 + 1e-9));
  EXPECT_NEAR(st.closure_scale_min, 1.0, 0.02);  // the element means book within 2 %
}

}  // namespace
}  // namespace beamrad
