// radiosity/io/mgf/mgf_internal.h — what the files of the MGF reader share: the
// contexts, transforms and statements, and the Reader class whose members they
// define (mgf_reader.cpp: files, includes, dispatch; mgf_contexts.cpp: v, c, m
// and the colour and material entities; mgf_transform.cpp: xf; mgf_faces.cpp:
// f and the polygons; mgf_primitives.cpp: sph, cyl, cone, ring, torus, prism).
// Not a public interface: included only by the files of io/mgf/.
#pragma once

#include <cstddef>
#include <cstdint>
#include <glm/glm.hpp>
#include <map>
#include <memory>
#include <string>
#include <tuple>
#include <unordered_map>
#include <vector>

#include "beams/math.h"
#include "io/mgf/mgf_reader.h"
#include "io/scene_io.h"
#include "scene/scene.h"

namespace beamrad::mgf_internal {

inline constexpr double kLumensPerWatt = 179.0;
inline constexpr double kMaxEmittance = 1e12;  ///< lm/m²: ed above is an error

/// "%g".
std::string Num(double v);

// --- contexts -----------------------------------------------------------------

struct Chromaticity {
  double x = 1.0 / 3.0, y = 1.0 / 3.0;  ///< MGF's neutral grey
};

struct MgfVertex {
  Vec3 p{0.0};
  Vec3 n{0.0};  ///< (0, 0, 0): none
};

struct MgfColour {
  Chromaticity xy;
};

struct MgfMaterial {
  double rd = 0;
  Chromaticity rd_colour;
  double ed = 0;
  Chromaticity ed_colour;
  int sides = 2;         ///< `sides 1|2`; MGF's default is two-sided
  bool pristine = true;  ///< the unnamed default, unmodified
  int engine = -1;       ///< Scene::materials index of these values; -1: not made yet
};

/// The named contexts of one kind plus the unnamed one ("Entities and Contexts").
/// unordered_map keeps element addresses on insertion, so `current` stays valid.
template <class T>
struct Contexts {
  T unnamed;
  std::unordered_map<std::string, T> named;
  T* current = &unnamed;
  std::string current_name;  ///< empty: the unnamed context

  Contexts() = default;
  Contexts(const Contexts&) = delete;
  Contexts& operator=(const Contexts&) = delete;
};

// --- transforms ---------------------------------------------------------------

/// The arguments between two -a / -i options ("Arrays").
struct XfSegment {
  long count = 1;      ///< -i N: applied N times; -a N: N instances
  bool array = false;  ///< from -a
  glm::dmat4 m{1.0};   ///< the segment's arguments, composed in order
};

struct Xform {
  std::vector<XfSegment> segments;
  std::vector<long> index;        ///< current instance of each array segment
  std::vector<glm::dmat4> power;  ///< segments[s].m ^ (index[s], or count for -i)

  /// Call once the segments are complete.
  void Start();
  /// The transform of the current instance: segments act in order.
  glm::dmat4 Instance() const;
  /// Advances to the next array instance; false after the last. One product
  /// per step (recomputing m^k for instance k made an N-instance array cost N²).
  bool Next();
};

/// One open transform context: an xf entity or an include's transform.
struct XfFrame {
  Xform xform;
  glm::dmat4 world{1.0};  ///< file → MGF world, this frame's instance included
  bool mirrored = false;  ///< det(world) < 0
  size_t restart = 0;     ///< statement index of the xf (arrays re-read after it)
  int line = 0;
};

// --- the reader -----------------------------------------------------------------

struct Statement {
  int line = 0;  ///< first physical line
  std::vector<std::string> tok;
};
using Statements = std::vector<Statement>;

class Reader {
 public:
  Reader(const LoadOptions& options, const MgfOptions& mgf, Scene* scene, LoadWarnings* warnings)
      : options_(options),
        scene_(scene),
        warnings_(warnings),
        segments_(MgfCircleSegments(mgf.chord_tolerance)),
        mgf_(mgf),
        first_surface_(scene->surfaces.size()) {
    xf_.emplace_back();
  }

  void ReadTop(const std::string& path);
  /// After ReadTop: InputError at the first rejected statement's file:line (Reject), naming
  /// every one; none: nothing.
  void ThrowRejected() const;

 private:
  struct FileFrame {
    std::string path;       ///< as named (for messages)
    std::string canonical;  ///< for include cycles
    int line = 0;           ///< the statement being read
    size_t xf_base = 0;     ///< xf_ depth when the file began
  };

  // --- messages (mgf_reader.cpp) ---
  std::string Where() const {
    return files_.back().path + ":" + std::to_string(files_.back().line);
  }
  [[noreturn]] void Fail(const std::string& message) const;
  /// A value error after which reading can go on (a reflectance out of range, a sphere of
  /// radius zero, …): recorded, the statement skipped; ThrowRejected reports them all at the
  /// end in one error, so a user fixes every such line in one run, not one line a run.
  void Reject(const std::string& message);
  std::string IncludeChain() const;
  void Warn(const std::string& what) { warnings_->Add(what, Where()); }

  // --- arguments (mgf_reader.cpp) ---
  void ExpectArgs(const Statement& s, size_t lo, size_t hi, const char* usage) const;
  double Number(const Statement& s, size_t i) const;
  Vec3 Number3(const Statement& s, size_t i) const {
    return Vec3(Number(s, i), Number(s, i + 1), Number(s, i + 2));
  }
  const MgfVertex& Vertex(const std::string& id) const;

  // --- files (mgf_reader.cpp) ---
  std::shared_ptr<const Statements> Load(const std::string& path, const std::string& canonical);
  void ReadFile(const std::string& path, const std::string& canonical);
  void Include(const Statement& s);
  // `ies file [-m f] [xform]`: one LuminairePlacement per transform instance.
  void Luminaire(const Statement& s);
  void Object(const Statement& s);
  void Execute(const Statements& statements, size_t* k);

  // --- transforms (mgf_transform.cpp) ---
  Xform ParseXform(const Statement& s, size_t first) const;
  void Transform(const Statements& statements, size_t* k);

  // --- contexts (mgf_contexts.cpp) ---
  template <class T>
  void Select(Contexts<T>* ctx, const Statement& s, const std::string& kind);
  MgfMaterial& ChangeMaterial();
  /// mgflib's rule (c_hcolor, "cxy"): x ≥ 0, y ≥ 0, x + y ≤ 1. y = 0 is legal
  /// but names no luminance, so no colour (XYZ = (x/y, 1, …) diverges): it is
  /// read as MGF's neutral grey, one counted warning (README, "MGF").
  Chromaticity CheckedXy(double x, double y);
  void Colour(const Statement& s);
  void MaterialValue(const Statement& s);
  /// Scene::materials index of the current material's present values.
  uint32_t CurrentMaterial();

  // --- faces (mgf_faces.cpp) ---
  /// Adds one polygon given in file coordinates under the current transform.
  /// `face`: an f entity (may have seams); otherwise a generated facet.
  void AddPolygon(const std::vector<Vec3>& local, bool face);
  void AddSurface(Surface&& s);
  void Face(const Statement& s);

  // --- primitives (mgf_primitives.cpp) ---
  /// Circle of radius r around `centre` in the plane spanned by (u, w), n points.
  std::vector<Vec3> Circle(const Vec3& centre, const Vec3& u, const Vec3& w, double r) const;
  /// cone / cyl: the open lateral surface between two circles ("Other Details").
  void Cone(const Vec3& p1, double r1, const Vec3& p2, double r2);
  void Sphere(const Vec3& c, double r);
  void Ring(const MgfVertex& centre, const std::string& id, double rmin, double rmax);
  void Torus(const MgfVertex& centre, const std::string& id, double rmin, double rmax);
  void Prism(const Statement& s);

  const LoadOptions& options_;
  Scene* scene_;
  LoadWarnings* warnings_;
  const int segments_;
  const MgfOptions mgf_;
  const size_t first_surface_;  ///< scene surfaces before this file
  size_t executed_ = 0;         ///< statements executed, re-reads and includes counted
  std::vector<FileFrame> files_;
  struct Rejected {
    std::string path;  ///< as named
    int line = 0;
    std::string message;  ///< with the include chain
  };
  std::vector<Rejected> rejected_;
  std::vector<XfFrame> xf_;  ///< [0]: the identity
  std::map<std::string, std::shared_ptr<const Statements>> cache_;
  Contexts<MgfVertex> vertices_;
  Contexts<MgfColour> colours_;
  Contexts<MgfMaterial> materials_;
  std::vector<std::string> objects_;
  std::string object_name_;
  std::map<std::tuple<std::string, double, double, double, double, double, double, bool>, uint32_t>
      engine_materials_;
};

}  // namespace beamrad::mgf_internal
