// radiosity/io/ply_reader.cpp — PLY and OFF scenes (PLY and binary OFF through OpenMesh).
//
// Reads: vertices (x y z), polygonal faces (any vertex count, one Surface
// each), and colours: a face's own colour (PLY face red/green/blue, OFF
// colour after the indices), else the mean of its vertex colours (PLY vertex
// red/green/blue, COFF), else none. Colours are 8-bit (float colours are
// scaled by 255) and become the diffuse reflectance ρ = colour / 255; a face
// without colour gets ρ = 0.5 grey (a counted warning). Neither format has
// emitters: the --emit rules (scene_io.h, LoadOptions::emitters) choose them,
// the first matching rule giving the face's emitted radiance Ke
// (W·sr⁻¹·m⁻²); a rule matching no face is a counted warning.
//
// OpenMesh's file readers feed a minimal importer of ours rather than a
// PolyMesh: a PolyMesh would reject (and reorder, "repair") non-manifold
// faces, which rooms have, e.g. a wall meeting a floor in a T. So every face
// of the file arrives, in file order, and Surface::source is "file: face K"
// with K the 0-based face index in the file. ASCII OFF is the exception: our
// own line-by-line reader (ReadAsciiOff) fills the importer, because
// OpenMesh's reads words, skips no '#' comments and leaves face colours
// unread, and misaligned it runs out of memory (see there). '#' comments
// and blank lines may appear anywhere in an ASCII OFF file; the counts may
// follow the keyword on its line.
//
// Units: file units, mapped by ToSceneFrame (--scale, --up).
// Errors (InputError naming the file, and the line where it applies): a
// missing 'ply'/OFF magic or PLY end_header; a PLY header line that is not
// exactly 'format TYPE VERSION' (the second line), 'element NAME COUNT',
// 'property [list T] T NAME', 'comment ...', 'obj_info ...' or 'end_header'
// (OpenMesh reads the header word by word, and hangs or crashes where the
// two readings differ); an element with entries but no properties; negative
// element counts or more than the file can hold; in ASCII files a value that
// is not a finite decimal number, a face with fewer than 3 vertices or an
// index out of range, truncation (a missing line), a PLY entry line with more
// values than its properties, extra words after the OFF counts; binary OFF other than plain 'OFF
// BINARY', or whose counts, face sizes or indices do not fit the file; then OpenMesh cannot read it
// (malformed, binary junk); a face index out of range; a face with fewer
// than 3 vertices; no faces. OpenMesh's own messages are silenced: the error
// is one line.
#include "io/ply_reader.h"

#include <OpenMesh/Core/IO/IOManager.hh>
#include <OpenMesh/Core/IO/MeshIO.hh>
#include <OpenMesh/Core/IO/importer/BaseImporter.hh>
#include <OpenMesh/Core/System/omstream.hh>
#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>
#include <tuple>

#include "util/error.h"

namespace beamrad {
namespace {

namespace OM = OpenMesh;

using Colour8 = std::array<uint8_t, 3>;

uint8_t ToByte(float f) {
  if (!(f >= 0)) return 0;
  if (f >= 1) return 255;
  return uint8_t(std::lround(f * 255.0f));
}

/// Collects what OpenMesh's readers deliver, without building a topology.
class CollectingImporter : public OM::IO::BaseImporter {
 public:
  std::vector<Vec3> points;
  std::vector<std::optional<Colour8>> vertex_colours;
  std::vector<std::vector<int>> faces;
  std::vector<std::optional<Colour8>> face_colours;
  std::string error;  ///< first problem seen, reported after reading

  OM::VertexHandle add_vertex(const OM::Vec3f& p) override {
    return add_vertex(OM::Vec3d(p[0], p[1], p[2]));
  }
  OM::VertexHandle add_vertex(const OM::Vec3d& p) override {
    points.emplace_back(p[0], p[1], p[2]);
    vertex_colours.emplace_back();
    return OM::VertexHandle(int(points.size()) - 1);
  }
  OM::VertexHandle add_vertex() override { return add_vertex(OM::Vec3d(0, 0, 0)); }
  OM::HalfedgeHandle add_edge(OM::VertexHandle, OM::VertexHandle) override {
    return OM::HalfedgeHandle();
  }
  OM::FaceHandle add_face(const VHandles& indices) override {
    std::vector<int> face;
    for (const OM::VertexHandle& vh : indices) {
      if (!vh.is_valid() || size_t(vh.idx()) >= points.size()) {
        if (error.empty())
          error = "face " + std::to_string(faces.size()) + ": vertex index " +
                  std::to_string(vh.idx()) + " out of range (" + std::to_string(points.size()) +
                  " vertices)";
      }
      face.push_back(vh.idx());
    }
    if (face.size() < 3 && error.empty())
      error = "face " + std::to_string(faces.size()) + " has " + std::to_string(face.size()) +
              " vertices (3 needed)";
    faces.push_back(std::move(face));
    face_colours.emplace_back();
    return OM::FaceHandle(int(faces.size()) - 1);
  }
  OM::FaceHandle add_face(OM::HalfedgeHandle) override { return OM::FaceHandle(); }
  void add_face_texcoords(OM::FaceHandle, OM::VertexHandle,
                          const std::vector<OM::Vec2f>&) override {}
  void add_face_texcoords(OM::FaceHandle, OM::VertexHandle,
                          const std::vector<OM::Vec3f>&) override {}
  void set_face_texindex(OM::FaceHandle, int) override {}
  void set_point(OM::VertexHandle vh, const OM::Vec3f& p) override {
    if (vh.is_valid() && size_t(vh.idx()) < points.size())
      points[vh.idx()] = Vec3(p[0], p[1], p[2]);
  }
  void set_halfedge(OM::VertexHandle, OM::HalfedgeHandle) override {}
  void set_normal(OM::VertexHandle, const OM::Vec3f&) override {}
  void set_normal(OM::VertexHandle, const OM::Vec3d&) override {}
  void set_color(OM::VertexHandle vh, const OM::Vec3uc& c) override {
    SetVertex(vh, Colour8{c[0], c[1], c[2]});
  }
  void set_color(OM::VertexHandle vh, const OM::Vec4uc& c) override {
    SetVertex(vh, Colour8{c[0], c[1], c[2]});
  }
  void set_color(OM::VertexHandle vh, const OM::Vec3f& c) override {
    SetVertex(vh, Colour8{ToByte(c[0]), ToByte(c[1]), ToByte(c[2])});
  }
  void set_color(OM::VertexHandle vh, const OM::Vec4f& c) override {
    SetVertex(vh, Colour8{ToByte(c[0]), ToByte(c[1]), ToByte(c[2])});
  }
  void set_texcoord(OM::VertexHandle, const OM::Vec2f&) override {}
  void set_status(OM::VertexHandle, const OM::Attributes::StatusInfo&) override {}
  void set_next(OM::HalfedgeHandle, OM::HalfedgeHandle) override {}
  void set_face(OM::HalfedgeHandle, OM::FaceHandle) override {}
  void request_face_texcoords2D() override {}
  void set_texcoord(OM::HalfedgeHandle, const OM::Vec2f&) override {}
  void set_texcoord(OM::VertexHandle, const OM::Vec3f&) override {}
  void set_texcoord(OM::HalfedgeHandle, const OM::Vec3f&) override {}
  void set_status(OM::HalfedgeHandle, const OM::Attributes::StatusInfo&) override {}
  void set_color(OM::EdgeHandle, const OM::Vec3uc&) override {}
  void set_color(OM::EdgeHandle, const OM::Vec4uc&) override {}
  void set_color(OM::EdgeHandle, const OM::Vec3f&) override {}
  void set_color(OM::EdgeHandle, const OM::Vec4f&) override {}
  void set_status(OM::EdgeHandle, const OM::Attributes::StatusInfo&) override {}
  void set_normal(OM::FaceHandle, const OM::Vec3f&) override {}
  void set_normal(OM::FaceHandle, const OM::Vec3d&) override {}
  void set_color(OM::FaceHandle fh, const OM::Vec3uc& c) override {
    SetFace(fh, Colour8{c[0], c[1], c[2]});
  }
  void set_color(OM::FaceHandle fh, const OM::Vec4uc& c) override {
    SetFace(fh, Colour8{c[0], c[1], c[2]});
  }
  void set_color(OM::FaceHandle fh, const OM::Vec3f& c) override {
    SetFace(fh, Colour8{ToByte(c[0]), ToByte(c[1]), ToByte(c[2])});
  }
  void set_color(OM::FaceHandle fh, const OM::Vec4f& c) override {
    SetFace(fh, Colour8{ToByte(c[0]), ToByte(c[1]), ToByte(c[2])});
  }
  void set_status(OM::FaceHandle, const OM::Attributes::StatusInfo&) override {}
  void add_texture_information(int, std::string) override {}
  size_t n_vertices() const override { return points.size(); }
  size_t n_faces() const override { return faces.size(); }
  size_t n_edges() const override { return 0; }

 private:
  void SetVertex(OM::VertexHandle vh, const Colour8& c) {
    if (vh.is_valid() && size_t(vh.idx()) < vertex_colours.size()) vertex_colours[vh.idx()] = c;
  }
  void SetFace(OM::FaceHandle fh, const Colour8& c) {
    if (fh.is_valid() && size_t(fh.idx()) < face_colours.size()) face_colours[fh.idx()] = c;
  }
};

/// Element counts the file's header declares, or false if they cannot be read
/// (OpenMesh then judges the file). Lets us catch truncation, which OpenMesh's
/// readers do not always notice.
bool DeclaredCounts(const std::string& path, bool ply, long* vertices, long* faces) {
  std::ifstream in(path, std::ios::binary);
  std::string line;
  if (ply) {
    *vertices = *faces = -1;
    for (int n = 0; n < 10000 && std::getline(in, line); ++n) {
      std::istringstream ss(line);
      std::string word, element;
      long count;
      ss >> word;
      if (word == "end_header") return *vertices >= 0 && *faces >= 0;
      if (word == "element" && ss >> element >> count) {
        if (element == "vertex") *vertices = count;
        if (element == "face") *faces = count;
      }
    }
    return false;
  }
  // OFF: keyword (possibly followed by the counts), '#' comments, then nV nF nE.
  std::vector<std::string> tokens;
  for (int n = 0; n < 1000 && tokens.size() < 4 && std::getline(in, line); ++n) {
    line = line.substr(0, line.find('#'));
    std::istringstream ss(line);
    std::string t;
    while (tokens.size() < 4 && ss >> t) tokens.push_back(t);
  }
  if (tokens.size() < 3 || tokens[0].find("OFF") == std::string::npos) return false;
  if (tokens.size() > 1 && tokens[1] == "BINARY") return false;
  size_t first = 1;
  char* end = nullptr;
  *vertices = std::strtol(tokens[first].c_str(), &end, 10);
  if (*end) return false;
  *faces = std::strtol(tokens[first + 1].c_str(), &end, 10);
  return *end == 0;
}

// --- pre-pass ------------------------------------------------------------------
//
// Checked before OpenMesh reads the file, because its readers do not: a PLY
// header without end_header (OpenMesh's header loop would never end), element
// counts that are negative or more than the file can hold (an OFF reader loop
// of 2^32 iterations), and, in ASCII files, every value — a finite decimal
// number, faces of at least 3 vertices with indices in range, no line missing.
// Such errors name the line.

std::vector<std::string> SplitWhite(const std::string& line) {
  std::vector<std::string> out;
  std::istringstream ss(line);
  std::string t;
  while (ss >> t) out.push_back(t);
  return out;
}

bool ParseFinite(const std::string& s, double* out) {
  if (s.empty() || s.find_first_not_of("0123456789+-.eE") != std::string::npos) return false;
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (end != s.c_str() + s.size() || !std::isfinite(v)) return false;
  *out = v;
  return true;
}

bool ParseInteger(const std::string& s, long long* out) {
  if (s.empty() || s.find_first_not_of("0123456789+-") != std::string::npos) return false;
  char* end = nullptr;
  errno = 0;
  const long long v = std::strtoll(s.c_str(), &end, 10);
  if (end != s.c_str() + s.size() || errno == ERANGE) return false;
  *out = v;
  return true;
}

/// "'nan' is not a finite number", or "binary data ..." for unprintable bytes.
std::string NotANumber(const std::string& token, const char* format) {
  for (unsigned char c : token)
    if (c < 0x20 || c >= 0x7f)
      return std::string("binary data where a number belongs (not an ASCII ") + format + " file?)";
  return "'" + token.substr(0, 40) + "' is not a finite number";
}

/// Next line with a token, '#' comments removed where `hash_comments`.
bool NextTokens(std::istream& in, int* line_no, bool hash_comments,
                std::vector<std::string>* tokens) {
  std::string line;
  while (std::getline(in, line)) {
    ++*line_no;
    if (hash_comments) line = line.substr(0, line.find('#'));
    *tokens = SplitWhite(line);
    if (!tokens->empty()) return true;
  }
  return false;
}

struct PlyProperty {
  bool list = false;
  int count_bytes = 0;  ///< list length type (lists only)
  int value_bytes = 0;
  std::string name;
};
struct PlyElement {
  std::string name;
  long long count = 0;
  std::vector<PlyProperty> properties;
  int line = 0;  ///< of its header line
};

int PlyTypeBytes(const std::string& t) {
  if (t == "char" || t == "uchar" || t == "int8" || t == "uint8") return 1;
  if (t == "short" || t == "ushort" || t == "int16" || t == "uint16") return 2;
  if (t == "int" || t == "uint" || t == "int32" || t == "uint32" || t == "float" || t == "float32")
    return 4;
  if (t == "double" || t == "float64") return 8;
  return 0;
}

std::string Counted(long long n, const std::string& element) {
  const std::string s = std::to_string(n) + " ";
  if (element == "vertex") return s + (n == 1 ? "vertex" : "vertices");
  if (element == "face") return s + (n == 1 ? "face" : "faces");
  return s + "'" + element + "' element" + (n == 1 ? "" : "s");
}

void PrecheckPly(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::string line;
  int line_no = 0;
  if (!std::getline(in, line)) throw InputError(path, 0, "empty file, not a PLY file");
  ++line_no;
  if (line != "ply" && line != "ply\r")
    throw InputError(path, 1, "not a PLY file (the first line is not 'ply')");
  // OpenMesh reads the header as a stream of words, not lines: it takes the
  // three words after "ply" as format, type and version, skips words it does
  // not know one at a time (so a keyword later in such a line counts), and
  // loops forever on a word it cannot extract (a version or a count that is no
  // number) or crashes on a property before any element. So every header line
  // must be exactly what both parsers read the same way.
  {  // Junk after the magic is a missing end_header, not a bad header line.
    std::ifstream scan(path, std::ios::binary);
    std::string l;
    bool found = false;
    while (!found && std::getline(scan, l)) {
      const std::vector<std::string> t = SplitWhite(l);
      found = !t.empty() && t[0] == "end_header";
    }
    if (!found)
      throw InputError(path, 0, "no end_header line (truncated header, or not a PLY file)");
  }
  std::string format;
  int format_line = 0;
  std::vector<PlyElement> elements;
  bool ended = false;
  auto is_keyword = [](const std::string& w) {
    return w == "format" || w == "element" || w == "property" || w == "comment" ||
           w == "end_header";
  };
  while (!ended && std::getline(in, line)) {
    ++line_no;
    const std::vector<std::string> tok = SplitWhite(line);
    if (tok.empty()) continue;
    const std::string shown = "'" + line.substr(0, 80) + "'";
    if (format.empty() && tok[0] != "format")
      throw InputError(path, line_no, "expected the format line after 'ply', found " + shown);
    if (tok[0] == "end_header") {
      if (tok.size() != 1) throw InputError(path, line_no, "words after end_header: " + shown);
      ended = true;
    } else if (tok[0] == "format") {
      // OpenMesh reads the version as a float: one out of float's range
      // (1e39) fails the stream and hangs its header loop. PLY has only 1.0.
      const std::string& v = tok.size() == 3 ? tok[2] : std::string();
      const bool version_ok = !v.empty() && v.size() <= 6 && v != "." &&
                              v.find_first_not_of("0123456789.") == std::string::npos &&
                              std::count(v.begin(), v.end(), '.') <= 1;
      if (!format.empty()) throw InputError(path, line_no, "a second format line");
      if (!version_ok)
        throw InputError(path, line_no,
                         "format line must be 'format TYPE VERSION' (e.g. 'format ascii 1.0'), "
                         "found " +
                             shown);
      format = tok[1];
      format_line = line_no;
      if (format != "ascii" && format != "binary_little_endian" && format != "binary_big_endian")
        throw InputError(path, line_no,
                         "unknown PLY format '" + format.substr(0, 40) +
                             "' (expected ascii, binary_little_endian or binary_big_endian)");
    } else if (tok[0] == "element") {
      long long count;
      if (tok.size() != 3)
        throw InputError(path, line_no, "element needs a name and a count, found " + shown);
      if (!ParseInteger(tok[2], &count))
        throw InputError(path, line_no,
                         "element count '" + tok[2].substr(0, 40) + "' is not an integer");
      if (count < 0)
        throw InputError(path, line_no,
                         "negative count " + tok[2] + " of element '" + tok[1] + "'");
      if (count > 4294967295LL)  // OpenMesh reads counts as unsigned int
        throw InputError(path, line_no, "absurd count " + tok[2] + " of element '" + tok[1] + "'");
      elements.push_back({tok[1], count, {}, line_no});
    } else if (tok[0] == "property") {
      if (elements.empty()) throw InputError(path, line_no, "property before any element");
      PlyProperty p;
      if (tok.size() >= 2 && tok[1] == "list") {
        if (tok.size() != 5)
          throw InputError(
              path, line_no,
              "property list needs a length type, a value type and a name, found " + shown);
        p.list = true;
        p.count_bytes = PlyTypeBytes(tok[2]);
        p.value_bytes = PlyTypeBytes(tok[3]);
        p.name = tok[4];
      } else {
        if (tok.size() != 3)
          throw InputError(path, line_no, "property needs a type and a name, found " + shown);
        p.value_bytes = PlyTypeBytes(tok[1]);
        p.name = tok[2];
      }
      if (p.value_bytes == 0 || (p.list && p.count_bytes == 0))
        throw InputError(path, line_no, "unknown property type in " + shown);
      elements.back().properties.push_back(p);
    } else if (tok[0] == "obj_info") {
      for (const std::string& w : tok)
        if (is_keyword(w))
          throw InputError(path, line_no, "header keyword '" + w + "' inside an obj_info line");
    } else if (tok[0] != "comment") {
      throw InputError(path, line_no,
                       "unknown PLY header line " + shown +
                           " (expected element, property, comment, obj_info or "
                           "end_header)");
    }
  }
  if (!ended) throw InputError(path, 0, "no end_header line (truncated header, or not a PLY file)");
  // Entries without properties take no bytes, so the size check below cannot
  // bound their count, and OpenMesh would loop over all of them.
  for (const PlyElement& e : elements)
    if (e.count > 0 && e.properties.empty())
      throw InputError(path, e.line,
                       "element '" + e.name.substr(0, 40) + "' declares " +
                           Counted(e.count, e.name) + " but no properties");

  if (format == "binary_little_endian" || format == "binary_big_endian") {
    // Every element takes at least its scalar values and its list lengths.
    long double needed = 0;
    std::string declared;
    for (const PlyElement& e : elements) {
      long long bytes = 0;
      for (const PlyProperty& p : e.properties) bytes += p.list ? p.count_bytes : p.value_bytes;
      needed += static_cast<long double>(e.count) * bytes;
      declared += (declared.empty() ? "" : ", ") + Counted(e.count, e.name);
    }
    const std::streamoff header_end = in.tellg();
    std::error_code error;
    const uintmax_t size = std::filesystem::file_size(path, error);
    if (!error && header_end >= 0 &&
        needed > static_cast<long double>(size - uintmax_t(header_end)))
      throw InputError(path, 0,
                       "truncated PLY file or absurd element counts: the header declares " +
                           declared + ", more than the " +
                           std::to_string(size - uintmax_t(header_end)) +
                           " bytes after it can hold");
    return;
  }
  if (format != "ascii")
    throw InputError(path, format_line,
                     format.empty()
                         ? std::string("no format line in the PLY header")
                         : "unknown PLY format '" + format.substr(0, 40) +
                               "' (expected ascii, binary_little_endian or binary_big_endian)");

  long long vertices = 0;
  for (const PlyElement& e : elements)
    if (e.name == "vertex") vertices = e.count;
  std::vector<std::string> tok;
  int extra_line = 0;  ///< the first entry with values left over, and its message
  std::string extra;
  for (const PlyElement& e : elements) {
    for (long long i = 0; i < e.count; ++i) {
      if (!NextTokens(in, &line_no, false, &tok))
        throw InputError(path, line_no,
                         "truncated PLY file: it ends after " + std::to_string(i) + " of its " +
                             Counted(e.count, e.name));
      const std::string what = e.name + " " + std::to_string(i);
      size_t t = 0;
      auto next = [&]() -> const std::string& {
        if (t >= tok.size())
          throw InputError(path, line_no, what + ": too few values (truncated or malformed line)");
        return tok[t++];
      };
      for (const PlyProperty& p : e.properties) {
        double x;
        if (!p.list) {
          const std::string& s = next();
          if (!ParseFinite(s, &x))
            throw InputError(path, line_no, what + ": " + NotANumber(s, "PLY"));
          continue;
        }
        long long n;
        const std::string& s = next();
        if (!ParseInteger(s, &n) || n < 0)
          throw InputError(path, line_no,
                           what + ": list length '" + s.substr(0, 40) + "' is not a count");
        const bool indices =
            e.name == "face" && (p.name == "vertex_indices" || p.name == "vertex_index");
        if (indices && n < 3)
          throw InputError(path, line_no,
                           what + " has " + std::to_string(n) + " vertices (3 needed)");
        for (long long k = 0; k < n; ++k) {
          const std::string& v = next();
          long long index;
          if (!indices) {
            if (!ParseFinite(v, &x))
              throw InputError(path, line_no, what + ": " + NotANumber(v, "PLY"));
          } else if (!ParseInteger(v, &index)) {
            throw InputError(path, line_no,
                             what + ": vertex index '" + v.substr(0, 40) + "' is not an integer");
          } else if (index < 0 || index >= vertices) {
            throw InputError(path, line_no,
                             what + ": vertex index " + v + " out of range (" +
                                 std::to_string(vertices) + " vertices)");
          }
        }
      }
      // OpenMesh reads words, not lines: a value left over would shift every
      // later one (a coordinate taken for a list length: gigabytes of indices).
      // Reported after the whole pass, so that absurd counts read as truncation.
      if (t != tok.size() && extra.empty()) {
        extra_line = line_no;
        extra = what + ": " + std::to_string(tok.size() - t) +
                " values more than its properties (one entry per line)";
      }
    }
  }
  if (!extra.empty()) throw InputError(path, extra_line, extra);
}

/// A colour given as 3 or 4 values after a vertex's coordinates or a face's
/// indices (OFF): 8-bit integers, or floats in [0, 1] when the first value has
/// a '.' (OpenMesh's rule). Other value counts (a colour-map index) mean none.
std::optional<Colour8> OffColour(const std::vector<std::string>& tok, size_t first, size_t count) {
  if (count != 3 && count != 4) return std::nullopt;
  const bool floats = tok[first].find('.') != std::string::npos;
  Colour8 c{};
  for (size_t i = 0; i < 3; ++i) {
    const double v = std::strtod(tok[first + i].c_str(), nullptr);
    c[i] = floats ? ToByte(float(v)) : uint8_t(std::clamp(v, 0.0, 255.0));
  }
  return c;
}

/// Reads an ASCII OFF file into *importer, line by line, checking every value
/// (errors name the line). OpenMesh's OFF reader is not used for ASCII files:
/// it reads words, not lines, skips no comments, ignores counts on the
/// keyword line and leaves face colours unread, so a file that is valid line
/// by line could misalign it onto a negative number read as an unsigned
/// vertex count (four billion indices: out of memory). Binary OFF goes to
/// OpenMesh after CheckBinaryOff. Returns false for a binary file.
bool ReadAsciiOff(const std::string& path, CollectingImporter* importer) {
  std::ifstream in(path, std::ios::binary);
  int line_no = 0;
  std::vector<std::string> tok;
  if (!NextTokens(in, &line_no, true, &tok))
    throw InputError(path, 0, "empty file, not an OFF file");
  // [ST][C][N][4][n]OFF; nOFF gives the dimension before the counts.
  const std::string keyword = tok[0];
  const size_t off = keyword.rfind("OFF");
  if (off == std::string::npos || off + 3 != keyword.size() ||
      keyword.substr(0, off).find_first_not_of("STCN4n") != std::string::npos)
    throw InputError(path, line_no, "not an OFF file (the first word is not OFF, COFF, NOFF, ...)");
  if (tok.size() > 1 && tok[1] == "BINARY") return false;
  std::vector<std::pair<std::string, int>> header;  // tokens after the keyword, with lines
  for (size_t i = 1; i < tok.size(); ++i) header.push_back({tok[i], line_no});
  const bool n_dim = keyword.find('n') != std::string::npos;
  const size_t wanted = n_dim ? 4 : 3;
  while (header.size() < wanted && NextTokens(in, &line_no, true, &tok))
    for (const std::string& t : tok) header.push_back({t, line_no});
  if (header.size() < wanted)
    throw InputError(path, line_no, "truncated OFF file: no vertex, face and edge counts");
  if (header.size() > wanted)
    throw InputError(
        path, header[wanted].second,
        "unexpected '" + header[wanted].first.substr(0, 40) + "' after the OFF header counts");
  long long dims = keyword.find('4') != std::string::npos ? 4 : 3;
  long long counts[3];
  for (size_t i = 0; i < wanted; ++i) {
    long long v;
    if (!ParseInteger(header[i].first, &v))
      throw InputError(
          path, header[i].second,
          "OFF header count '" + header[i].first.substr(0, 40) + "' is not an integer");
    if (v < 0)
      throw InputError(path, header[i].second,
                       "negative count " + header[i].first + " in the OFF header");
    if (n_dim && i == 0)
      dims = v + (dims == 4 ? 1 : 0);
    else
      counts[i - (n_dim ? 1 : 0)] = v;
  }
  if (dims < 3 || dims > 4)
    throw InputError(path, header[0].second,
                     "OFF vertices of dimension " + std::to_string(dims) + " (3 or 4 supported)");
  const long long vertices = counts[0], faces = counts[1];
  // Per vertex: coordinates, [normal], [colour], [texture coordinates].
  const size_t normal = keyword.find('N') != std::string::npos ? 3 : 0;
  const bool colours = keyword.find('C') != std::string::npos;
  const size_t texcoords = keyword.find("ST") != std::string::npos ? 2 : 0;
  double x[3];
  for (long long i = 0; i < vertices; ++i) {
    if (!NextTokens(in, &line_no, true, &tok))
      throw InputError(path, line_no,
                       "truncated OFF file: it ends after " + std::to_string(i) + " of its " +
                           Counted(vertices, "vertex"));
    if (tok.size() < size_t(dims) + normal + texcoords)
      throw InputError(path, line_no,
                       "vertex " + std::to_string(i) + " has " + std::to_string(tok.size()) +
                           " values (" + std::to_string(dims + normal + texcoords) + " needed)");
    for (size_t k = 0; k < tok.size(); ++k) {
      double v;
      if (!ParseFinite(tok[k], &v))
        throw InputError(path, line_no,
                         "vertex " + std::to_string(i) + ": " + NotANumber(tok[k], "OFF"));
      if (k < 3) x[k] = v;
    }
    importer->add_vertex(OM::Vec3d(x[0], x[1], x[2]));  // a 4OFF w is ignored, as OpenMesh did
    if (colours) {
      const size_t first = size_t(dims) + normal;
      if (auto c = OffColour(tok, first, tok.size() - first - texcoords))
        importer->vertex_colours.back() = c;
    }
  }
  OM::IO::BaseImporter::VHandles handles;
  for (long long i = 0; i < faces; ++i) {
    if (!NextTokens(in, &line_no, true, &tok))
      throw InputError(path, line_no,
                       "truncated OFF file: it ends after " + std::to_string(i) + " of its " +
                           Counted(faces, "face"));
    const std::string what = "face " + std::to_string(i);
    long long n;
    if (!ParseInteger(tok[0], &n) || n < 0)
      throw InputError(path, line_no,
                       what + ": vertex count '" + tok[0].substr(0, 40) + "' is not a count");
    if (n < 3)
      throw InputError(path, line_no, what + " has " + std::to_string(n) + " vertices (3 needed)");
    if (static_cast<long long>(tok.size()) < n + 1)
      throw InputError(path, line_no,
                       what + ": " + std::to_string(n) + " vertices announced, " +
                           std::to_string(tok.size() - 1) + " given");
    handles.clear();
    for (size_t k = 1; k < tok.size(); ++k) {
      long long index;
      if (static_cast<long long>(k) > n) {
        double v;
        if (!ParseFinite(tok[k], &v))
          throw InputError(path, line_no, what + ": " + NotANumber(tok[k], "OFF"));
      } else if (!ParseInteger(tok[k], &index)) {
        throw InputError(path, line_no,
                         what + ": vertex index '" + tok[k].substr(0, 40) + "' is not an integer");
      } else if (index < 0 || index >= vertices) {
        throw InputError(path, line_no,
                         what + ": vertex index " + tok[k] + " out of range (" +
                             std::to_string(vertices) + " vertices)");
      } else {
        handles.push_back(OM::VertexHandle(int(index)));
      }
    }
    importer->add_face(handles);
    if (auto c = OffColour(tok, size_t(n) + 1, tok.size() - size_t(n) - 1))
      importer->face_colours.back() = c;
  }
  return true;
}

/// Binary OFF (OpenMesh reads it): only plain "OFF BINARY", whose records
/// OpenMesh 9 reads as 3 float coordinates per vertex and, per face, a count
/// and that many indices, all 32-bit little-endian. Its face loop does not
/// stop at the end of the file, so the counts, every face's size and every
/// index are checked here against the bytes the file has.
void CheckBinaryOff(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::string keyword_line;
  std::getline(in, keyword_line);
  if (SplitWhite(keyword_line) != std::vector<std::string>{"OFF", "BINARY"})
    throw InputError(path, 1,
                     "binary OFF is supported only as plain 'OFF BINARY' (found '" +
                         keyword_line.substr(0, 40) + "')");
  auto u32 = [&](uint32_t* v) {
    unsigned char b[4];
    if (!in.read(reinterpret_cast<char*>(b), 4)) return false;
    *v = uint32_t(b[0]) | uint32_t(b[1]) << 8 | uint32_t(b[2]) << 16 | uint32_t(b[3]) << 24;
    return true;
  };
  uint32_t nv, nf, ne;
  if (!u32(&nv) || !u32(&nf) || !u32(&ne))
    throw InputError(path, 0, "truncated binary OFF file: no vertex, face and edge counts");
  const std::streamoff data = in.tellg();
  std::error_code error;
  const uintmax_t size = std::filesystem::file_size(path, error);
  if (error || uintmax_t(data) + 12ull * nv + 16ull * nf > size)
    throw InputError(path, 0,
                     "truncated binary OFF file or absurd counts: " + Counted(nv, "vertex") +
                         " and " + Counted(nf, "face") + " cannot fit in its " +
                         std::to_string(size) + " bytes");
  in.seekg(data + std::streamoff(12ull * nv));
  for (uint32_t f = 0; f < nf; ++f) {
    uint32_t n = 0, index = 0;
    const std::string what = "binary OFF face " + std::to_string(f);
    if (!u32(&n)) throw InputError(path, 0, "truncated binary OFF file at " + what);
    if (n < 3)
      throw InputError(path, 0, what + " has " + std::to_string(n) + " vertices (3 needed)");
    if (uintmax_t(in.tellg()) + 4ull * n > size)
      throw InputError(path, 0,
                       what + ": " + std::to_string(n) + " vertices do not fit in the file");
    for (uint32_t k = 0; k < n; ++k)
      if (!u32(&index) || index >= nv)
        throw InputError(path, 0,
                         what + ": vertex index " + std::to_string(index) + " out of range (" +
                             std::to_string(nv) + " vertices)");
  }
}

/// Silences OpenMesh's own stderr chatter ("Unexpected end of file while
/// reading.") while it lives: beamrad reports one error line of its own.
class QuietOpenMesh {
 public:
  QuietOpenMesh()
      : err_(::omerr().is_enabled()), log_(::omlog().is_enabled()), out_(::omout().is_enabled()) {
    ::omerr().disable();
    ::omlog().disable();
    ::omout().disable();
  }
  ~QuietOpenMesh() {
    if (err_) ::omerr().enable();
    if (log_) ::omlog().enable();
    if (out_) ::omout().enable();
  }
  QuietOpenMesh(const QuietOpenMesh&) = delete;
  QuietOpenMesh& operator=(const QuietOpenMesh&) = delete;

 private:
  bool err_, log_, out_;
};

void ReadWithOpenMesh(const std::string& path, const char* format, const LoadOptions& options,
                      Scene* scene, LoadWarnings* warnings) {
  {
    std::ifstream probe(path, std::ios::binary);
    if (!probe) throw InputError(path, 0, "cannot open " + std::string(format) + " file");
  }
  CollectingImporter importer;
  const bool ply = std::string(format) == "PLY";
  bool ascii_off = false;  // read by ReadAsciiOff, not by OpenMesh
  if (ply)
    PrecheckPly(path);
  else if (!(ascii_off = ReadAsciiOff(path, &importer)))
    CheckBinaryOff(path);
  OM::IO::Options opt = OM::IO::Options::VertexColor | OM::IO::Options::FaceColor;
  QuietOpenMesh quiet;
  if (!ascii_off && !OM::IO::IOManager().read(path, importer, opt))
    throw InputError(path, 0,
                     std::string("OpenMesh could not read this ") + format +
                         " file (malformed, truncated or not " + format + ")");
  long declared_vertices, declared_faces;
  if (!ascii_off && DeclaredCounts(path, ply, &declared_vertices, &declared_faces) &&
      (size_t(declared_vertices) != importer.points.size() ||
       size_t(declared_faces) != importer.faces.size()))
    throw InputError(path, 0,
                     "truncated or malformed " + std::string(format) +
                         " file: its header declares " + std::to_string(declared_vertices) +
                         " vertices and " + std::to_string(declared_faces) + " faces, " +
                         std::to_string(importer.points.size()) + " and " +
                         std::to_string(importer.faces.size()) + " could be read");
  if (!importer.error.empty()) throw InputError(path, 0, importer.error);

  std::map<std::tuple<int, int, int, int>, uint32_t> material_of;  // (r, g, b or -1, rule)
  std::vector<int> rule_hits(options.emitters.size(), 0);
  for (size_t f = 0; f < importer.faces.size(); ++f) {
    Surface s;
    s.source = path + ": face " + std::to_string(f);
    for (int vi : importer.faces[f])
      s.polygon.push_back(ToSceneFrame(options, importer.points[vi]));

    std::optional<Colour8> colour = importer.face_colours[f];
    if (!colour) {
      int sum[3] = {0, 0, 0}, count = 0;
      for (int vi : importer.faces[f]) {
        if (!importer.vertex_colours[vi]) continue;
        for (int c = 0; c < 3; ++c) sum[c] += (*importer.vertex_colours[vi])[c];
        ++count;
      }
      if (count == int(importer.faces[f].size()) && count > 0)
        colour =
            Colour8{uint8_t((sum[0] + count / 2) / count), uint8_t((sum[1] + count / 2) / count),
                    uint8_t((sum[2] + count / 2) / count)};
    }
    if (!colour)
      warnings->Add("gave {count} faces without a colour the default grey (reflectance 0.5)",
                    s.source);

    int rule = -1;
    const Vec3 centroid = PolygonCentroidOfVertices(s.polygon);
    for (size_t r = 0; r < options.emitters.size(); ++r) {
      if (options.emitters[r].Matches(centroid, colour ? &*colour : nullptr)) {
        rule = int(r);
        ++rule_hits[r];
        break;
      }
    }

    auto key = colour
                   ? std::make_tuple(int((*colour)[0]), int((*colour)[1]), int((*colour)[2]), rule)
                   : std::make_tuple(-1, -1, -1, rule);
    auto it = material_of.find(key);
    if (it == material_of.end()) {
      Material m;
      char name[64];
      if (colour) {
        std::snprintf(name, sizeof name, "#%02x%02x%02x", (*colour)[0], (*colour)[1], (*colour)[2]);
        m.reflectance = Vec3((*colour)[0], (*colour)[1], (*colour)[2]) / 255.0;
      } else {
        std::snprintf(name, sizeof name, "default");
        m.reflectance = Vec3(0.5);
      }
      m.name = name;
      if (rule >= 0) {
        m.emission = options.emitters[rule].emission;
        m.name += " emit '" + options.emitters[rule].text + "'";
      }
      it = material_of.emplace(key, uint32_t(scene->materials.size())).first;
      scene->materials.push_back(m);
    }
    s.material = it->second;
    scene->surfaces.push_back(std::move(s));
  }
  for (size_t r = 0; r < options.emitters.size(); ++r)
    if (rule_hits[r] == 0)
      warnings->Add("--emit '" + options.emitters[r].text + "' matched no face", "", 1);
}

}  // namespace

void ReadPly(const std::string& path, const LoadOptions& options, Scene* scene,
             LoadWarnings* warnings) {
  ReadWithOpenMesh(path, "PLY", options, scene, warnings);
}

void ReadOff(const std::string& path, const LoadOptions& options, Scene* scene,
             LoadWarnings* warnings) {
  ReadWithOpenMesh(path, "OFF", options, scene, warnings);
}

}  // namespace beamrad
