// radiosity/io/scene_io.h — loading a scene file into a Scene.
//
// LoadScene dispatches on the file extension (case-insensitive):
//   .obj  Wavefront OBJ + MTL (obj_reader.h): Kd = reflectance, Ke = radiance;
//   .ply  Stanford PLY, ASCII or binary (ply_reader.h): colours = reflectance,
//         emitters from --emit rules;
//   .off  Object File Format, incl. COFF (ply_reader.h), like PLY;
//   .mgf  MGF 2.0 (mgf/mgf_reader.h): rd = reflectance, ed = emittance, sides;
//   anything else → InputError.
//
// Frame: file coordinates p are mapped to scene metres, +Z up, by
//   p' = R_up · (scale · p), with R_up the proper rotation taking the file's up
//   axis to +Z (handedness and therefore face orientation are kept):
//     up "z":  (x, y, z) → ( x,  y,  z)      up "-z": (x, y, z) → ( x, -y, -z)
//     up "y":  (x, y, z) → ( x, -z,  y)      up "-y": (x, y, z) → ( x,  z, -y)
//     up "x":  (x, y, z) → (-z,  y,  x)      up "-x": (x, y, z) → ( z,  y, -x)
//   ("y" is the usual Y-up OBJ convention, the same mapping as Blender's OBJ import.)
//
// After reading, every face is finished (polygon.h: merged duplicate vertices,
// normal, area, planarity, triangulation) with the scene epsilon
// ε = max(1e-6 × bounding-box diagonal, 1e-9 m) (the formula of SceneEpsilon,
// mesh.h). Degenerate faces, and duplicate faces (the vertices of an earlier
// kept face in the same cyclic order; the reversed face, a two-sided sheet, is
// kept), are dropped and counted; each kind of recoverable oddity is printed
// ONCE to stderr with its count, e.g.
//   beamrad: warning: room.obj: dropped 3 zero-area faces (first at room.obj:12)
// and Scene::warnings holds the total count.
//
// Sides (scene.h "Sides"): OBJ, PLY and OFF surfaces are one-sided, MGF ones
// two-sided unless their material says `sides 1`. LoadOptions::two_sided makes
// every material without emission two-sided (an MGF `sides 1` included); emitters
// keep their format's rule (OBJ/PLY/OFF: they emit from the front only, as a
// luminaire or sky panel modelled as one face does). LoadOptions::one_sided makes
// every surface one-sided (MGF's sides ignored: beamrad before #19). Then
// AddBackSides makes the two-sided surfaces into two, the backs appended after
// the input's surfaces. Errors: InputError ("file:line:
// what", exit 1) for malformed input, a vertex beyond ±kMaxCoordinate metres
// (after --scale) or a scene left without surfaces; UsageError (exit 2) for
// bad LoadOptions or --emit syntax.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "beams/math.h"
#include "scene/scene.h"

namespace beamrad {

/// Largest coordinate magnitude of a scene vertex, metres: beyond it areas and
/// the scene epsilon would overflow (a wrong --scale, or junk).
inline constexpr double kMaxCoordinate = 1e9;

/// `--emit SELECTOR=KE` for formats without materials (PLY, OFF): faces the
/// selector picks emit radiance KE (W·sr⁻¹·m⁻² per channel). Grammar:
///   RULE     := SELECTOR '=' KE            (split at the last '=')
///   SELECTOR := '#' RRGGBB                 face colour equal to this 8-bit colour
///             | AXIS OP NUMBER             face centroid (vertex average, scene
///                                          metres after --scale/--up) compared,
///                                          AXIS ∈ {x, y, z}, OP ∈ {>, >=, <, <=}
///   KE       := R ',' G ',' B | V          non-negative, finite, not all zero;
///                                          a single V means V,V,V
/// Examples: "#ffffff=17,12,4", "z>2.9=10". The face colour is the face's own
/// colour if the file has face colours, else the rounded mean of its vertex
/// colours; a face without colour never matches a colour selector. The first
/// matching rule wins; a rule that matches no face is a counted warning.
struct EmitterRule {
  enum class Kind { kColour, kCoordinate };
  enum class Op { kGreater, kGreaterEqual, kLess, kLessEqual };
  Kind kind = Kind::kColour;
  std::array<uint8_t, 3> colour{{0, 0, 0}};  ///< kColour
  int axis = 2;                              ///< kCoordinate: 0 = x, 1 = y, 2 = z
  Op op = Op::kGreater;                      ///< kCoordinate
  double threshold = 0;                      ///< kCoordinate, metres
  Rgb emission{0.0};                         ///< Ke, W·sr⁻¹·m⁻²
  std::string text;                          ///< the rule as given, for messages

  /// `colour` is null for a face without colour.
  bool Matches(const Vec3& centroid, const std::array<uint8_t, 3>* face_colour) const;
};

/// Parses one --emit rule (grammar above); throws UsageError naming the rule.
EmitterRule ParseEmitterRule(const std::string& text);

struct LoadOptions {
  double scale = 1.0;                 ///< file units → metres; must be finite and > 0
  std::string up = "z";               ///< the file's up axis: "x", "y", "z", "-x", "-y" or "-z"
  std::vector<EmitterRule> emitters;  ///< PLY/OFF only
  bool two_sided = false;             ///< --two-sided: every material without emission two-sided
  bool one_sided = false;  ///< --one-sided: every surface one-sided (MGF's sides ignored)
  /// Cut every surface around the smaller coplanar surfaces lying on it (scene/coplanar_covers.h,
  /// CutCoplanarCovers; a warning says how many). The command-line tools do (solve_pipeline.cpp);
  /// off, the file's faces come back as read and the mesher drops the covered patches instead.
  bool cut_coplanar_covers = false;
};

/// Throws UsageError for a bad scale or up axis, or both two_sided and one_sided.
void ValidateLoadOptions(const LoadOptions& options);

/// File coordinates → scene metres (+Z up): R_up · (scale · p), see above.
Vec3 ToSceneFrame(const LoadOptions& options, const Vec3& p);

/// Counted warnings of one load, one entry per kind, in first-seen order.
class LoadWarnings {
 public:
  /// `what` contains "{count}", replaced by the count when printed, e.g.
  /// "dropped {count} zero-area faces"; `where` ("file:line") of the first occurrence.
  void Add(const std::string& what, const std::string& where, int count = 1);
  int Total() const;
  /// "beamrad: warning: FILE: <what with count> (first at WHERE)", one per kind.
  std::vector<std::string> Lines(const std::string& file) const;

 private:
  struct Entry {
    std::string what;
    std::string first_where;
    int count = 0;
  };
  std::vector<Entry> entries_;
};

/// Loads and finishes a scene; prints the warning lines to stderr.
Scene LoadScene(const std::string& path, const LoadOptions& options = LoadOptions());
/// Same, but hands the warning lines back instead of printing them (null: print).
Scene LoadScene(const std::string& path, const LoadOptions& options,
                std::vector<std::string>* warning_lines);

}  // namespace beamrad
