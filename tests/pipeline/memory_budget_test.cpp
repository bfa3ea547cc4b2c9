// The memory model behind --max-memory (radiosity/memory_budget.h): size
// parsing, the machine default, and estimates that bound the counts from below
// before meshing and follow the built mesh after it.
#include "pipeline/memory_budget.h"

#include <gtest/gtest.h>

#include "io/scene_io.h"
#include "mesh/mesh.h"
#include "pipeline/solve_job.h"
#include "util/error.h"

namespace beamrad {
namespace {

TEST(MemoryBudget, ParsesSizes) {
  EXPECT_EQ(ParseMemorySize("123"), 123u);
  EXPECT_EQ(ParseMemorySize("64K"), 64u << 10);
  EXPECT_EQ(ParseMemorySize("512M"), 512u << 20);
  EXPECT_EQ(ParseMemorySize("512m"), 512u << 20);
  EXPECT_EQ(ParseMemorySize("8G"), uint64_t(8) << 30);
  EXPECT_EQ(ParseMemorySize("8GiB"), uint64_t(8) << 30);
  EXPECT_EQ(ParseMemorySize("8GB"), uint64_t(8) << 30);
  EXPECT_EQ(ParseMemorySize("1.5G"), uint64_t(3) << 29);
  EXPECT_EQ(ParseMemorySize("2T"), uint64_t(2) << 40);
  EXPECT_EQ(ParseMemorySize("100B"), 100u);
  for (const char* bad :
       {"", "G", "-1", "0", "0.1", "8X", "8GX", "1.2.3", "1e9", "nan", "inf", "99999999T"})
    EXPECT_THROW(ParseMemorySize(bad), UsageError) << bad;
}

TEST(MemoryBudget, FormatsBytes) {
  EXPECT_EQ(FormatBytes(100), "100 bytes");
  EXPECT_EQ(FormatBytes(1 << 20), "1 MiB");
  EXPECT_EQ(FormatBytes(1.5 * (1 << 30)), "1.5 GiB");
  EXPECT_EQ(FormatBytes(3.0 * (uint64_t(1) << 40) * 1e4), "3e+04 TiB");
}

TEST(MemoryBudget, DefaultIsEightyPercentOfTheMachine) {
  const uint64_t limit = AvailableMemoryLimit();
  EXPECT_GT(limit, uint64_t(64) << 20);
  EXPECT_NEAR(double(DefaultMaxMemory()), 0.8 * double(limit), 1.0);
}

TEST(MemoryBudget, EstimateBeforeMeshingBoundsTheMeshFromBelow) {
  const Scene scene = LoadScene(DefaultScenePath());
  MeshOptions mo;
  mo.mesh_size = 0.2;
  MemoryOptions options;
  options.cull = CullMode::kBeams;
  options.threads = 2;
  const MemoryEstimate before = EstimateBeforeMeshing(scene, mo, options);
  const Mesh mesh = BuildMesh(scene, mo, RayEpsilon(scene));
  const MemoryEstimate after = EstimateAfterMeshing(scene, mesh, options);
  EXPECT_TRUE(before.before_meshing);
  EXPECT_FALSE(after.before_meshing);
  EXPECT_EQ(after.vertices, double(mesh.vertices.size()));
  EXPECT_EQ(after.elements, double(mesh.elements.size()));
  EXPECT_EQ(after.patches, double(mesh.patches.size()));
  EXPECT_LE(before.elements, after.elements);
  EXPECT_LE(before.vertices, after.vertices);
  EXPECT_LE(before.patches, after.patches);
  EXPECT_LE(before.Total(), after.Total());
  EXPECT_GT(after.culling, 0);
  EXPECT_GT(after.outputs, 0);
  // Scales with the mesh: a 4× finer mesh needs more than 4× the per-mesh terms... roughly.
  mo.mesh_size = 0.05;
  const MemoryEstimate fine = EstimateBeforeMeshing(scene, mo, options);
  EXPECT_GT(fine.mesh, 8 * before.mesh);

  try {
    CheckMemory(after, 1 << 20, mo);
    ADD_FAILURE() << "1 MiB accepted";
  } catch (const ResourceError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("this solve needs about "), std::string::npos) << what;
    EXPECT_NE(what.find(std::to_string(mesh.vertices.size()) + " vertices"), std::string::npos)
        << what;
    EXPECT_NE(
        what.find("more than --max-memory 1 MiB; use a larger --mesh-size or raise --max-memory"),
        std::string::npos)
        << what;
  }
  EXPECT_NO_THROW(CheckMemory(after, uint64_t(after.Total()) + 1, mo));
}

TEST(MemoryBudget, TwoSidedSurfacesCountTwice) {
  // --two-sided (#19) doubles the receivers: both estimates see the backs.
  LoadOptions two;
  two.two_sided = true;
  const Scene one_sided = LoadScene(DefaultScenePath()),
              two_sided = LoadScene(DefaultScenePath(), two);
  ASSERT_GT(two_sided.surfaces.size(), one_sided.surfaces.size());
  MeshOptions mo;
  mo.mesh_size = 0.25;
  MemoryOptions options;
  const MemoryEstimate a = EstimateBeforeMeshing(one_sided, mo, options);
  const MemoryEstimate b = EstimateBeforeMeshing(two_sided, mo, options);
  // Every non-emitting surface gets a back: about twice the elements (the emitters stay single).
  EXPECT_GT(b.elements, 1.8 * a.elements);
  EXPECT_GT(b.mesh, 1.8 * a.mesh);
  EXPECT_GT(b.solver, 1.5 * a.solver);
  const Mesh mesh = BuildMesh(two_sided, mo, RayEpsilon(two_sided));
  const MemoryEstimate after = EstimateAfterMeshing(two_sided, mesh, options);
  EXPECT_LE(b.elements, after.elements);
  EXPECT_EQ(after.vertices, double(mesh.vertices.size()));
}

TEST(MemoryBudget, TinyPatchSizeNamesThePatchSize) {
  const Scene scene = LoadScene(DefaultScenePath());
  MeshOptions mo;
  mo.patch_size = 1e-4;
  try {
    CheckMemory(EstimateBeforeMeshing(scene, mo, MemoryOptions()), DefaultMaxMemory(), mo);
    ADD_FAILURE() << "--patch-size 1e-4 accepted";
  } catch (const ResourceError& e) {
    EXPECT_NE(std::string(e.what()).find("use a larger --patch-size"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace beamrad
