// radiosity/io/ply_check.cpp — the PLY pre-pass: the header read line by line
// and checked as both its parsers (ours and OpenMesh's word-by-word one) must
// read it, then the body: a binary body's size, every value of an ASCII one.
//
// Checked before OpenMesh reads the file, because its readers do not: a PLY
// header without end_header (OpenMesh's header loop would never end), element
// counts that are negative or more than the file can hold, and, in ASCII
// files, every value — a finite decimal number, faces of at least 3 vertices
// with indices in range, no line missing. Such errors name the line. The
// errors are listed in ply_reader.cpp's file comment.
#include <algorithm>
#include <filesystem>
#include <fstream>

#include "io/ply_internal.h"
#include "util/error.h"
#include "util/parse.h"

namespace beamrad::ply_internal {
namespace {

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

/// The header as PrecheckPly reads it.
struct PlyHeader {
  std::string format;
  int format_line = 0;
  std::vector<PlyElement> elements;
};

/// Junk after the magic is a missing end_header, not a bad header line.
void RequireEndHeader(const std::string& path) {
  std::ifstream scan(path, std::ios::binary);
  std::string l;
  bool found = false;
  while (!found && std::getline(scan, l)) {
    const std::vector<std::string> t = SplitWhite(l);
    found = !t.empty() && t[0] == "end_header";
  }
  if (!found) throw InputError(path, 0, "no end_header line (truncated header, or not a PLY file)");
}

/// One header line being checked: its file, number, words and how to quote it.
struct PlyHeaderLine {
  const std::string& path;
  int number;
  const std::vector<std::string>& tok;
  const std::string& shown;  ///< the line, quoted, for messages
};

bool IsHeaderKeyword(const std::string& w) {
  return w == "format" || w == "element" || w == "property" || w == "comment" || w == "end_header";
}

/// "format TYPE VERSION".
void ReadFormatLine(const PlyHeaderLine& l, PlyHeader* h) {
  const std::vector<std::string>& tok = l.tok;
  // OpenMesh reads the version as a float: one out of float's range
  // (1e39) fails the stream and hangs its header loop. PLY has only 1.0.
  const std::string& v = tok.size() == 3 ? tok[2] : std::string();
  const bool version_ok = !v.empty() && v.size() <= 6 && v != "." &&
                          v.find_first_not_of("0123456789.") == std::string::npos &&
                          std::count(v.begin(), v.end(), '.') <= 1;
  if (!h->format.empty()) throw InputError(l.path, l.number, "a second format line");
  if (!version_ok)
    throw InputError(l.path, l.number,
                     "format line must be 'format TYPE VERSION' (e.g. 'format ascii 1.0'), "
                     "found " +
                         l.shown);
  h->format = tok[1];
  h->format_line = l.number;
  if (h->format != "ascii" && h->format != "binary_little_endian" &&
      h->format != "binary_big_endian")
    throw InputError(l.path, l.number,
                     "unknown PLY format '" + h->format.substr(0, 40) +
                         "' (expected ascii, binary_little_endian or binary_big_endian)");
}

/// "element NAME COUNT".
void ReadElementLine(const PlyHeaderLine& l, PlyHeader* h) {
  const std::vector<std::string>& tok = l.tok;
  long long count;
  if (tok.size() != 3)
    throw InputError(l.path, l.number, "element needs a name and a count, found " + l.shown);
  if (!ParseInteger(tok[2], &count))
    throw InputError(l.path, l.number,
                     "element count '" + tok[2].substr(0, 40) + "' is not an integer");
  if (count < 0)
    throw InputError(l.path, l.number, "negative count " + tok[2] + " of element '" + tok[1] + "'");
  if (count > 4294967295LL)  // OpenMesh reads counts as unsigned int
    throw InputError(l.path, l.number, "absurd count " + tok[2] + " of element '" + tok[1] + "'");
  h->elements.push_back({tok[1], count, {}, l.number});
}

/// "property [list T] T NAME", after an element.
void ReadPropertyLine(const PlyHeaderLine& l, PlyHeader* h) {
  const std::vector<std::string>& tok = l.tok;
  if (h->elements.empty()) throw InputError(l.path, l.number, "property before any element");
  PlyProperty p;
  if (tok.size() >= 2 && tok[1] == "list") {
    if (tok.size() != 5)
      throw InputError(
          l.path, l.number,
          "property list needs a length type, a value type and a name, found " + l.shown);
    p.list = true;
    p.count_bytes = PlyTypeBytes(tok[2]);
    p.value_bytes = PlyTypeBytes(tok[3]);
    p.name = tok[4];
  } else {
    if (tok.size() != 3)
      throw InputError(l.path, l.number, "property needs a type and a name, found " + l.shown);
    p.value_bytes = PlyTypeBytes(tok[1]);
    p.name = tok[2];
  }
  if (p.value_bytes == 0 || (p.list && p.count_bytes == 0))
    throw InputError(l.path, l.number, "unknown property type in " + l.shown);
  h->elements.back().properties.push_back(p);
}

/// Reads the header lines after "ply" from `in` (line_no counts them) and
/// checks each as both parsers must read it: one step per header keyword,
/// each with the checks that keep OpenMesh's word-by-word header reader from
/// looping or crashing.
PlyHeader ReadPlyHeader(std::istream& in, const std::string& path, int* line_no_out) {
  int& line_no = *line_no_out;
  std::string line;
  PlyHeader h;
  bool ended = false;
  while (!ended && std::getline(in, line)) {
    ++line_no;
    const std::vector<std::string> tok = SplitWhite(line);
    if (tok.empty()) continue;
    const std::string shown = "'" + line.substr(0, 80) + "'";
    const PlyHeaderLine l{path, line_no, tok, shown};
    if (h.format.empty() && tok[0] != "format")
      throw InputError(path, line_no, "expected the format line after 'ply', found " + shown);
    if (tok[0] == "end_header") {
      if (tok.size() != 1) throw InputError(path, line_no, "words after end_header: " + shown);
      ended = true;
    } else if (tok[0] == "format") {
      ReadFormatLine(l, &h);
    } else if (tok[0] == "element") {
      ReadElementLine(l, &h);
    } else if (tok[0] == "property") {
      ReadPropertyLine(l, &h);
    } else if (tok[0] == "obj_info") {
      for (const std::string& w : tok)
        if (IsHeaderKeyword(w))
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
  for (const PlyElement& e : h.elements)
    if (e.count > 0 && e.properties.empty())
      throw InputError(path, e.line,
                       "element '" + e.name.substr(0, 40) + "' declares " +
                           Counted(e.count, e.name) + " but no properties");

  return h;
}

/// A binary body must have room for what the header declares.
void CheckBinaryPlySize(std::istream& in, const std::string& path,
                        const std::vector<PlyElement>& elements) {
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
  if (!error && header_end >= 0 && needed > static_cast<long double>(size - uintmax_t(header_end)))
    throw InputError(path, 0,
                     "truncated PLY file or absurd element counts: the header declares " +
                         declared + ", more than the " +
                         std::to_string(size - uintmax_t(header_end)) + " bytes after it can hold");
}

/// Every value of an ASCII body: numbers, list lengths, vertex indices in
/// range, and one entry per line.
void CheckAsciiPlyBody(std::istream& in, const std::string& path, int line_no,
                       const std::vector<PlyElement>& elements) {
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
          if (!ParseDecimal(s, &x))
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
            if (!ParseDecimal(v, &x))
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

}  // namespace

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
  RequireEndHeader(path);
  const PlyHeader header = ReadPlyHeader(in, path, &line_no);
  const std::string& format = header.format;
  const int format_line = header.format_line;
  if (format == "binary_little_endian" || format == "binary_big_endian") {
    CheckBinaryPlySize(in, path, header.elements);
    return;
  }
  if (format != "ascii")
    throw InputError(path, format_line,
                     format.empty()
                         ? std::string("no format line in the PLY header")
                         : "unknown PLY format '" + format.substr(0, 40) +
                               "' (expected ascii, binary_little_endian or binary_big_endian)");

  CheckAsciiPlyBody(in, path, line_no, header.elements);
}

}  // namespace beamrad::ply_internal
