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
// own line-by-line reader (ReadAsciiOff, off_reader.cpp) fills the importer, because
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
//
// Files: this one (ReadPly, ReadOff; OpenMesh, faces → surfaces and
// materials), ply_check.cpp (the PLY pre-pass), off_reader.cpp (ASCII OFF,
// binary OFF checks); ply_internal.h declares what they share.
#include "io/ply_reader.h"

#include <OpenMesh/Core/IO/IOManager.hh>
#include <OpenMesh/Core/IO/MeshIO.hh>
#include <OpenMesh/Core/System/omstream.hh>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>
#include <tuple>

#include "io/ply_internal.h"
#include "util/error.h"

namespace beamrad {
namespace ply_internal {

std::vector<std::string> SplitWhite(const std::string& line) {
  std::vector<std::string> out;
  std::istringstream ss(line);
  std::string t;
  while (ss >> t) out.push_back(t);
  return out;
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

std::string Counted(long long n, const std::string& element) {
  const std::string s = std::to_string(n) + " ";
  if (element == "vertex") return s + (n == 1 ? "vertex" : "vertices");
  if (element == "face") return s + (n == 1 ? "face" : "faces");
  return s + "'" + element + "' element" + (n == 1 ? "" : "s");
}

}  // namespace ply_internal

namespace {

using namespace ply_internal;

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

/// The file's vertices, faces and colours: our pre-pass, then OpenMesh's
/// reader (but for ASCII OFF, which ReadAsciiOff has read), checked against
/// the counts the header declares.
void ReadIntoImporter(const std::string& path, const char* format, CollectingImporter* importer) {
  {
    std::ifstream probe(path, std::ios::binary);
    if (!probe) throw InputError(path, 0, "cannot open " + std::string(format) + " file");
  }
  const bool ply = std::string(format) == "PLY";
  bool ascii_off = false;  // read by ReadAsciiOff, not by OpenMesh
  if (ply)
    PrecheckPly(path);
  else if (!(ascii_off = ReadAsciiOff(path, importer)))
    CheckBinaryOff(path);
  OM::IO::Options opt = OM::IO::Options::VertexColor | OM::IO::Options::FaceColor;
  QuietOpenMesh quiet;
  if (!ascii_off && !OM::IO::IOManager().read(path, *importer, opt))
    throw InputError(path, 0,
                     std::string("OpenMesh could not read this ") + format +
                         " file (malformed, truncated or not " + format + ")");
  long declared_vertices, declared_faces;
  if (!ascii_off && DeclaredCounts(path, ply, &declared_vertices, &declared_faces) &&
      (size_t(declared_vertices) != importer->points.size() ||
       size_t(declared_faces) != importer->faces.size()))
    throw InputError(path, 0,
                     "truncated or malformed " + std::string(format) +
                         " file: its header declares " + std::to_string(declared_vertices) +
                         " vertices and " + std::to_string(declared_faces) + " faces, " +
                         std::to_string(importer->points.size()) + " and " +
                         std::to_string(importer->faces.size()) + " could be read");
  if (!importer->error.empty()) throw InputError(path, 0, importer->error);
}

/// Face f's own colour, else the rounded mean of its vertex colours when every
/// vertex has one, else none.
std::optional<Colour8> FaceColour(const CollectingImporter& importer, size_t f) {
  std::optional<Colour8> colour = importer.face_colours[f];
  if (!colour) {
    int sum[3] = {0, 0, 0}, count = 0;
    for (int vi : importer.faces[f]) {
      if (!importer.vertex_colours[vi]) continue;
      for (int c = 0; c < 3; ++c) sum[c] += (*importer.vertex_colours[vi])[c];
      ++count;
    }
    if (count == int(importer.faces[f].size()) && count > 0)
      colour = Colour8{uint8_t((sum[0] + count / 2) / count), uint8_t((sum[1] + count / 2) / count),
                       uint8_t((sum[2] + count / 2) / count)};
  }
  return colour;
}

/// (r, g, b or -1, --emit rule or -1) → Scene::materials index.
using MaterialIndex = std::map<std::tuple<int, int, int, int>, uint32_t>;

/// The material of a colour (none: default grey) and an --emit rule (-1:
/// none), added to the scene on first use.
uint32_t MaterialOf(const std::optional<Colour8>& colour, int rule, const LoadOptions& options,
                    Scene* scene, MaterialIndex* material_of) {
  auto key = colour ? std::make_tuple(int((*colour)[0]), int((*colour)[1]), int((*colour)[2]), rule)
                    : std::make_tuple(-1, -1, -1, rule);
  auto it = material_of->find(key);
  if (it == material_of->end()) {
    Material m;
    char name[64];
    if (colour) {
      std::snprintf(name, sizeof name, "#%02x%02x%02x", (*colour)[0], (*colour)[1], (*colour)[2]);
      m.reflectance = Rgb((*colour)[0], (*colour)[1], (*colour)[2]) / 255.0;
    } else {
      std::snprintf(name, sizeof name, "default");
      m.reflectance = Rgb(0.5);
    }
    m.name = name;
    if (rule >= 0) {
      m.emission = options.emitters[rule].emission;
      m.name += " emit '" + options.emitters[rule].text + "'";
    }
    it = material_of->emplace(key, uint32_t(scene->materials.size())).first;
    scene->materials.push_back(m);
  }
  return it->second;
}

void ReadWithOpenMesh(const std::string& path, const char* format, const LoadOptions& options,
                      Scene* scene, LoadWarnings* warnings) {
  CollectingImporter importer;
  ReadIntoImporter(path, format, &importer);

  MaterialIndex material_of;
  std::vector<int> rule_hits(options.emitters.size(), 0);
  for (size_t f = 0; f < importer.faces.size(); ++f) {
    Surface s;
    s.source = path + ": face " + std::to_string(f);
    for (int vi : importer.faces[f])
      s.polygon.push_back(ToSceneFrame(options, importer.points[vi]));

    const std::optional<Colour8> colour = FaceColour(importer, f);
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
    s.material = MaterialOf(colour, rule, options, scene, &material_of);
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
