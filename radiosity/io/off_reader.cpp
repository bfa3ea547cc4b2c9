// radiosity/io/off_reader.cpp — OFF files: our line-by-line reader of ASCII OFF
// (header, counts, vertices, faces, colours), and the checks a binary OFF file
// must pass before OpenMesh reads it. Why ASCII OFF is not OpenMesh's, and the
// errors, are in ply_reader.cpp's file comment.
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <utility>

#include "io/ply_internal.h"
#include "util/error.h"
#include "util/parse.h"

namespace beamrad::ply_internal {
namespace {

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

/// What an ASCII OFF header declares: the per-vertex layout and the counts.
struct OffHeader {
  long long dims = 3;  ///< coordinates per vertex (3 or 4)
  long long vertices = 0, faces = 0;
  size_t normal = 0;     ///< values of a vertex normal (NOFF: 3)
  bool colours = false;  ///< COFF: a colour after each vertex
  size_t texcoords = 0;  ///< STOFF: 2 texture coordinates last
};

/// The counts after the keyword `keyword` (tok: the keyword's line, from
/// line *line_no of `in`): nV nF nE, nOFF's dimension first, on that line or
/// the following ones.
OffHeader ReadOffCounts(std::istream& in, const std::string& path, const std::string& keyword,
                        int* line_no, std::vector<std::string>* tok) {
  std::vector<std::pair<std::string, int>> header;  // tokens after the keyword, with lines
  for (size_t i = 1; i < tok->size(); ++i) header.push_back({(*tok)[i], *line_no});
  const bool n_dim = keyword.find('n') != std::string::npos;
  const size_t wanted = n_dim ? 4 : 3;
  while (header.size() < wanted && NextTokens(in, line_no, true, tok))
    for (const std::string& t : *tok) header.push_back({t, *line_no});
  if (header.size() < wanted)
    throw InputError(path, *line_no, "truncated OFF file: no vertex, face and edge counts");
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
  OffHeader h;
  h.dims = dims;
  h.vertices = counts[0];
  h.faces = counts[1];
  // Per vertex: coordinates, [normal], [colour], [texture coordinates].
  h.normal = keyword.find('N') != std::string::npos ? 3 : 0;
  h.colours = keyword.find('C') != std::string::npos;
  h.texcoords = keyword.find("ST") != std::string::npos ? 2 : 0;
  return h;
}

/// The vertex lines, one per vertex, into *importer.
void ReadOffVertices(std::istream& in, const std::string& path, const OffHeader& h, int* line_no,
                     CollectingImporter* importer) {
  std::vector<std::string> tok;
  const long long dims = h.dims, vertices = h.vertices;
  const size_t normal = h.normal, texcoords = h.texcoords;
  double x[3];
  for (long long i = 0; i < vertices; ++i) {
    if (!NextTokens(in, line_no, true, &tok))
      throw InputError(path, *line_no,
                       "truncated OFF file: it ends after " + std::to_string(i) + " of its " +
                           Counted(vertices, "vertex"));
    if (tok.size() < size_t(dims) + normal + texcoords)
      throw InputError(path, *line_no,
                       "vertex " + std::to_string(i) + " has " + std::to_string(tok.size()) +
                           " values (" + std::to_string(dims + normal + texcoords) + " needed)");
    for (size_t k = 0; k < tok.size(); ++k) {
      double v;
      if (!ParseDecimal(tok[k], &v))
        throw InputError(path, *line_no,
                         "vertex " + std::to_string(i) + ": " + NotANumber(tok[k], "OFF"));
      if (k < 3) x[k] = v;
    }
    importer->add_vertex(OM::Vec3d(x[0], x[1], x[2]));  // a 4OFF w is ignored, as OpenMesh did
    if (h.colours) {
      const size_t first = size_t(dims) + normal;
      if (auto c = OffColour(tok, first, tok.size() - first - texcoords))
        importer->vertex_colours.back() = c;
    }
  }
}

/// The face lines, one per face ("n i1 … in [colour]"), into *importer.
void ReadOffFaces(std::istream& in, const std::string& path, const OffHeader& h, int* line_no,
                  CollectingImporter* importer) {
  std::vector<std::string> tok;
  const long long vertices = h.vertices, faces = h.faces;
  OM::IO::BaseImporter::VHandles handles;
  for (long long i = 0; i < faces; ++i) {
    if (!NextTokens(in, line_no, true, &tok))
      throw InputError(path, *line_no,
                       "truncated OFF file: it ends after " + std::to_string(i) + " of its " +
                           Counted(faces, "face"));
    const std::string what = "face " + std::to_string(i);
    long long n;
    if (!ParseInteger(tok[0], &n) || n < 0)
      throw InputError(path, *line_no,
                       what + ": vertex count '" + tok[0].substr(0, 40) + "' is not a count");
    if (n < 3)
      throw InputError(path, *line_no, what + " has " + std::to_string(n) + " vertices (3 needed)");
    if (static_cast<long long>(tok.size()) < n + 1)
      throw InputError(path, *line_no,
                       what + ": " + std::to_string(n) + " vertices announced, " +
                           std::to_string(tok.size() - 1) + " given");
    handles.clear();
    for (size_t k = 1; k < tok.size(); ++k) {
      long long index;
      if (static_cast<long long>(k) > n) {
        double v;
        if (!ParseDecimal(tok[k], &v))
          throw InputError(path, *line_no, what + ": " + NotANumber(tok[k], "OFF"));
      } else if (!ParseInteger(tok[k], &index)) {
        throw InputError(path, *line_no,
                         what + ": vertex index '" + tok[k].substr(0, 40) + "' is not an integer");
      } else if (index < 0 || index >= vertices) {
        throw InputError(path, *line_no,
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
}

}  // namespace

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
  const OffHeader header = ReadOffCounts(in, path, keyword, &line_no, &tok);
  ReadOffVertices(in, path, header, &line_no, importer);
  ReadOffFaces(in, path, header, &line_no, importer);
  return true;
}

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

}  // namespace beamrad::ply_internal
