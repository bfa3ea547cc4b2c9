// radiosity/io/mgf/mgf_reader.cpp — MGF scenes: Greg Ward's Materials and Geometry
// Format, the MGF specification 2.0 (section names below are that
// file's headings).
//
// Reads, per the entity table of "Hierarchical Contexts":
//   v p n          named vertex contexts; normals orient ring and torus and are
//                  otherwise unused (beamrad's surfaces are flat);
//   c cxy cspec cct cmix   named colour contexts (a chromaticity);
//   m rd ed        named material contexts; rd and ed take the colour current
//                  at their statement;
//   f              polygons, one Surface each, faces with holes by seams;
//   sph cyl cone ring torus prism   tessellated into planar facets;
//   o              object names (hierarchical): Surface::name = "a/b/c";
//   xf             transforms, nested, with arrays (-a) and repeats (-i);
//   i              includes, relative to the including file, with a transform.
// Ignored, one counted warning per kind: rs, ts (specular), td (diffuse
// transmission: surfaces are opaque), ir, sides (surfaces are one-sided here,
// README "Units and conventions"), unknown entities.
//   ies file [-m f] [xform]   a photometric luminaire (luminaires.h): the file
//                  relative to this one, -m its multiplier (≥ 0), the
//                  transform (arrays give one luminaire per instance) places
//                  the luminaire frame of the MGF IES notes (photometric centre
//                  at the origin, X along 0–180°, Y along 90–270°, Z up) into
//                  the scene: Scene::luminaires. The photometric file is read
//                  when the solve starts; its MGF geometry (GEOM=) is not.
//
// Lengths ("Other Details"): metres, Z up; LoadOptions::scale and ::up apply
// after the file's own transforms, as for the other readers.
//
// Colour → linear RGB. An MGF colour is a chromaticity only ("Color in this
// system does not include intensity"). (x, y) → XYZ = (x/y, 1, (1−x−y)/y) →
// RGB by the inverse of the RGB→XYZ matrix of Radiance's primaries
// R (0.640, 0.330), G (0.290, 0.600), B (0.150, 0.060) with the equal-energy
// white (1/3, 1/3): Rec. 709 red and blue, a green 0.01 from Rec. 709's, and
// the white of MGF's neutral grey. Its luminance row is (0.265, 0.670, 0.065),
// the weights of beamrad's lux (IlluminanceLux, beams/math.h), so lumens in
// the file are lumens in the output, and MGF's neutral (1/3, 1/3) is
// R = G = B (sRGB's D65 white would tint it pink). Negative channels
// (chromaticities outside the gamut) are set to 0, counted; the result is
// scaled to luminance 1 with beamrad's weights. cspec and cct go through CIE
// 1931 XYZ with the multi-lobe fit of the colour-matching functions by Wyman,
// Sloan & Shirley (JCGT 2(2), 2013), 1 nm steps over 380–780 nm; cmix adds the
// colours' XYZ with Y = the weights ("the mixing coefficients are in effect
// relative luminances").
//
// rd (diffuse reflectance, photometric, at normal incidence) with its colour c:
//   ρ = rd · rgb(c) per channel, clamped to [0, 1] (counted),
// whose luminance is rd unless clamped (a saturated colour with a high rd).
//
// ed (diffuse emittance in lumens/m², "emittance, not exitance": the light the
// surface emits itself, "Other Details") with its colour c. With 179 lm/W, the
// luminous efficacy beamrad's lux uses, the emitted exitance π·Ke must have
// luminance ed / 179 W/m², so
//   Ke = ed / (179 · π) · rgb(c)    [W·sr⁻¹·m⁻² per channel];
// e.g. ed 1000 in neutral grey → Ke = 1.778 in every channel.
//
// Contexts ("Entities and Contexts"): the unnamed vertex is the origin, the
// unnamed colour neutral (1/3, 1/3), the unnamed material a perfect absorber
// (faces that use it unmodified are counted); "x id =" (re)defines from the
// template or the unnamed default, "x id" reselects, a bare "x" restores the
// unnamed default. A face takes its material's values at the face, so a
// later change affects only later faces.
//
// Transforms ("Transformations", "Arrays"): each argument acts on the objects
// after the preceding ones (-t -c -rz 30 -t c rotates about c), an enclosed xf
// before its enclosing ones. -a N makes N instances, the k-th with the
// following arguments (up to the next -a or -i) applied k times; -i N applies
// them N times. An xf array re-reads its body for each instance, as the MGF
// parser does, so contexts defined inside are redefined per instance. Under a
// transform with a negative determinant (mirrors) vertex order is reversed, so
// that fronts stay fronts (the MGF parser's "rev" flag). xf must balance within
// each file; "o" must not end more objects than were begun.
//
// Includes ("Other Details"): "i file [xform]" reads file, relative to the
// including file's folder, under the transform (arrays included); what it
// defines stays defined. Absolute paths are an error (the spec forbids them),
// and so is a file that includes itself, directly or not.
//
// Faces ("Other Details": "Holes may be represented as concave polygons with
// coincident sides (i.e. seams)"). A face whose outline comes back to a point
// it has visited (not just the previous one) has seams: it is cut, in its own
// plane, into trapezoids by slabs through its vertices; within a slab the edges
// are sorted and the inside found by the nonzero winding rule, so the two
// opposite sides of a seam cancel; trapezoids between the same two edges in
// neighbouring slabs are merged. Their areas must add up to the face's Newell
// area, or the face crosses itself (an error). Faces must be planar, but real
// models approximate curved parts with warped quads (classroom.mgf's chairs):
// a face farther from planar than FinishPolygon accepts (kPlanarityErrorTolerance,
// polygon.h) is split into triangles, counted: a quad along its shorter
// diagonal, a larger convex face into a fan (a concave one is an error). Other
// faces go to FinishPolygon as they are. Vertex normals are not used.
//
// Primitives ("Other Details"): sph, cyl, cone (negative radii: inward normals;
// radii of opposite signs are an error), ring and torus (about their centre
// vertex's normal, which is required; 0 ≤ rmin < rmax; an inward torus has
// rmax < 0 ≤ −rmin), prism (the given end face points outward and is extruded
// by the length along its reverse normal, like the MGF parser's e_prism;
// negative length: inward). Facet vertices lie on the true surface, with
// MgfOptions::chord_tolerance (mgf_reader.h) setting the segments per circle;
// a sphere has n/2 latitude bands and its poles on its local Z axis.
//
// Errors (InputError "file:line: what", plus " (included from file:line, …)"
// inside included files): unreadable file, binary bytes; a wrong number of
// arguments or a non-number; an undefined vertex, colour or material; values
// out of range (rd, ed, cxy, radii, sides, …); an unknown transform option;
// unbalanced xf or o; a missing include, an absolute include, an include cycle;
// a file that expands (arrays, includes, primitives) beyond
// MgfOptions::max_statements executed statements or ::max_surfaces faces.
#include "io/mgf/mgf_reader.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <glm/gtc/matrix_transform.hpp>
#include <map>
#include <memory>
#include <sstream>
#include <tuple>
#include <type_traits>
#include <unordered_map>

#include "scene/polygon.h"
#include "util/error.h"
#include "util/parse.h"

namespace beamrad {
namespace {

constexpr double kLumensPerWatt = 179.0;
constexpr double kMaxEmittance = 1e12;  ///< lm/m²: ed above is an error

// --- colour ------------------------------------------------------------------

struct Chromaticity {
  double x = 1.0 / 3.0, y = 1.0 / 3.0;  ///< MGF's neutral grey
};

/// One lobe of Wyman, Sloan & Shirley's piecewise Gaussian fit.
double Lobe(double l, double mu, double sigma_below, double sigma_above) {
  const double t = (l - mu) / (l < mu ? sigma_below : sigma_above);
  return std::exp(-0.5 * t * t);
}

/// CIE 1931 2° colour-matching functions (x̄, ȳ, z̄) at wavelength l (nm).
Vec3 CieColourMatching(double l) {
  return Vec3(1.056 * Lobe(l, 599.8, 37.9, 31.0) + 0.362 * Lobe(l, 442.0, 16.0, 26.7) -
                  0.065 * Lobe(l, 501.1, 20.4, 26.2),
              0.821 * Lobe(l, 568.8, 46.9, 40.5) + 0.286 * Lobe(l, 530.9, 16.3, 31.1),
              1.217 * Lobe(l, 437.0, 11.8, 36.0) + 0.681 * Lobe(l, 459.0, 26.0, 13.8));
}

/// Chromaticity of a spectral power distribution; false if it has no luminance.
template <class Spectrum>
bool ChromaticityOfSpectrum(const Spectrum& power, Chromaticity* out) {
  Vec3 xyz(0.0);
  for (int l = 380; l <= 780; ++l) xyz += power(double(l)) * CieColourMatching(double(l));
  // A signed spectrum (legal in MGF) can integrate to a negative X or Z: such
  // a colour lies outside the spectral locus and would be clipped to the
  // gamut anyway, so clip its tristimulus values first (keeps x, y ≥ 0).
  xyz.x = std::max(xyz.x, 0.0);
  xyz.z = std::max(xyz.z, 0.0);
  const double sum = xyz.x + xyz.y + xyz.z;
  if (!(xyz.y > 0) || !(sum > 0) || !std::isfinite(sum)) return false;
  out->x = xyz.x / sum;
  out->y = xyz.y / sum;
  return true;
}

/// CIE XYZ → linear RGB of Radiance's primaries with the equal-energy white.
const glm::dmat3& XyzToRgb() {
  static const glm::dmat3 matrix = [] {
    const double primaries[3][2] = {{0.640, 0.330}, {0.290, 0.600}, {0.150, 0.060}};
    glm::dmat3 p;  // column i: XYZ of primary i with Y = 1
    for (int i = 0; i < 3; ++i) {
      const double x = primaries[i][0], y = primaries[i][1];
      p[i] = glm::dvec3(x / y, 1.0, (1.0 - x - y) / y);
    }
    const glm::dvec3 white(1.0, 1.0, 1.0);  // x = y = 1/3, Y = 1
    const glm::dvec3 s = glm::inverse(p) * white;
    glm::dmat3 rgb_to_xyz;
    for (int i = 0; i < 3; ++i) rgb_to_xyz[i] = p[i] * s[i];
    return glm::inverse(rgb_to_xyz);
  }();
  return matrix;
}

// --- small parsing helpers ----------------------------------------------------

std::string Directory(const std::string& path) {
  const size_t slash = path.find_last_of('/');
  return slash == std::string::npos ? std::string() : path.substr(0, slash + 1);
}

std::string Canonical(const std::string& path) {
  std::error_code ec;
  const std::filesystem::path p = std::filesystem::weakly_canonical(path, ec);
  return ec ? path : p.string();
}

std::string Num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

// --- contexts -----------------------------------------------------------------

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

/// m^k by repeated squaring: -i counts cost log k products, not k.
glm::dmat4 MatrixPower(glm::dmat4 m, long k) {
  glm::dmat4 r(1.0);
  for (; k > 0; k >>= 1, m = m * m)
    if (k & 1) r = m * r;
  return r;
}

struct Xform {
  std::vector<XfSegment> segments;
  std::vector<long> index;        ///< current instance of each array segment
  std::vector<glm::dmat4> power;  ///< segments[s].m ^ (index[s], or count for -i)

  /// Call once the segments are complete.
  void Start() {
    index.assign(segments.size(), 0);
    power.clear();
    for (const XfSegment& seg : segments)
      power.push_back(seg.array ? glm::dmat4(1.0) : MatrixPower(seg.m, seg.count));
  }
  /// The transform of the current instance: segments act in order.
  glm::dmat4 Instance() const {
    glm::dmat4 m(1.0);
    for (size_t s = 0; s < segments.size(); ++s) m = power[s] * m;
    return m;
  }
  /// Advances to the next array instance; false after the last. One product
  /// per step (recomputing m^k for instance k made an N-instance array cost N²).
  bool Next() {
    for (size_t s = segments.size(); s-- > 0;) {
      if (!segments[s].array) continue;
      if (++index[s] < segments[s].count) {
        power[s] = segments[s].m * power[s];
        return true;
      }
      index[s] = 0;
      power[s] = glm::dmat4(1.0);
    }
    return false;
  }
};

/// One open transform context: an xf entity or an include's transform.
struct XfFrame {
  Xform xform;
  glm::dmat4 world{1.0};  ///< file → MGF world, this frame's instance included
  bool mirrored = false;  ///< det(world) < 0
  size_t restart = 0;     ///< statement index of the xf (arrays re-read after it)
  int line = 0;
};

// --- faces with seams -----------------------------------------------------------

/// The polygon without consecutive points closer than tol (cyclically).
std::vector<Vec3> WithoutRepeats(const std::vector<Vec3>& poly, double tol) {
  std::vector<Vec3> out;
  for (const Vec3& p : poly)
    if (out.empty() || Length(p - out.back()) > tol) out.push_back(p);
  while (out.size() > 1 && Length(out.back() - out.front()) <= tol) out.pop_back();
  return out;
}

/// Whether two non-adjacent points of a (repeat-free) outline coincide.
bool HasSeam(const std::vector<Vec3>& poly, double tol) {
  const size_t n = poly.size();
  if (n < 4) return false;
  std::vector<size_t> order(n);
  for (size_t i = 0; i < n; ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](size_t a, size_t b) { return poly[a].x < poly[b].x; });
  for (size_t i = 0; i < n; ++i) {
    for (size_t j = i + 1; j < n && poly[order[j]].x - poly[order[i]].x <= tol; ++j) {
      const size_t a = order[i], b = order[j];
      const size_t gap = a > b ? a - b : b - a;
      if (gap != 1 && gap != n - 1 && Length(poly[a] - poly[b]) <= tol) return true;
    }
  }
  return false;
}

/// Cuts a planar outline with seams into trapezoids (header comment, "Faces").
/// Returns false if their area differs from the outline's (a crossing outline).
bool SplitAtSeams(const std::vector<Vec3>& poly, double tol,
                  std::vector<std::vector<Vec3>>* pieces) {
  const Vec3 newell = NewellNormal(poly);
  const double area = 0.5 * Length(newell);
  if (!(area > 0)) {  // zero area: FinishPolygon drops it, counted
    pieces->push_back(poly);
    return true;
  }
  Vec3 u, v;
  PlaneFrame(newell / (2 * area), &u, &v);  // u × v = n: the outline turns counter-clockwise
  const size_t count = poly.size();
  std::vector<Vec2> q(count);
  for (size_t i = 0; i < count; ++i)
    q[i] = Vec2(Dot(poly[i] - poly[0], u), Dot(poly[i] - poly[0], v));

  // Slab boundaries: the vertices' u, merged within tol.
  std::vector<double> us;
  for (const Vec2& p : q) us.push_back(p.x);
  std::sort(us.begin(), us.end());
  std::vector<double> cuts;
  for (double x : us)
    if (cuts.empty() || x - cuts.back() > tol) cuts.push_back(x);
  auto slab_of = [&](double x) {
    size_t k = size_t(std::upper_bound(cuts.begin(), cuts.end(), x + tol) - cuts.begin());
    return int(k) - 1;
  };
  std::vector<int> at(count);
  for (size_t i = 0; i < count; ++i) at[i] = slab_of(q[i].x);

  struct Edge {
    size_t a, b;
    int lo, hi;  ///< boundary indices spanned
    int dir;     ///< +1 towards +u
  };
  std::vector<Edge> edges;
  for (size_t i = 0; i < count; ++i) {
    const size_t j = (i + 1) % count;
    if (at[i] == at[j]) continue;  // along a boundary: bounds no slab
    edges.push_back({i, j, std::min(at[i], at[j]), std::max(at[i], at[j]), at[j] > at[i] ? 1 : -1});
  }
  // The point of edge e on boundary k (its own vertex where it has one there).
  auto point = [&](const Edge& e, int k, Vec3* p3) -> double {
    for (size_t end : {e.a, e.b}) {
      if (at[end] == k) {
        *p3 = poly[end];
        return q[end].y;
      }
    }
    const double t = std::clamp((cuts[k] - q[e.a].x) / (q[e.b].x - q[e.a].x), 0.0, 1.0);
    *p3 = poly[e.a] + t * (poly[e.b] - poly[e.a]);
    return q[e.a].y + t * (q[e.b].y - q[e.a].y);
  };

  struct Piece {
    size_t bottom, top;  ///< edge indices
    int left, right;     ///< boundary indices
  };
  std::vector<Piece> made;
  std::map<std::pair<size_t, size_t>, size_t> open;  // (bottom, top) → piece reaching this boundary
  struct Crossing {
    double mid, left, right;
    size_t edge;
    int dir;
  };
  for (int k = 0; k + 1 < int(cuts.size()); ++k) {
    std::vector<Crossing> xs;
    for (size_t e = 0; e < edges.size(); ++e) {
      if (edges[e].lo > k || edges[e].hi < k + 1) continue;
      Vec3 dummy;
      const double l = point(edges[e], k, &dummy), r = point(edges[e], k + 1, &dummy);
      xs.push_back({0.5 * (l + r), l, r, e, edges[e].dir});
    }
    std::sort(xs.begin(), xs.end(), [](const Crossing& a, const Crossing& b) {
      return a.mid != b.mid ? a.mid < b.mid : a.edge < b.edge;
    });
    std::map<std::pair<size_t, size_t>, size_t> next_open;
    int winding = 0;
    size_t bottom = 0;
    for (size_t i = 0; i < xs.size();) {
      // Coincident edges (a seam, or a side traversed twice) cross as one.
      size_t j = i;
      int dir = 0;
      while (j < xs.size() && std::abs(xs[j].left - xs[i].left) <= tol &&
             std::abs(xs[j].right - xs[i].right) <= tol)
        dir += xs[j++].dir;
      const int after = winding + dir;
      if (winding == 0 && after != 0) bottom = xs[i].edge;
      if (winding != 0 && after == 0) {
        const auto key = std::make_pair(bottom, xs[i].edge);
        auto it = open.find(key);
        size_t index;
        if (it != open.end()) {
          index = it->second;
          made[index].right = k + 1;
        } else {
          index = made.size();
          made.push_back({bottom, xs[i].edge, k, k + 1});
        }
        next_open[key] = index;
      }
      winding = after;
      i = j;
    }
    open = std::move(next_open);
  }

  double tiled = 0;
  for (const Piece& piece : made) {
    Vec3 bl, br, tr, tl;
    point(edges[piece.bottom], piece.left, &bl);
    point(edges[piece.bottom], piece.right, &br);
    point(edges[piece.top], piece.right, &tr);
    point(edges[piece.top], piece.left, &tl);
    std::vector<Vec3> corners = WithoutRepeats({bl, br, tr, tl}, tol);
    if (corners.size() < 3) continue;
    tiled += PolygonArea(corners);
    pieces->push_back(std::move(corners));
  }
  double diameter = 0;
  {
    AABB box;
    for (const Vec3& p : poly) box.Extend(p);
    diameter = box.Diagonal();
  }
  return std::abs(tiled - area) <= 1e-6 * area + tol * diameter;
}

// --- non-planar faces ------------------------------------------------------------

/// Triangles of a face too far from planar for FinishPolygon (deviation beyond
/// kPlanarityErrorTolerance of its diameter, measured as polygon.h measures it):
/// a quad is split along its shorter diagonal, a larger face into a fan if it
/// is convex seen along its Newell normal. Empty: the face is planar enough.
/// Sets *concave for a non-planar face that cannot be split so.
std::vector<std::vector<Vec3>> SplitNonPlanar(const std::vector<Vec3>& poly, bool* concave) {
  *concave = false;
  const size_t n = poly.size();
  if (n < 4) return {};
  const Vec3 newell = NewellNormal(poly);
  if (!(Length(newell) > 0)) return {};
  const Vec3 normal = Normalize(newell);
  const Vec3 centre = PolygonCentroidOfVertices(poly);
  double deviation = 0, diameter = 0;
  for (const Vec3& p : poly) deviation = std::max(deviation, std::abs(Dot(p - centre, normal)));
  for (size_t i = 0; i < n; ++i)
    for (size_t j = i + 1; j < n; ++j) diameter = std::max(diameter, Length(poly[i] - poly[j]));
  if (deviation <= kPlanarityErrorTolerance * diameter) return {};
  if (n == 4) {
    if (Length(poly[0] - poly[2]) <= Length(poly[1] - poly[3]))
      return {{poly[0], poly[1], poly[2]}, {poly[0], poly[2], poly[3]}};
    return {{poly[1], poly[2], poly[3]}, {poly[1], poly[3], poly[0]}};
  }
  for (size_t i = 0; i < n; ++i) {
    const Vec3& a = poly[(i + n - 1) % n];
    const Vec3& b = poly[i];
    const Vec3& c = poly[(i + 1) % n];
    if (Dot(Cross(b - a, c - b), normal) < 0) {
      *concave = true;
      return {};
    }
  }
  std::vector<std::vector<Vec3>> fan;
  for (size_t i = 1; i + 1 < n; ++i) fan.push_back({poly[0], poly[i], poly[i + 1]});
  return fan;
}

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

  void ReadTop(const std::string& path) { ReadFile(path, Canonical(path)); }

 private:
  struct FileFrame {
    std::string path;       ///< as named (for messages)
    std::string canonical;  ///< for include cycles
    int line = 0;           ///< the statement being read
    size_t xf_base = 0;     ///< xf_ depth when the file began
  };

  // --- messages ---
  std::string Where() const {
    return files_.back().path + ":" + std::to_string(files_.back().line);
  }

  [[noreturn]] void Fail(const std::string& message) const {
    std::string chain;
    for (size_t i = files_.size() - 1; i-- > 0;)
      chain += (chain.empty() ? " (included from " : ", from ") + files_[i].path + ":" +
               std::to_string(files_[i].line);
    if (!chain.empty()) chain += ")";
    throw InputError(files_.back().path, files_.back().line, message + chain);
  }

  void Warn(const std::string& what) { warnings_->Add(what, Where()); }

  // --- arguments ---
  void ExpectArgs(const Statement& s, size_t lo, size_t hi, const char* usage) const {
    const size_t n = s.tok.size() - 1;
    if (n >= lo && n <= hi) return;
    Fail("'" + s.tok[0] + "' takes " +
         (lo == hi           ? std::to_string(lo)
          : hi == size_t(-1) ? "at least " + std::to_string(lo)
                             : std::to_string(lo) + " to " + std::to_string(hi)) +
         " argument" + (lo == 1 && hi == 1 ? "" : "s") + " (" + usage + "), got " +
         std::to_string(n));
  }
  double Number(const Statement& s, size_t i) const {
    double v;
    if (!ParseDecimal(s.tok[i], &v))
      Fail("'" + s.tok[0] + "' argument '" + s.tok[i] + "' is not a finite number");
    return v;
  }
  Vec3 Number3(const Statement& s, size_t i) const {
    return Vec3(Number(s, i), Number(s, i + 1), Number(s, i + 2));
  }
  const MgfVertex& Vertex(const std::string& id) const {
    auto it = vertices_.named.find(id);
    if (it == vertices_.named.end()) Fail("undefined vertex '" + id + "'");
    return it->second;
  }

  // --- files ---
  std::shared_ptr<const Statements> Load(const std::string& path, const std::string& canonical) {
    auto cached = cache_.find(canonical);
    if (cached != cache_.end()) return cached->second;
    std::ifstream in(path, std::ios::binary);
    if (!in) Fail("cannot open MGF file");
    std::ostringstream ss;
    ss << in.rdbuf();
    if (in.bad()) Fail("error while reading MGF file");
    const std::string text = ss.str();

    auto statements = std::make_shared<Statements>();
    std::string logical;
    int first_line = 0, line = 0;
    size_t pos = 0;
    while (pos < text.size()) {
      // One physical line; ends at \n, \r or \r\n ("Other Details").
      size_t end = pos;
      while (end < text.size() && text[end] != '\n' && text[end] != '\r') ++end;
      std::string physical = text.substr(pos, end - pos);
      pos = end + (end + 1 < text.size() && text[end] == '\r' && text[end + 1] == '\n' ? 2 : 1);
      ++line;
      files_.back().line = line;
      for (unsigned char c : physical) {
        if ((c < 0x20 && c != '\t' && c != '\f' && c != '\v') || c == 0x7f) {
          char buf[96];
          std::snprintf(buf, sizeof buf, "control byte 0x%02x: binary data, not an MGF file", c);
          Fail(buf);
        }
      }
      if (logical.empty()) first_line = line;
      const bool continued = !physical.empty() && physical.back() == '\\';
      if (continued) physical.back() = ' ';
      logical += physical;
      if (continued && pos < text.size()) {
        logical += ' ';
        continue;
      }
      Statement s;
      s.line = first_line;
      std::istringstream words(logical);
      for (std::string w; words >> w;) s.tok.push_back(w);
      logical.clear();
      if (s.tok.empty() || s.tok[0][0] == '#') continue;
      statements->push_back(std::move(s));
    }
    files_.back().line = 0;
    cache_[canonical] = statements;
    return statements;
  }

  void ReadFile(const std::string& path, const std::string& canonical) {
    files_.push_back({path, canonical, 0, xf_.size()});
    const std::shared_ptr<const Statements> statements = Load(path, canonical);
    for (size_t k = 0; k < statements->size(); ++k) {
      files_.back().line = (*statements)[k].line;
      if (++executed_ > mgf_.max_statements)
        Fail("the file expands to more than " + std::to_string(mgf_.max_statements) +
             " statements (transform arrays and includes re-read their bodies; "
             "xf -a counts too large?)");
      Execute(*statements, &k);
    }
    if (xf_.size() > files_.back().xf_base) {
      files_.back().line = xf_.back().line;
      Fail("xf not ended in this file (a bare 'xf' ends it; transforms must balance per file)");
    }
    files_.pop_back();
  }

  void Include(const Statement& s) {
    ExpectArgs(s, 1, size_t(-1), "i file [transform]");
    const std::string& name = s.tok[1];
    if (name[0] == '/' || (name.size() > 1 && name[1] == ':'))
      Fail("absolute include path '" + name +
           "' (MGF forbids them: include paths are relative to the including file)");
    const std::string path = Directory(files_.back().path) + name;
    if (!std::ifstream(path))
      Fail("cannot open included file '" + name + "' (looked for " + path + ")");
    const std::string canonical = Canonical(path);
    for (size_t i = 0; i < files_.size(); ++i) {
      if (files_[i].canonical != canonical) continue;
      std::string cycle;
      for (size_t j = i; j < files_.size(); ++j) cycle += files_[j].path + " includes ";
      Fail("include cycle: " + cycle + path);
    }
    Xform xform = ParseXform(s, 2);
    do {
      XfFrame frame;
      frame.world = xf_.back().world * xform.Instance();
      frame.mirrored = glm::determinant(frame.world) < 0;
      frame.line = s.line;
      xf_.push_back(frame);
      ReadFile(path, canonical);
      xf_.pop_back();
    } while (xform.Next());
  }

  // `ies file [-m f] [xform]`: one LuminairePlacement per transform instance.
  void Luminaire(const Statement& s) {
    ExpectArgs(s, 1, size_t(-1), "ies file [-m f] [transform]");
    const std::string& name = s.tok[1];
    const std::string path = name[0] == '/' ? name : Directory(files_.back().path) + name;
    if (!std::ifstream(path)) Fail("cannot open IES file '" + name + "' (looked for " + path + ")");
    size_t first = 2;
    double multiplier = 1;
    if (s.tok.size() > 2 && s.tok[2] == "-m") {
      if (s.tok.size() < 4) Fail("'ies' option -m needs a multiplier");
      multiplier = Number(s, 3);
      if (!(multiplier >= 0)) Fail("'ies' multiplier " + s.tok[3] + " is negative");
      first = 4;
    }
    Xform xform = ParseXform(s, first);
    do {
      const glm::dmat4 world = xf_.back().world * xform.Instance();
      LuminairePlacement placement;
      placement.file = path;
      placement.multiplier = multiplier;
      placement.source = Where();
      placement.position = ToSceneFrame(options_, Vec3(world * glm::dvec4(0, 0, 0, 1)));
      for (int a = 0; a < 3; ++a) {
        glm::dvec4 e(0, 0, 0, 1);
        e[a] = 1;
        const Vec3 d = ToSceneFrame(options_, Vec3(world * e)) - placement.position;
        if (!(Length(d) > 0)) Fail("'ies' transform collapses the luminaire frame (scale 0)");
        placement.axes[size_t(a)] = Normalize(d);
      }
      scene_->luminaires.push_back(placement);
    } while (xform.Next());
  }

  // --- transforms ---
  Xform ParseXform(const Statement& s, size_t first) const {
    Xform xf;
    xf.segments.emplace_back();
    for (size_t i = first; i < s.tok.size();) {
      const std::string& opt = s.tok[i++];
      auto need = [&](size_t k) {
        if (i + k > s.tok.size())
          Fail("transform option '" + opt + "' needs " + std::to_string(k) + " number" +
               (k > 1 ? "s" : ""));
      };
      glm::dmat4 a(1.0);
      if (opt == "-t") {
        need(3);
        a = glm::translate(glm::dmat4(1.0), Number3(s, i));
        i += 3;
      } else if (opt == "-rx" || opt == "-ry" || opt == "-rz") {
        need(1);
        const Vec3 axis(opt[2] == 'x', opt[2] == 'y', opt[2] == 'z');
        a = glm::rotate(glm::dmat4(1.0), Number(s, i++) * M_PI / 180.0, axis);
      } else if (opt == "-s") {
        need(1);
        const double f = Number(s, i++);
        if (f == 0) Fail("transform option '-s 0' scales everything to a point");
        a = glm::scale(glm::dmat4(1.0), Vec3(f));
      } else if (opt == "-mx" || opt == "-my" || opt == "-mz") {
        a[opt[2] - 'x'][opt[2] - 'x'] = -1;
      } else if (opt == "-i" || opt == "-a") {
        need(1);
        long long count;
        if (!ParseInteger(s.tok[i], &count) || count < (opt == "-a" ? 1 : 0))
          Fail("transform option '" + opt + "' needs a count " + (opt == "-a" ? "≥ 1" : "≥ 0") +
               ", got '" + s.tok[i] + "'");
        ++i;
        XfSegment segment;
        segment.count = count;
        segment.array = opt == "-a";
        xf.segments.push_back(segment);
        continue;
      } else {
        Fail("unknown transform option '" + opt +
             "' (expected -t, -rx, -ry, -rz, -s, -mx, -my, -mz, -i or -a)");
      }
      xf.segments.back().m = a * xf.segments.back().m;
    }
    xf.Start();
    return xf;
  }

  void Transform(const Statements& statements, size_t* k) {
    const Statement& s = statements[*k];
    if (s.tok.size() == 1) {  // end of the innermost xf
      if (xf_.size() <= files_.back().xf_base)
        Fail("'xf' ends a transform, but none is open in this file");
      XfFrame& top = xf_.back();
      if (top.xform.Next()) {
        top.world = xf_[xf_.size() - 2].world * top.xform.Instance();
        top.mirrored = glm::determinant(top.world) < 0;
        *k = top.restart;  // the loop's ++k re-reads the body
        return;
      }
      xf_.pop_back();
      return;
    }
    XfFrame frame;
    frame.xform = ParseXform(s, 1);
    frame.world = xf_.back().world * frame.xform.Instance();
    frame.mirrored = glm::determinant(frame.world) < 0;
    frame.restart = *k;
    frame.line = s.line;
    xf_.push_back(std::move(frame));
  }

  // --- contexts ---
  template <class T>
  void Select(Contexts<T>* ctx, const Statement& s, const std::string& kind) {
    ExpectArgs(s, 0, 3, (s.tok[0] + " [id [= [template]]]").c_str());
    if (s.tok.size() == 1) {
      ctx->unnamed = T();
      ctx->current = &ctx->unnamed;
      ctx->current_name.clear();
      return;
    }
    const std::string& id = s.tok[1];
    if (s.tok.size() == 2) {
      auto it = ctx->named.find(id);
      if (it == ctx->named.end())
        Fail("undefined " + kind + " '" + id + "' (define it with '" + s.tok[0] + " " + id +
             " =')");
      ctx->current = &it->second;
      ctx->current_name = id;
      return;
    }
    if (s.tok[2] != "=")
      Fail("expected '=' after '" + s.tok[0] + " " + id + "', got '" + s.tok[2] + "'");
    T value;
    if (s.tok.size() == 4) {
      auto it = ctx->named.find(s.tok[3]);
      if (it == ctx->named.end()) Fail("undefined " + kind + " template '" + s.tok[3] + "'");
      value = it->second;
    }
    if constexpr (std::is_same_v<T, MgfMaterial>) {
      value.pristine = false;  // named: not the unnamed absorber
      value.engine = -1;       // a new name makes a new Scene material
    }
    T& slot = ctx->named[id];
    slot = value;
    ctx->current = &slot;
    ctx->current_name = id;
  }

  MgfMaterial& ChangeMaterial() {
    MgfMaterial& m = *materials_.current;
    m.pristine = false;
    m.engine = -1;
    return m;
  }

  /// mgflib's rule (c_hcolor, "cxy"): x ≥ 0, y ≥ 0, x + y ≤ 1. y = 0 is legal
  /// but names no luminance, so no colour (XYZ = (x/y, 1, …) diverges): it is
  /// read as MGF's neutral grey, one counted warning (README, "MGF").
  Chromaticity CheckedXy(double x, double y) {
    if (!(x >= 0 && y >= 0 && x + y <= 1 + 1e-9))
      Fail("chromaticity (" + Num(x) + ", " + Num(y) +
           ") is not a colour (needs x ≥ 0, y ≥ 0, x + y ≤ 1)");
    if (y == 0) {
      Warn(
          "read {count} chromaticities with y = 0 (legal in MGF, but without luminance) as "
          "neutral grey (1/3, 1/3)");
      return {};
    }
    return {x, y};
  }

  void Colour(const Statement& s) {
    const std::string& key = s.tok[0];
    if (key == "cxy") {
      ExpectArgs(s, 2, 2, "cxy x y");
      colours_.current->xy = CheckedXy(Number(s, 1), Number(s, 2));
    } else if (key == "cspec") {
      ExpectArgs(s, 4, size_t(-1), "cspec l_min l_max v1 v2 ...");
      const double lo = Number(s, 1), hi = Number(s, 2);
      if (!(lo >= 0 && hi > lo)) Fail("cspec needs 0 ≤ l_min < l_max (nm)");
      // mgflib (c_hcolor, "cspec") takes signed samples, scaled by the largest
      // magnitude; only a spectrum whose luminance Y is not positive is illegal.
      // Negative samples (the CIE daylight basis S1, S2 of illums.mgf) are
      // integrated as given, one counted warning; a chromaticity outside the
      // spectral locus is then clipped to the gamut like any other colour.
      std::vector<double> values;
      bool negative = false;
      for (size_t i = 3; i < s.tok.size(); ++i) {
        values.push_back(Number(s, i));
        negative = negative || values.back() < 0;
      }
      if (negative)
        Warn(
            "integrated {count} cspec spectra with negative samples as given (legal in MGF; "
            "the colour is clipped to the RGB gamut)");
      auto power = [&](double l) {
        if (l < lo || l > hi) return 0.0;
        const double f = (l - lo) / (hi - lo) * double(values.size() - 1);
        const size_t i = std::min(size_t(f), values.size() - 2);
        return values[i] + (f - double(i)) * (values[i + 1] - values[i]);
      };
      Chromaticity xy;
      if (!ChromaticityOfSpectrum(power, &xy))
        Fail("cspec spectrum has no positive luminance Y between 380 and 780 nm");
      colours_.current->xy = xy;
    } else if (key == "cct") {
      ExpectArgs(s, 1, 1, "cct temperature");
      const double t = Number(s, 1);
      if (!(t > 0)) Fail("cct temperature must be positive (kelvin), got " + s.tok[1]);
      auto planck = [t](double l) {
        return 1.0 / (std::pow(l * 1e-3, 5) * std::expm1(1.4388e7 / (l * t)));
      };
      Chromaticity xy;
      if (!ChromaticityOfSpectrum(planck, &xy))
        Fail("cct temperature " + s.tok[1] + " K emits no visible light");
      colours_.current->xy = xy;
    } else {  // cmix w1 c1 w2 c2 ...
      ExpectArgs(s, 2, size_t(-1), "cmix w1 c1 w2 c2 ...");
      if ((s.tok.size() - 1) % 2 != 0) Fail("cmix takes pairs of weight and colour name");
      Vec3 xyz(0.0);
      for (size_t i = 1; i + 1 < s.tok.size(); i += 2) {
        const double w = Number(s, i);
        if (w < 0) Fail("cmix weight " + s.tok[i] + " is negative");
        auto it = colours_.named.find(s.tok[i + 1]);
        if (it == colours_.named.end()) Fail("undefined colour '" + s.tok[i + 1] + "'");
        const Chromaticity& c = it->second.xy;
        xyz += w * Vec3(c.x / c.y, 1.0, (1.0 - c.x - c.y) / c.y);
      }
      const double sum = xyz.x + xyz.y + xyz.z;
      if (!(sum > 0)) Fail("cmix weights are all zero");
      colours_.current->xy = {xyz.x / sum, xyz.y / sum};
    }
  }

  void MaterialValue(const Statement& s) {
    const std::string& key = s.tok[0];
    if (key == "rd") {
      ExpectArgs(s, 1, 1, "rd rho_d");
      const double rd = Number(s, 1);
      if (rd < 0 || rd > 1) Fail("diffuse reflectance rd " + s.tok[1] + " outside [0, 1]");
      MgfMaterial& m = ChangeMaterial();
      m.rd = rd;
      m.rd_colour = colours_.current->xy;
    } else if (key == "ed") {
      ExpectArgs(s, 1, 1, "ed epsilon_d (lm/m^2)");
      const double ed = Number(s, 1);
      if (ed < 0) Fail("diffuse emittance ed " + s.tok[1] + " is negative");
      // The sun's disc emits about 5e9 lm/m²; far beyond it is junk, and
      // powers, radiosities and their sums would overflow towards inf.
      if (ed > kMaxEmittance)
        Fail("diffuse emittance ed " + s.tok[1] + " is absurd (more than " + Num(kMaxEmittance) +
             " lm/m², 200 times the sun's)");
      MgfMaterial& m = ChangeMaterial();
      m.ed = ed;
      m.ed_colour = colours_.current->xy;
    } else if (key == "td") {
      ExpectArgs(s, 1, 1, "td tau_d");
      Number(s, 1);
      Warn("ignored {count} diffuse transmittance (td) entities: surfaces are opaque");
    } else if (key == "rs" || key == "ts") {
      ExpectArgs(s, 2, 2, (key + (key == "rs" ? " rho_s alpha_r" : " tau_s alpha_t")).c_str());
      Number(s, 1);
      Number(s, 2);
      Warn(key == "rs"
               ? "ignored {count} specular reflectance (rs) entities: beamrad is diffuse-only"
               : "ignored {count} specular transmittance (ts) entities: surfaces are opaque");
    } else if (key == "ir") {
      ExpectArgs(s, 2, 2, "ir n_real n_imag");
      Number(s, 1);
      Number(s, 2);
      Warn("ignored {count} index of refraction (ir) entities: beamrad is diffuse-only");
    } else {  // sides
      ExpectArgs(s, 1, 1, "sides 1|2");
      if (s.tok[1] != "1" && s.tok[1] != "2") Fail("sides must be 1 or 2, got '" + s.tok[1] + "'");
      Warn(
          "ignored {count} sides entities: beamrad's surfaces are one-sided (front = "
          "counter-clockwise side)");
    }
  }

  void Object(const Statement& s) {
    ExpectArgs(s, 0, 1, "o [name]");
    if (s.tok.size() == 1) {
      if (objects_.empty()) Fail("'o' ends an object, but none is open");
      objects_.pop_back();
    } else {
      objects_.push_back(s.tok[1]);
    }
    object_name_.clear();
    for (const std::string& o : objects_) object_name_ += (object_name_.empty() ? "" : "/") + o;
  }

  /// Scene::materials index of the current material's present values.
  uint32_t CurrentMaterial() {
    MgfMaterial& m = *materials_.current;
    if (m.pristine) Warn("gave {count} faces the unnamed MGF material (a perfect absorber)");
    if (m.engine >= 0) return uint32_t(m.engine);
    Material mat;
    mat.name = materials_.current_name.empty() ? "(unnamed)" : materials_.current_name;
    bool clipped = false;
    mat.reflectance = Vec3(0.0);
    if (m.rd > 0) {
      mat.reflectance = m.rd * MgfChromaticityToRgb(m.rd_colour.x, m.rd_colour.y, &clipped);
      bool clamped = false;
      for (int c = 0; c < 3; ++c)
        if (mat.reflectance[c] > 1) mat.reflectance[c] = 1, clamped = true;
      if (clamped)
        Warn(
            "clamped the reflectance of {count} materials to 1 in some channel (saturated colour "
            "with a high rd)");
    }
    if (m.ed > 0) {
      bool clipped_ed = false;
      mat.emission = m.ed / (kLumensPerWatt * M_PI) *
                     MgfChromaticityToRgb(m.ed_colour.x, m.ed_colour.y, &clipped_ed);
      clipped = clipped || clipped_ed;
    }
    if (clipped)
      Warn(
          "clipped {count} material colours outside the RGB gamut (negative channels set to 0, "
          "luminance kept)");
    const auto key =
        std::make_tuple(mat.name, mat.reflectance.x, mat.reflectance.y, mat.reflectance.z,
                        mat.emission.x, mat.emission.y, mat.emission.z);
    auto it = engine_materials_.find(key);
    if (it == engine_materials_.end()) {
      it = engine_materials_.emplace(key, uint32_t(scene_->materials.size())).first;
      scene_->materials.push_back(mat);
    }
    m.engine = int(it->second);
    return it->second;
  }

  // --- geometry ---
  /// Adds one polygon given in file coordinates under the current transform.
  /// `face`: an f entity (may have seams); otherwise a generated facet.
  void AddPolygon(const std::vector<Vec3>& local, bool face) {
    const XfFrame& frame = xf_.back();
    std::vector<Vec3> points;
    points.reserve(local.size());
    for (const Vec3& p : local)
      points.push_back(ToSceneFrame(options_, Vec3(frame.world * glm::dvec4(p, 1.0))));
    if (frame.mirrored) std::reverse(points.begin(), points.end());

    Surface s;
    s.material = CurrentMaterial();
    s.name = object_name_;
    s.source = Where();
    AABB box;
    for (const Vec3& p : points) box.Extend(p);
    const double tol = 1e-7 * box.Diagonal();
    if (!face) points = WithoutRepeats(points, tol);  // poles, degenerate tori
    const std::vector<Vec3> outline = WithoutRepeats(points, tol);
    if (face && HasSeam(outline, tol)) {
      std::vector<std::vector<Vec3>> pieces;
      if (!SplitAtSeams(outline, tol, &pieces))
        Fail("face with seams crosses itself (its pieces do not add up to its area)");
      for (std::vector<Vec3>& piece : pieces) {
        Surface part = s;
        part.polygon = std::move(piece);
        AddSurface(std::move(part));
      }
      return;
    }
    if (face) {
      bool concave = false;
      std::vector<std::vector<Vec3>> triangles = SplitNonPlanar(outline, &concave);
      if (concave)
        Fail("non-planar concave face with " + std::to_string(outline.size()) +
             " vertices (MGF faces must be planar)");
      if (!triangles.empty()) {
        Warn("split {count} non-planar faces into triangles (MGF faces must be planar)");
        for (std::vector<Vec3>& triangle : triangles) {
          Surface part = s;
          part.polygon = std::move(triangle);
          AddSurface(std::move(part));
        }
        return;
      }
    }
    s.polygon = std::move(points);
    AddSurface(std::move(s));
  }

  void AddSurface(Surface&& s) {
    if (scene_->surfaces.size() - first_surface_ >= mgf_.max_surfaces)
      Fail("more than " + std::to_string(mgf_.max_surfaces) +
           " faces and facets (transform arrays too large?)");
    scene_->surfaces.push_back(std::move(s));
  }

  /// Circle of radius r around `centre` in the plane spanned by (u, w), n points.
  std::vector<Vec3> Circle(const Vec3& centre, const Vec3& u, const Vec3& w, double r) const {
    std::vector<Vec3> pts(segments_);
    for (int i = 0; i < segments_; ++i) {
      const double a = 2 * M_PI * i / segments_;
      pts[i] = centre + r * (std::cos(a) * u + std::sin(a) * w);
    }
    return pts;
  }

  void Face(const Statement& s) {
    ExpectArgs(s, 3, size_t(-1), "f v1 v2 v3 ...");
    std::vector<Vec3> pts;
    for (size_t i = 1; i < s.tok.size(); ++i) pts.push_back(Vertex(s.tok[i]).p);
    AddPolygon(pts, true);
  }

  /// cone / cyl: the open lateral surface between two circles ("Other Details").
  void Cone(const Vec3& p1, double r1, const Vec3& p2, double r2) {
    if ((r1 < 0 && r2 > 0) || (r1 > 0 && r2 < 0))
      Fail("cone radii " + Num(r1) + " and " + Num(r2) + " have opposite signs");
    if (r1 == 0 && r2 == 0) Fail("cone radii are both zero");
    if (!(Length(p2 - p1) > 0)) Fail("cone end points coincide");
    const bool inward = r1 < 0 || r2 < 0;
    const Vec3 axis = Normalize(p2 - p1);
    Vec3 u, w;
    PlaneFrame(axis, &u, &w);  // u × w = axis: counter-clockwise about the axis
    const std::vector<Vec3> c1 = Circle(p1, u, w, std::abs(r1)),
                            c2 = Circle(p2, u, w, std::abs(r2));
    for (int i = 0; i < segments_; ++i) {
      const int j = (i + 1) % segments_;
      std::vector<Vec3> quad;  // outward: along the bottom circle, then up
      if (r1 == 0)
        quad = {p1, c2[j], c2[i]};
      else if (r2 == 0)
        quad = {c1[i], c1[j], p2};
      else
        quad = {c1[i], c1[j], c2[j], c2[i]};
      if (inward) std::reverse(quad.begin(), quad.end());
      AddPolygon(quad, false);
    }
  }

  void Sphere(const Vec3& c, double r) {
    if (r == 0) Fail("sphere radius is zero");
    const bool inward = r < 0;
    r = std::abs(r);
    const int bands = segments_ / 2;
    auto at = [&](int i, int j) {  // longitude i, latitude band boundary j (0: south pole)
      if (j == 0) return c - Vec3(0, 0, r);
      if (j == bands) return c + Vec3(0, 0, r);
      const double lon = 2 * M_PI * i / segments_, lat = -M_PI / 2 + M_PI * j / bands;
      return c +
             r * Vec3(std::cos(lat) * std::cos(lon), std::cos(lat) * std::sin(lon), std::sin(lat));
    };
    for (int j = 0; j < bands; ++j) {
      for (int i = 0; i < segments_; ++i) {
        const int k = (i + 1) % segments_;
        std::vector<Vec3> facet = {at(i, j), at(k, j), at(k, j + 1), at(i, j + 1)};  // outward
        if (inward) std::reverse(facet.begin(), facet.end());
        AddPolygon(facet, false);  // the repeated pole point is removed there
      }
    }
  }

  void Ring(const MgfVertex& centre, const std::string& id, double rmin, double rmax) {
    if (!(Length(centre.n) > 0)) Fail("ring centre vertex '" + id + "' has no normal (n)");
    if (!(rmin >= 0 && rmin < rmax))
      Fail("ring radii need 0 ≤ rmin < rmax, got " + Num(rmin) + " and " + Num(rmax));
    Vec3 u, w;
    PlaneFrame(Normalize(centre.n), &u, &w);
    const std::vector<Vec3> outer = Circle(centre.p, u, w, rmax);
    if (rmin == 0) {
      AddPolygon(outer, false);  // a disc: one convex polygon, facing n
      return;
    }
    const std::vector<Vec3> inner = Circle(centre.p, u, w, rmin);
    for (int i = 0; i < segments_; ++i) {
      const int j = (i + 1) % segments_;
      AddPolygon({outer[i], outer[j], inner[j], inner[i]}, false);
    }
  }

  void Torus(const MgfVertex& centre, const std::string& id, double rmin, double rmax) {
    if (!(Length(centre.n) > 0)) Fail("torus centre vertex '" + id + "' has no normal (n)");
    bool inward = false;
    if (rmax < 0 && rmin <= 0) {
      inward = true;
      rmin = -rmin, rmax = -rmax;
    }
    if (!(rmin >= 0 && rmin < rmax))
      Fail("torus radii need 0 ≤ rmin < rmax (or rmax < 0, rmin ≤ 0 inward), got " + Num(rmin) +
           " and " + Num(rmax));
    const double big = 0.5 * (rmin + rmax), tube = 0.5 * (rmax - rmin);
    Vec3 u, w;
    const Vec3 n = Normalize(centre.n);
    PlaneFrame(n, &u, &w);
    auto at = [&](int i, int j) {
      const double a = 2 * M_PI * i / segments_, b = 2 * M_PI * j / segments_;
      return centre.p + (big + tube * std::cos(b)) * (std::cos(a) * u + std::sin(a) * w) +
             tube * std::sin(b) * n;
    };
    for (int i = 0; i < segments_; ++i) {
      for (int j = 0; j < segments_; ++j) {
        const int i1 = (i + 1) % segments_, j1 = (j + 1) % segments_;
        std::vector<Vec3> facet = {at(i, j), at(i1, j), at(i1, j1), at(i, j1)};  // outward
        if (inward) std::reverse(facet.begin(), facet.end());
        AddPolygon(facet, false);
      }
    }
  }

  void Prism(const Statement& s) {
    ExpectArgs(s, 4, size_t(-1), "prism v1 v2 v3 ... length");
    const double length = Number(s, s.tok.size() - 1);
    if (length == 0) Fail("prism length is zero");
    std::vector<Vec3> end;
    for (size_t i = 1; i + 1 < s.tok.size(); ++i) end.push_back(Vertex(s.tok[i]).p);
    const Vec3 newell = NewellNormal(end);
    if (!(Length(newell) > 0)) Fail("prism end face has zero area");
    const Vec3 offset = -length * Normalize(newell);
    const size_t n = end.size();
    std::vector<Vec3> moved(n);
    for (size_t i = 0; i < n; ++i) moved[i] = end[i] + offset;
    for (size_t i = 0; i < n; ++i) {
      const size_t prev = (i + n - 1) % n;
      AddPolygon({moved[i], end[i], end[prev], moved[prev]}, false);
    }
    AddPolygon(std::vector<Vec3>(moved.rbegin(), moved.rend()), true);
    AddPolygon(end, true);
  }

  void Execute(const Statements& statements, size_t* k) {
    const Statement& s = statements[*k];
    const std::string& key = s.tok[0];
    if (key == "v") {
      Select(&vertices_, s, "vertex");
    } else if (key == "p" || key == "n") {
      ExpectArgs(s, 3, 3, key == "p" ? "p x y z" : "n dx dy dz");
      (key == "p" ? vertices_.current->p : vertices_.current->n) = Number3(s, 1);
    } else if (key == "c") {
      Select(&colours_, s, "colour");
    } else if (key == "cxy" || key == "cspec" || key == "cct" || key == "cmix") {
      Colour(s);
    } else if (key == "m") {
      Select(&materials_, s, "material");
    } else if (key == "rd" || key == "ed" || key == "td" || key == "rs" || key == "ts" ||
               key == "ir" || key == "sides") {
      MaterialValue(s);
    } else if (key == "o") {
      Object(s);
    } else if (key == "xf") {
      Transform(statements, k);
    } else if (key == "i") {
      Include(s);
    } else if (key == "ies") {
      Luminaire(s);
    } else if (key == "f") {
      Face(s);
    } else if (key == "sph") {
      ExpectArgs(s, 2, 2, "sph vc radius");
      Sphere(Vertex(s.tok[1]).p, Number(s, 2));
    } else if (key == "cyl") {
      ExpectArgs(s, 3, 3, "cyl v1 radius v2");
      const double r = Number(s, 2);
      Cone(Vertex(s.tok[1]).p, r, Vertex(s.tok[3]).p, r);
    } else if (key == "cone") {
      ExpectArgs(s, 4, 4, "cone v1 rad1 v2 rad2");
      Cone(Vertex(s.tok[1]).p, Number(s, 2), Vertex(s.tok[3]).p, Number(s, 4));
    } else if (key == "ring") {
      ExpectArgs(s, 3, 3, "ring vc rmin rmax");
      Ring(Vertex(s.tok[1]), s.tok[1], Number(s, 2), Number(s, 3));
    } else if (key == "torus") {
      ExpectArgs(s, 3, 3, "torus vc rmin rmax");
      Torus(Vertex(s.tok[1]), s.tok[1], Number(s, 2), Number(s, 3));
    } else if (key == "prism") {
      Prism(s);
    } else {
      Warn("ignored {count} unknown MGF entities");
    }
  }

  const LoadOptions& options_;
  Scene* scene_;
  LoadWarnings* warnings_;
  const int segments_;
  const MgfOptions mgf_;
  const size_t first_surface_;  ///< scene surfaces before this file
  size_t executed_ = 0;         ///< statements executed, re-reads and includes counted
  std::vector<FileFrame> files_;
  std::vector<XfFrame> xf_;  ///< [0]: the identity
  std::map<std::string, std::shared_ptr<const Statements>> cache_;
  Contexts<MgfVertex> vertices_;
  Contexts<MgfColour> colours_;
  Contexts<MgfMaterial> materials_;
  std::vector<std::string> objects_;
  std::string object_name_;
  std::map<std::tuple<std::string, double, double, double, double, double, double>, uint32_t>
      engine_materials_;
};

}  // namespace

int MgfCircleSegments(double chord_tolerance) {
  if (!(chord_tolerance > 0 && chord_tolerance < 1))
    throw UsageError("MGF chord tolerance must lie in (0, 1), got " + Num(chord_tolerance));
  const double n = std::ceil(M_PI / std::acos(1 - chord_tolerance) - 1e-9);
  const int rounded = 4 * int(std::ceil(std::min(n, 4096.0) / 4));
  return std::clamp(rounded, 8, 4096);
}

Vec3 MgfChromaticityToRgb(double x, double y, bool* clipped) {
  const Vec3 xyz(x / y, 1.0, (1.0 - x - y) / y);
  Vec3 rgb = XyzToRgb() * xyz;
  bool clip = false;
  for (int c = 0; c < 3; ++c) {
    if (rgb[c] < -1e-9) clip = true;
    rgb[c] = std::max(rgb[c], 0.0);
  }
  if (clipped) *clipped = clip;
  return rgb / (IlluminanceLux(rgb) / kLumensPerWatt);
}

void ReadMgf(const std::string& path, const LoadOptions& options, Scene* scene,
             LoadWarnings* warnings, const MgfOptions& mgf) {
  Reader reader(options, mgf, scene, warnings);
  reader.ReadTop(path);
}

}  // namespace beamrad
