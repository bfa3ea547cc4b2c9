// tests/io/scenes_test.cpp — sanity of the committed scenes (scenes/*.obj, *.mtl).
//
// A deliberately trivial OBJ/MTL line parser (v, f, g, usemtl, mtllib, newmtl,
// Kd, Ke), independent of beamrad's scene readers, so that the data can be
// checked on its own: planar convex faces, materials defined, emitters that
// emit, and every face's front towards the air (rays cast from each face's
// front must first meet the front of another face, or leave the scene).
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "beams/math.h"
#include "util/rgb.h"

namespace beamrad {
namespace {

struct ObjFace {
  std::vector<Vec3> polygon;
  std::string group;
  std::string material;
  int line = 0;
};

struct ObjMaterial {
  Rgb kd{-1.0};
  Rgb ke{0.0};
};

struct ObjScene {
  std::vector<Vec3> vertices;
  std::vector<ObjFace> faces;
  std::map<std::string, ObjMaterial> materials;
  std::vector<std::string> comments;
};

std::map<std::string, ObjMaterial> ParseMtl(const std::string& path) {
  std::ifstream in(path);
  EXPECT_TRUE(in.good()) << path;
  std::map<std::string, ObjMaterial> out;
  std::string line, current;
  while (std::getline(in, line)) {
    std::istringstream ss(line);
    std::string key;
    ss >> key;
    if (key == "newmtl") {
      ss >> current;
      out[current];
    } else if (key == "Kd" || key == "Ke") {
      Rgb v;
      ss >> v.r >> v.g >> v.b;
      EXPECT_FALSE(ss.fail()) << path << ": " << line;
      EXPECT_FALSE(current.empty()) << path << ": " << key << " before newmtl";
      (key == "Kd" ? out[current].kd : out[current].ke) = v;
    }
  }
  return out;
}

ObjScene ParseObj(const std::string& path) {
  std::ifstream in(path);
  EXPECT_TRUE(in.good()) << path;
  ObjScene scene;
  std::string line, group, material;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    std::istringstream ss(line);
    std::string key;
    ss >> key;
    if (key.empty()) continue;
    if (key[0] == '#') {
      scene.comments.push_back(line);
    } else if (key == "v") {
      Vec3 v;
      ss >> v.x >> v.y >> v.z;
      EXPECT_FALSE(ss.fail()) << path << ":" << number;
      scene.vertices.push_back(v);
    } else if (key == "f") {
      ObjFace face{{}, group, material, number};
      std::string token;
      while (ss >> token) {
        long index = std::stol(token.substr(0, token.find('/')));
        if (index < 0) index += long(scene.vertices.size()) + 1;
        EXPECT_TRUE(index >= 1 && index <= long(scene.vertices.size())) << path << ":" << number;
        if (index >= 1 && index <= long(scene.vertices.size())) {
          face.polygon.push_back(scene.vertices[index - 1]);
        }
      }
      scene.faces.push_back(face);
    } else if (key == "g") {
      ss >> group;
    } else if (key == "usemtl") {
      ss >> material;
    } else if (key == "mtllib") {
      std::string lib;
      ss >> lib;
      const std::string dir = path.substr(0, path.rfind('/') + 1);
      scene.materials = ParseMtl(dir + lib);
    } else {
      ADD_FAILURE() << path << ":" << number << ": unexpected '" << key << "'";
    }
  }
  return scene;
}

// Möller–Trumbore against a convex polygon's fan; returns the distance or -1.
double RayHitsPolygon(const Vec3& origin, const Vec3& dir, const std::vector<Vec3>& poly) {
  double best = -1;
  for (size_t i = 1; i + 1 < poly.size(); ++i) {
    const Vec3 e1 = poly[i] - poly[0], e2 = poly[i + 1] - poly[0];
    const Vec3 p = Cross(dir, e2);
    const double det = Dot(e1, p);
    if (std::abs(det) < 1e-14) continue;
    const Vec3 s = origin - poly[0];
    const double u = Dot(s, p) / det;
    const Vec3 q = Cross(s, e1);
    const double v = Dot(dir, q) / det;
    const double t = Dot(e2, q) / det;
    if (u >= 0 && v >= 0 && u + v <= 1 && t > 1e-9 && (best < 0 || t < best)) best = t;
  }
  return best;
}

bool IsEmitter(const ObjScene& scene, const ObjFace& face) {
  auto it = scene.materials.find(face.material);
  return it != scene.materials.end() && Luminance709(it->second.ke) > 0;
}

// Checks every property the scene readers and the solver rely on.
void CheckScene(const ObjScene& scene, const std::string& name, const std::string& emitter_group) {
  ASSERT_FALSE(scene.faces.empty()) << name;
  ASSERT_FALSE(scene.materials.empty()) << name << ": no materials";
  std::set<std::string> emitting_materials;
  for (const auto& [material, m] : scene.materials) {
    for (int c = 0; c < 3; ++c) {
      EXPECT_TRUE(m.kd[c] >= 0 && m.kd[c] <= 1) << name << ": Kd of " << material;
      EXPECT_GE(m.ke[c], 0) << name << ": Ke of " << material;
    }
    if (Luminance709(m.ke) > 0) emitting_materials.insert(material);
  }
  std::set<std::string> emitter_group_materials;
  for (const ObjFace& f : scene.faces) {
    const std::string where = name + ":" + std::to_string(f.line);
    ASSERT_GE(f.polygon.size(), 3u) << where;
    EXPECT_TRUE(scene.materials.count(f.material)) << where << ": undefined " << f.material;
    EXPECT_FALSE(f.group.empty()) << where << ": face outside a group";
    if (f.group == emitter_group) emitter_group_materials.insert(f.material);

    const Vec3 newell = NewellNormal(f.polygon);
    ASSERT_GT(Length(newell), 1e-9) << where << ": degenerate";
    const Vec3 n = Normalize(newell);
    const Vec3 c = PolygonCentroidOfVertices(f.polygon);
    for (const Vec3& p : f.polygon) {
      EXPECT_LT(std::abs(Dot(n, p - c)), 1e-6) << where << ": not planar";
    }
    for (size_t i = 0; i < f.polygon.size(); ++i) {
      const Vec3& a = f.polygon[i];
      const Vec3& b = f.polygon[(i + 1) % f.polygon.size()];
      const Vec3& d = f.polygon[(i + 2) % f.polygon.size()];
      EXPECT_GT(Dot(Cross(b - a, d - b), n), 0) << where << ": not strictly convex at vertex " << i;
    }
  }
  EXPECT_FALSE(emitter_group_materials.empty()) << name << ": no group '" << emitter_group << "'";
  EXPECT_EQ(emitting_materials, emitter_group_materials)
      << name << ": the emitter group's materials must be exactly the emitting ones";

  // Orientation: from points on each face's front, along its normal, the first
  // face met must be met from its front. The one exception is the back of a
  // (single-sided) emitter hung just below a ceiling.
  int rays = 0;
  for (const ObjFace& f : scene.faces) {
    const Vec3 n = Normalize(NewellNormal(f.polygon));
    const Vec3 c = PolygonCentroidOfVertices(f.polygon);
    std::vector<Vec3> starts = {c};
    for (const Vec3& p : f.polygon) starts.push_back(c + 0.7 * (p - c));
    for (const Vec3& start : starts) {
      const Vec3 origin = start + 1e-7 * n;
      double nearest = -1;
      const ObjFace* hit = nullptr;
      for (const ObjFace& g : scene.faces) {
        if (&g == &f) continue;
        const double t = RayHitsPolygon(origin, n, g.polygon);
        if (t > 0 && (nearest < 0 || t < nearest)) {
          nearest = t;
          hit = &g;
        }
      }
      ++rays;
      if (!hit) continue;  // leaves the scene (the Cornell box's open side)
      const bool from_front = Dot(NewellNormal(hit->polygon), n) < 0;
      EXPECT_TRUE(from_front || IsEmitter(scene, *hit))
          << name << ":" << f.line << " (" << f.group << ") looks at the back of " << name << ":"
          << hit->line << " (" << hit->group << ")";
    }
  }
  EXPECT_GT(rays, 0);
}

// "# camera: ex,ey,ez,tx,ty,tz"
bool FindCamera(const ObjScene& scene, Vec3* eye, Vec3* target) {
  for (const std::string& comment : scene.comments) {
    const size_t at = comment.find("# camera:");
    if (at != 0) continue;
    std::string values = comment.substr(9);
    for (char& ch : values) {
      if (ch == ',') ch = ' ';
    }
    std::istringstream ss(values);
    ss >> eye->x >> eye->y >> eye->z >> target->x >> target->y >> target->z;
    return !ss.fail();
  }
  return false;
}

const std::string kScenes = std::string(BEAMRAD_SOURCE_DIR) + "/scenes/";

TEST(Scenes, ContactScenesAreWellFormed) {
  for (const char* name : {"contact-flush.obj", "contact-lowered.obj", "contact-flush-uncut.obj",
                           "contact-furnished.obj"}) {
    const ObjScene scene = ParseObj(kScenes + name);
    CheckScene(scene, name, "luminaire");
  }
}

TEST(Scenes, OfficeIsWellFormed) {
  const ObjScene scene = ParseObj(kScenes + "office.obj");
  CheckScene(scene, "office.obj", "luminaire");
  EXPECT_LT(scene.faces.size(), 150u);
  std::set<std::string> groups;
  for (const ObjFace& f : scene.faces) groups.insert(f.group);
  EXPECT_EQ(groups, (std::set<std::string>{"ceiling", "desk", "door_reveal", "floor", "luminaire",
                                           "walls"}));
  AABB box;
  for (const Vec3& v : scene.vertices) box.Extend(v);
  EXPECT_NEAR(box.lo.z, 0.0, 1e-12);
  EXPECT_NEAR(box.hi.z, 2.8, 1e-12);
  EXPECT_NEAR(box.Extent().y, 3.5, 1e-12);
  EXPECT_NEAR(box.Extent().x, 4.0 + 0.15 + 3.0, 1e-12);

  // Floors face up, ceilings and the luminaire down, the luminaire 1 cm below the ceiling.
  for (const ObjFace& f : scene.faces) {
    const Vec3 n = Normalize(NewellNormal(f.polygon));
    if (f.group == "floor") {
      EXPECT_NEAR(n.z, 1.0, 1e-12) << f.line;
    }
    if (f.group == "ceiling") {
      EXPECT_NEAR(n.z, -1.0, 1e-12) << f.line;
    }
    if (f.group == "luminaire") {
      EXPECT_NEAR(n.z, -1.0, 1e-12) << f.line;
      for (const Vec3& p : f.polygon) EXPECT_NEAR(p.z, 2.79, 1e-12);
      EXPECT_NEAR(PolygonArea(f.polygon), 1.2 * 0.3, 1e-9);
    }
  }

  Vec3 eye, target;
  ASSERT_TRUE(FindCamera(scene, &eye, &target)) << "no '# camera:' comment";
  EXPECT_TRUE(eye.x > 0 && eye.x < 4 && eye.y > 0 && eye.y < 3.5 && eye.z > 0 && eye.z < 2.8)
      << "the default camera must stand inside the office";
  EXPECT_GT(Length(target - eye), 1.0);
}

// Direct illuminance on the desk from the luminaire (Lambert's contour
// integral, point to polygon): the documented ~300 lx direct, which with
// interreflection gives the intended 300–500 lx.
TEST(Scenes, OfficeDeskGetsOfficeIlluminance) {
  const ObjScene scene = ParseObj(kScenes + "office.obj");
  const Vec3 desk(2.0, 1.5, 0.74);
  double lux = 0;
  for (const ObjFace& f : scene.faces) {
    if (!IsEmitter(scene, f)) continue;
    double form_factor = 0;
    const size_t n = f.polygon.size();
    for (size_t i = 0; i < n; ++i) {
      const Vec3 a = f.polygon[i] - desk, b = f.polygon[(i + 1) % n] - desk;
      const double gamma = std::acos(std::clamp(Dot(a, b) / (Length(a) * Length(b)), -1.0, 1.0));
      form_factor += gamma * Normalize(Cross(a, b)).z;
    }
    form_factor = std::abs(form_factor) / (2 * M_PI);
    EXPECT_NEAR(form_factor, 0.0257, 5e-4);
    const Rgb exitance = M_PI * scene.materials.at(f.material).ke;
    lux += IlluminanceLux(exitance * form_factor);
  }
  EXPECT_GT(lux, 250);
  EXPECT_LT(lux, 450);
}

TEST(Scenes, CornellBoxIsWellFormed) {
  const ObjScene scene = ParseObj(kScenes + "cornell-box.obj");
  CheckScene(scene, "cornell-box.obj", "light");
  EXPECT_EQ(scene.faces.size(), 17u);
  AABB box;
  for (const Vec3& v : scene.vertices) box.Extend(v);
  EXPECT_NEAR(box.lo.x, 0.0, 1e-12);
  EXPECT_NEAR(box.hi.x, 0.556, 1e-12);
  EXPECT_NEAR(box.lo.y, -0.5592, 1e-12);
  EXPECT_NEAR(box.hi.y, 0.0, 1e-12);
  EXPECT_NEAR(box.hi.z, 0.5488, 1e-12);
  // The reflectances and emission of the common renderers' version.
  EXPECT_EQ(scene.materials.at("white").kd, Rgb(0.725, 0.71, 0.68));
  EXPECT_EQ(scene.materials.at("red").kd, Rgb(0.63, 0.065, 0.05));
  EXPECT_EQ(scene.materials.at("green").kd, Rgb(0.14, 0.45, 0.091));
  EXPECT_EQ(scene.materials.at("light").ke, Rgb(17, 12, 4));
  for (const ObjFace& f : scene.faces) {
    const Vec3 n = Normalize(NewellNormal(f.polygon));
    if (f.group == "light") {
      EXPECT_NEAR(n.z, -1.0, 1e-12);
      for (const Vec3& p : f.polygon) EXPECT_NEAR(p.z, 0.5478, 1e-12);  // 1 mm below the ceiling
      EXPECT_NEAR(PolygonArea(f.polygon), 0.130 * 0.105, 1e-12);
    }
    if (f.group == "left_wall") {
      EXPECT_LT(n.x, -0.99) << "red wall at x = 0.556 faces -x";
    }
    if (f.group == "right_wall") {
      EXPECT_NEAR(n.x, 1.0, 1e-12) << "green wall at x = 0 faces +x";
    }
  }
  Vec3 eye, target;
  ASSERT_TRUE(FindCamera(scene, &eye, &target));
  EXPECT_EQ(eye, Vec3(0.278, 0.8, 0.273));
}

}  // namespace
}  // namespace beamrad
