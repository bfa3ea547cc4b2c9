// Culling that is exact at contact (issue 15, docs/VISIBILITY.md): surfaces that touch a shaft
// only along its boundary, in the source's plane or along an edge they share with the source or
// the receiver are no candidates, while a blocker moved 1 mm into the shaft is found.
//
// Every verdict is checked against Embree rays from the vertex's ray origin to the solver's own
// source samples and to a denser set of them (the rays the verdict stands in for): kVisible must
// see every ray through, kHidden every ray blocked, and the list rays of kUnknown must answer
// what Embree answers. The contact scenes must then be decided without rays wherever nothing is
// in the way.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <random>

#include "beams/shaft.h"
#include "culling/candidate_list.h"
#include "culling/culling.h"
#include "formfactor/form_factor.h"
#include "generators/scene_generators.h"
#include "io/scene_io.h"
#include "mesh/mesh.h"
#include "tests/common/test_scenes.h"
#include "transport/solver.h"
#include "visibility/visibility.h"

namespace beamrad {
namespace {

using testing::SceneBuilder;

struct Setup {
  Scene scene;
  Mesh mesh;
  std::unique_ptr<Visibility> embree;
  double eps = 0;
  SolverOptions solver;
  CullOptions cull;
};

// As RunSolveJob configures the solver and the cullers.
std::unique_ptr<Setup> Prepare(Scene scene, double mesh_size, double patch_size) {
  auto s = std::make_unique<Setup>();
  s->scene = std::move(scene);
  s->eps = RayEpsilon(s->scene);
  MeshOptions mo;
  mo.mesh_size = mesh_size;
  mo.patch_size = patch_size;
  s->mesh = BuildMesh(s->scene, mo, s->eps);
  s->embree = MakeEmbreeVisibility(s->scene, s->eps);
  s->solver.sampling.edge_inset = EdgeInset(s->eps);
  s->cull.ray_epsilon = s->eps;
  s->cull.edge_inset = EdgeInset(s->eps);
  s->cull.adaptive = false;  // every shot at full strength: the verdicts are what is tested
  return s;
}

struct Tally {
  uint64_t facing = 0;   ///< vertex-shots the solver asks about
  uint64_t clear = 0;    ///< of those, every checked ray unblocked (Embree)
  uint64_t visible = 0;  ///< kVisible verdicts
  uint64_t hidden = 0;   ///< kHidden verdicts
  uint64_t blocked_rays = 0;
  void Add(const Tally& t) {
    facing += t.facing, clear += t.clear, visible += t.visible, hidden += t.hidden;
    blocked_rays += t.blocked_rays;
  }
};

// One shot of `culler` from patch `p`, every verdict checked against Embree; counts into `*out`.
void CheckShot(const Setup& s, ShotCuller* culler, uint32_t p, uint64_t shot, Tally* out) {
  culler->BeginShot(p, shot);
  const Patch& shooter = s.mesh.patches[p];
  const Vec3& sn = s.scene.surfaces[shooter.surface].normal;
  SourceSamplingOptions dense = s.solver.sampling;
  dense.min_depth = dense.max_depth = 3;
  std::vector<SourceSample> samples, extra;
  Tally t;
  for (uint32_t v = 0; v < s.mesh.vertices.size(); ++v) {
    const MeshVertex& vertex = s.mesh.vertices[v];
    const Vec3& n = s.scene.surfaces[vertex.surface].normal;
    if (vertex.surface == shooter.surface ||
        !SourceFacesReceiver(vertex.ray_origin, n, shooter.polygon, shooter.centroid, sn))
      continue;
    ++t.facing;
    SampleSource(shooter.polygon, sn, vertex.ray_origin, n, s.solver.sampling,
                 HashCombine(HashCombine(s.solver.seed, shot), v), &samples);
    SampleSource(shooter.polygon, sn, vertex.ray_origin, n, dense, HashCombine(shot, v) ^ 77,
                 &extra);
    const Verdict verdict = culler->Classify(v);
    const Visibility* list = verdict == Verdict::kUnknown ? culler->RayVisibility(v) : nullptr;
    uint64_t blocked = 0, rays = 0;
    for (const std::vector<SourceSample>* set : {&samples, &extra})
      for (const SourceSample& y : *set) {
        const bool exact = s.embree->Occluded(vertex.ray_origin, y.position, shooter.surface);
        ++rays;
        blocked += exact;
        if (verdict == Verdict::kVisible) {
          ASSERT_FALSE(exact) << "kVisible, but a ray is blocked: vertex " << v << " patch " << p;
        }
        if (verdict == Verdict::kHidden) {
          ASSERT_TRUE(exact) << "kHidden, but a ray passes: vertex " << v << " patch " << p;
        }
        if (list && set == &samples) {
          ASSERT_EQ(list->Occluded(vertex.ray_origin, y.position, shooter.surface), exact)
              << "list ray: vertex " << v << " patch " << p;
        }
      }
    t.blocked_rays += blocked;
    t.clear += blocked == 0 && rays > 0;
    t.visible += verdict == Verdict::kVisible;
    t.hidden += verdict == Verdict::kHidden;
  }
  out->Add(t);
}

Tally CheckShots(const Setup& s, CullMode mode, uint32_t stride, bool emitters_only = false) {
  auto culler = MakeShotCuller(mode, s.scene, s.mesh, s.cull, s.embree.get());
  Tally total;
  uint64_t shot = 0;
  for (uint32_t p = 0; p < s.mesh.patches.size(); ++p) {
    const bool emitter =
        s.scene.materials[s.scene.surfaces[s.mesh.patches[p].surface].material].IsEmitter();
    if (emitters_only ? !emitter : (p % stride != 0 && !emitter)) continue;
    CheckShot(s, culler.get(), p, shot++, &total);
    if (::testing::Test::HasFatalFailure()) return total;
  }
  return total;
}

// A room [0, sx] × [0, sy] × [0, h] whose ceiling is cut into four rectangles around a luminaire
// [lx0, lx1] × [ly0, ly1]; `ceiling_drop` lowers the ceiling pieces (a blocker moved into the
// luminaire's shafts), and a partition wall at x = px from y = 0 to py (a T-junction with the
// wall y = 0, standing on the floor, reaching the ceiling) when px > 0; `gap` lifts its foot.
Scene FlushRoom(double ceiling_drop = 0, double px = 0, double py = 0, double gap = 0) {
  SceneBuilder b;
  const uint32_t wall = b.AddMaterial("wall", Rgb(0.6));
  const uint32_t light = b.AddMaterial("light", Rgb(0.8), Rgb(10.0));
  const double sx = 5, sy = 4, h = 2.8, lx0 = 2, lx1 = 3, ly0 = 1.5, ly1 = 2.5;
  b.AddRect(2, 0.0, Vec3(0, 0, 0), Vec3(sx, sy, 0), +1, wall, "floor");
  b.AddRect(0, 0.0, Vec3(0, 0, 0), Vec3(0, sy, h), +1, wall, "west");
  b.AddRect(0, sx, Vec3(sx, 0, 0), Vec3(sx, sy, h), -1, wall, "east");
  b.AddRect(1, 0.0, Vec3(0, 0, 0), Vec3(sx, 0, h), +1, wall, "south");
  b.AddRect(1, sy, Vec3(0, sy, 0), Vec3(sx, sy, h), -1, wall, "north");
  const double c = h - ceiling_drop;
  b.AddRect(2, c, Vec3(0, 0, c), Vec3(sx, ly0, c), -1, wall, "ceiling south");
  b.AddRect(2, c, Vec3(0, ly1, c), Vec3(sx, sy, c), -1, wall, "ceiling north");
  b.AddRect(2, c, Vec3(0, ly0, c), Vec3(lx0, ly1, c), -1, wall, "ceiling west");
  b.AddRect(2, c, Vec3(lx1, ly0, c), Vec3(sx, ly1, c), -1, wall, "ceiling east");
  b.AddRect(2, h, Vec3(lx0, ly0, h), Vec3(lx1, ly1, h), -1, light, "luminaire");
  if (px > 0) {  // a 10 cm partition: two faces and its end
    b.AddRect(0, px, Vec3(px, 0, gap), Vec3(px, py, h), -1, wall, "partition west");
    b.AddRect(0, px + 0.1, Vec3(px + 0.1, 0, gap), Vec3(px + 0.1, py, h), +1, wall,
              "partition east");
    b.AddRect(1, py, Vec3(px, py, gap), Vec3(px + 0.1, py, h), +1, wall, "partition end");
  }
  return b.scene();
}

TEST(ContactCulling, EmptyRoomWithAFlushLuminaireIsDecidedWithoutRays) {
  // Convex: nothing between any two points of it. Walls stand on the floor and meet the
  // ceiling, the ceiling's pieces meet the luminaire and each other along shared edges.
  const auto s = Prepare(FlushRoom(), 0.25, 1.0);
  for (CullMode mode : {CullMode::kPyramids, CullMode::kAll}) {
    const Tally t = CheckShots(*s, mode, 3);
    ASSERT_FALSE(::testing::Test::HasFatalFailure());
    EXPECT_EQ(t.clear, t.facing);  // the room is convex
    EXPECT_EQ(t.hidden, 0u);
    // The only rays left are those grazing the shooter's plane (ε·cosθ within the margin).
    EXPECT_GE(double(t.visible), 0.97 * double(t.facing)) << CullModeName(mode);
  }
}

TEST(ContactCulling, LuminaireShotOfTheBundledContactScenes) {
  // contact-flush-uncut: the ceiling one rectangle under the coplanar luminaire, loaded as the
  // tools load it (the ceiling cut around the luminaire, scene/coplanar_covers.h): decided as the
  // hand-cut room is.
  for (const char* name : {"contact-flush", "contact-flush-uncut", "contact-furnished"}) {
    LoadOptions options;
    options.cut_coplanar_covers = true;
    std::vector<std::string> warnings;
    const auto s = Prepare(
        LoadScene(std::string(BEAMRAD_SOURCE_DIR) + "/scenes/" + name + ".obj", options, &warnings),
        0.25, 1.0);
    const bool flush = std::string(name) != "contact-furnished";
    const Tally t = CheckShots(*s, CullMode::kPyramids, 1, /*emitters_only=*/true);
    ASSERT_FALSE(::testing::Test::HasFatalFailure());
    // Receivers that see all of the luminaire are decided without a ray (walls on the floor, a
    // cut ceiling around it, desks on legs, chairs and shelves on the floor), except the top
    // rows of the walls, whose rays are steeper at the luminaire than contact rule (2) can
    // clear (tanθ ≥ about 11: they may end within the list margin of the ceiling beside it),
    // and, in the furnished room, receivers whose patch's shaft holds a desk or a chair. Before
    // the contact rules every shaft listed the ceiling around the luminaire: none was decided.
    EXPECT_GE(double(t.visible), (flush ? 0.85 : 0.6) * double(t.clear)) << name;
  }
}

TEST(ContactCulling, TJunctionAndPartitionOnTheFloor) {
  // A partition meets the south wall (T-junction) and stands on the floor, west of the
  // luminaire: receivers on its east face and the floor beside it see the luminaire whole.
  const auto s = Prepare(FlushRoom(0, 1.2, 2.0), 0.25, 1.0);
  const Tally t = CheckShots(*s, CullMode::kPyramids, 1, /*emitters_only=*/true);
  ASSERT_FALSE(::testing::Test::HasFatalFailure());
  EXPECT_GT(t.blocked_rays, 0u);  // the partition does hide the room's west end
  // The rest: the top rows of the walls (grazing, as above) and the floor near the partition's
  // end, which is a real candidate for the patches beside it.
  EXPECT_GE(double(t.visible), 0.8 * double(t.clear));
}

TEST(ContactCulling, BlockersMovedOneMillimetreIntoTheShaftAreFound) {
  // The ceiling lowered 1 mm below the luminaire's plane blocks the rays that graze it; a
  // partition whose foot is lifted 1 mm lets light under it. Every verdict still agrees with
  // Embree (CheckShot), and the rays the moved pieces block are there to be found.
  for (const auto& [drop, gap] : {std::pair{0.001, 0.0}, std::pair{0.0, 0.001}}) {
    const auto s = Prepare(FlushRoom(drop, 1.2, 2.0, gap), 0.25, 1.0);
    for (CullMode mode : {CullMode::kBeams, CullMode::kPyramids, CullMode::kAll}) {
      const Tally t = CheckShots(*s, mode, 4);
      ASSERT_FALSE(::testing::Test::HasFatalFailure()) << CullModeName(mode);
      EXPECT_GT(t.blocked_rays, 0u);
      EXPECT_LT(t.clear, t.facing);
    }
  }
}

TEST(ContactCulling, VerdictsOfEveryStageAgreeWithEmbreeOnRandomCubes) {
  const std::string dir = ::testing::TempDir() + "/beamrad_contact_cubes";
  std::filesystem::create_directories(dir);
  GeneratorOptions go;
  go.seed = 5;
  go.cubes = 60;
  GenerateScene("cubes", go, dir + "/cubes.obj");
  const auto s = Prepare(LoadScene(dir + "/cubes.obj"), 1.0, 2.0);
  for (CullMode mode : {CullMode::kBeams, CullMode::kPyramids, CullMode::kAll}) {
    const Tally t = CheckShots(*s, mode, 41);
    ASSERT_FALSE(::testing::Test::HasFatalFailure()) << CullModeName(mode);
    EXPECT_GT(t.hidden, 0u) << CullModeName(mode);
    if (mode != CullMode::kBeams) {
      EXPECT_GT(t.visible, 0u) << CullModeName(mode);
    }
  }
}

TEST(ContactCulling, PieceInAShaftBoundaryPlaneIsSeparatedAndOneMillimetreInIsNot) {
  // A unit source at z = 2 facing down over a unit receiver at z = 0 facing up, both over
  // [1, 2] × [0, 1]. The pyramid culler builds the shaft on the receiver's polygon lifted to the
  // origins' height, so its west face is the plane x = 1 and a fin lying in it passes the strict
  // test; no ray reaches it (contact). The same fin 1 mm inside the shaft blocks rays.
  SceneBuilder b;
  const uint32_t m = b.AddMaterial("m", Rgb(0.5));
  b.AddRect(0, 1.0, Vec3(1, 0.2, 0.5), Vec3(1, 0.8, 1.5), +1, m, "fin in the boundary plane");
  b.AddRect(0, 1.001, Vec3(1.001, 0.2, 0.5), Vec3(1.001, 0.8, 1.5), +1, m, "fin 1 mm in");
  const Scene& scene = b.scene();
  const double eps = RayEpsilonForDiagonal(4.0);
  CandidatePieces pieces;
  pieces.Build(scene, AABB{Vec3(-1), Vec3(3)}, 0, 2e-6 * 7);
  ASSERT_EQ(pieces.size(), 2u);
  const std::vector<Vec3> source = {{1, 0, 2}, {2, 0, 2}, {2, 1, 2}, {1, 1, 2}};
  const std::vector<Vec3> receiver = {{1, 0, 0}, {2, 0, 0}, {2, 1, 0}, {1, 1, 0}};
  // Ray origins as the mesh makes them: ε above, and ε towards the element's centre.
  std::vector<Vec3> lifted, origins;
  for (const Vec3& r : receiver) {
    lifted.push_back(r + Vec3(0, 0, eps));
    origins.push_back(lifted.back() + eps * Normalize(Vec3(1.5, 0.5, 0) - Vec3(r.x, r.y, 0)));
  }
  const std::vector<Vec3> region = SampledRegion(source, EdgeInset(eps));
  const Shaft shaft = BuildPolygonShaft(source, Vec3(0, 0, -1), lifted, Vec3(0, 0, 1), 1e-9, 1e-9);
  ASSERT_TRUE(shaft.valid);
  EXPECT_TRUE(pieces.MayTouch(0, shaft));             // the strict test keeps it
  EXPECT_TRUE(pieces.Separated(0, region, origins));  // contact: no segment reaches it
  EXPECT_TRUE(pieces.MayTouch(1, shaft));
  EXPECT_FALSE(pieces.Separated(1, region, origins));  // inside: a candidate
  // What the rays say: none of them is blocked by the boundary fin; one from the origins' west
  // edge to a sample 3 mm east of the source's west edge crosses the inner fin.
  auto embree = MakeEmbreeVisibility(scene, eps);
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(0, 1);
  for (int k = 0; k < 20000; ++k) {
    const Vec3 o =
        origins[0] + u(rng) * (origins[1] - origins[0]) + u(rng) * (origins[3] - origins[0]);
    // Near the west edges, where the fins are.
    const Vec3 y =
        region[0] + 0.01 * u(rng) * (region[1] - region[0]) + u(rng) * (region[3] - region[0]);
    uint32_t blocker = Visibility::kNoSurface;
    if (embree->OccludedBy(o, y, Visibility::kNoSurface, &blocker)) {
      EXPECT_EQ(blocker, 1u) << "the fin in the boundary plane blocked a ray";
    }
  }
  const Vec3 o(origins[0].x, 0.5, origins[0].z), y(1.003, 0.5, 2.0);
  uint32_t blocker = Visibility::kNoSurface;
  EXPECT_TRUE(embree->OccludedBy(o, y, Visibility::kNoSurface, &blocker));
  EXPECT_EQ(blocker, 1u);
}

// --- the list test's refinement for rays that end within the margin of a piece's plane ----------

// Exact distance from the segment [a, b] to the convex planar polygon `poly` (closed forms: the
// segment crossing the polygon, an end point over it, or the nearest pair of an edge and the
// segment).
double SegmentSegmentDistance(const Vec3& p0, const Vec3& p1, const Vec3& q0, const Vec3& q1) {
  const Vec3 d1 = p1 - p0, d2 = q1 - q0, r = p0 - q0;
  const double a = Dot(d1, d1), e = Dot(d2, d2), f = Dot(d2, r), c = Dot(d1, r), b = Dot(d1, d2);
  const double denom = a * e - b * b;
  double s = denom > 1e-300 ? std::clamp((b * f - c * e) / denom, 0.0, 1.0) : 0.0;
  double t = (b * s + f) / e;
  if (t < 0) {
    t = 0;
    s = std::clamp(-c / a, 0.0, 1.0);
  } else if (t > 1) {
    t = 1;
    s = std::clamp((b - c) / a, 0.0, 1.0);
  }
  return Length((p0 + s * d1) - (q0 + t * d2));
}
double SegmentPolygonDistance(const Vec3& a, const Vec3& b, const std::vector<Vec3>& poly) {
  const Vec3 n = Normalize(Cross(poly[1] - poly[0], poly[2] - poly[0]));
  auto inside = [&](const Vec3& p) {
    for (size_t i = 0; i < poly.size(); ++i)
      if (Dot(Cross(poly[(i + 1) % poly.size()] - poly[i], p - poly[i]), n) < 0) return false;
    return true;
  };
  const double da = Dot(n, a - poly[0]), db = Dot(n, b - poly[0]);
  if ((da <= 0 && db >= 0) || (da >= 0 && db <= 0)) {
    const double t = da == db ? 0.0 : da / (da - db);
    if (inside(a + t * (b - a))) return 0.0;
  }
  double best = INFINITY;
  if (inside(a - da * n)) best = std::min(best, std::fabs(da));
  if (inside(b - db * n)) best = std::min(best, std::fabs(db));
  for (size_t i = 0; i < poly.size(); ++i)
    best = std::min(best, SegmentSegmentDistance(a, b, poly[i], poly[(i + 1) % poly.size()]));
  return best;
}

TEST(ListRefinement, ClearSegmentsAreFartherThanTheGapFromThePiece) {
  // Random convex pieces (rectangles and triangles, any orientation) and segments that end or
  // start near the piece's plane, near its edges and corners, at every slope down to grazing:
  // SegmentClearOfPiece may say "clear" only where the exact distance exceeds the gap.
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1, 1);
  uint64_t clear = 0, near_plane = 0, tried = 0;
  for (int k = 0; k < 200000; ++k) {
    const Vec3 n = Normalize(Vec3(u(rng), u(rng), u(rng)));
    const Vec3 t1 = Normalize(Cross(n, std::fabs(n.x) < 0.9 ? Vec3(1, 0, 0) : Vec3(0, 1, 0)));
    const Vec3 t2 = Cross(n, t1);
    const Vec3 c(u(rng), u(rng), u(rng));
    std::vector<Vec3> poly = {c, c + 1.0 * t1, c + 1.0 * t1 + 0.7 * t2, c + 0.7 * t2};
    if (k % 2) poly.pop_back();
    ListPiece piece;
    ASSERT_TRUE(MakeListPiece(poly, &piece));
    const double gap = 1e-3;
    // An end within a few gaps of the plane, in the plane near an edge (in or out); the other
    // end anywhere, often nearly in the plane (tan θ up to 1e4).
    const double scale = std::pow(10.0, -4 * (0.5 + 0.5 * u(rng)));
    const Vec3 e0 =
        c + (0.5 + 0.8 * u(rng)) * t1 + (0.35 + 0.6 * u(rng)) * t2 + 3 * gap * u(rng) * n;
    const Vec3 e1 = e0 + 2 * u(rng) * t1 + 2 * u(rng) * t2 + (scale * u(rng)) * n;
    const ListSegment s = k % 3 ? ListSegment(e1, e0) : ListSegment(e0, e1);
    ++tried;
    near_plane += SegmentHitsPiece(s, piece, gap) == SegmentHit::kAmbiguous;
    if (!SegmentClearOfPiece(s, piece, gap)) continue;
    ++clear;
    ASSERT_GT(SegmentPolygonDistance(s.a, s.b, poly), gap) << k;
    ASSERT_NE(SegmentHitsPiece(s, piece, gap), SegmentHit::kHit) << k;
  }
  // The configurations are the ambiguous kind often, and the refinement clears many of them.
  EXPECT_GT(near_plane, tried / 10);
  EXPECT_GT(clear, tried / 4);
}

// The display pass's shadow rays from the walls just below a flush luminaire's ceiling (heights
// 0.1 µm to 5 cm, tan θ up to 10^7), to samples spread over the luminaire's sampled region and
// crowded along its inset edges: the list (every piece but the luminaire and the receiver's
// wall) must answer what Embree answers, and must decide nearly all of them itself (before the
// refinement, every ray ending within the margin of the ceiling's plane went to Embree). The
// same with the ceiling lowered 1 mm: it blocks them, and the list finds it.
TEST(ListRefinement, RaysGrazingAFlushCeilingAreDecidedAsEmbreeDecidesThem) {
  for (const double drop : {0.0, 0.001}) {
    const Scene scene = FlushRoom(drop);
    const double eps = RayEpsilon(scene);
    const auto embree = MakeEmbreeVisibility(scene, eps);
    CandidatePieces pieces;
    pieces.Build(scene, scene.Bounds(), 0, ListRayMargin(scene));
    uint32_t luminaire = 0;
    for (uint32_t i = 0; i < scene.surfaces.size(); ++i)
      if (scene.surfaces[i].name == "luminaire") luminaire = i;
    const std::vector<Vec3> region =
        SampledRegion(scene.surfaces[luminaire].polygon, EdgeInset(eps));
    AABB lum;
    for (const Vec3& y : region) lum.Extend(y);
    ListRays rays;
    rays.Configure(&pieces, embree.get(), eps);
    std::mt19937_64 rng(3);
    std::uniform_real_distribution<double> u(0, 1);
    uint64_t count = 0, blocked = 0, plain_ambiguous = 0, steep = 0, steep_embree = 0;
    for (uint32_t wall = 0; wall < scene.surfaces.size(); ++wall) {
      const Surface& w = scene.surfaces[wall];
      if (w.name != "east" && w.name != "north" && w.name != "west" && w.name != "south") continue;
      std::vector<uint32_t> list;
      for (uint32_t id = 0; id < pieces.size(); ++id)
        if (pieces[id].surface != wall && pieces[id].surface != luminaire) list.push_back(id);
      for (int k = 0; k < 4000; ++k) {
        const double h = std::pow(10.0, -7 + 5.7 * u(rng));  // below the ceiling
        const double along = 0.01 + 0.98 * u(rng);
        Vec3 x = w.name == "east" || w.name == "west" ? Vec3(w.polygon[0].x, 4 * along, 0)
                                                      : Vec3(5 * along, w.polygon[0].y, 0);
        x.z = 2.8 - drop - h;
        const Vec3 origin = x + eps * w.normal;
        Vec3 y(lum.lo.x + (lum.hi.x - lum.lo.x) * u(rng), lum.lo.y + (lum.hi.y - lum.lo.y) * u(rng),
               2.8);
        if (k % 2) {  // within 1 cm of one of the inset edges
          const double in = 0.01 * u(rng);
          switch (k / 2 % 4) {
            case 0:
              y.x = lum.lo.x + in;
              break;
            case 1:
              y.x = lum.hi.x - in;
              break;
            case 2:
              y.y = lum.lo.y + in;
              break;
            default:
              y.y = lum.hi.y - in;
              break;
          }
        }
        const uint64_t before = rays.embree_rays_;
        rays.BeginReceiver(&list);
        const bool mine = rays.Occluded(origin, y, luminaire);
        const bool exact = embree->Occluded(origin, y, luminaire);
        ASSERT_EQ(mine, exact) << "drop " << drop << " from " << origin.x << " " << origin.y << " "
                               << origin.z << " to " << y.x << " " << y.y;
        ++count;
        blocked += exact;
        const double len = Length(y - origin);
        const ListSegment seg(origin, origin + (1 - eps / len) * (y - origin), len - eps);
        bool any = false;
        for (uint32_t id : list)
          any |= SegmentHitsPiece(seg, pieces[id].test, pieces.margin()) == SegmentHit::kAmbiguous;
        plain_ambiguous += any;
        if (h > 1e-3) {
          ++steep;
          steep_embree += rays.embree_rays_ - before;
        }
      }
    }
    std::printf(
        "drop %g: %llu rays, %llu blocked, %llu ambiguous plain, %llu to Embree; h > 1 mm: %llu, "
        "%llu to Embree\n",
        drop, (unsigned long long)count, (unsigned long long)blocked,
        (unsigned long long)plain_ambiguous, (unsigned long long)rays.embree_rays_,
        (unsigned long long)steep, (unsigned long long)steep_embree);
    if (drop == 0) {
      EXPECT_GT(plain_ambiguous, count / 2);
      // Rays from within the margin of the ceiling go to Embree (near their origin they run
      // within it of the ceiling piece over the wall; Embree finds some of them blocked, a float
      // artefact in this convex room that the list must and does reproduce); of the rest, only
      // those passing within the margin of a ceiling piece (samples crowded at the inset edges).
      EXPECT_LT(steep_embree, steep / 5);
    } else {
      EXPECT_GT(blocked, count / 2);
    }
  }
}

}  // namespace
}  // namespace beamrad
