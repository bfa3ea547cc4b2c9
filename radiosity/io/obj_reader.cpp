// radiosity/io/obj_reader.cpp — Wavefront OBJ + MTL scenes.
//
// Reads: `v` (x y z, optional w or r g b ignored), `f` polygons (kept as
// polygons, one Surface each: indices v, v/vt, v//vn, v/vt/vn, negative =
// relative), `g`/`o` names (Surface::name, as tinyobjloader names its shapes),
// `usemtl`, `mtllib`. Other statements (vt, vn, s, l, p, curves, …) are
// accepted; unknown ones are a counted warning. Parsing is tinyobjloader's
// (triangulate = false), preceded by a strict pre-pass of our own over the OBJ
// and MTL text, because tinyobjloader gives no line numbers and silently
// accepts broken input.
//
// MTL: `Kd` = diffuse reflectance ρ per channel, must lie in [0, 1]; `Ke` =
// emitted radiance W·sr⁻¹·m⁻² per channel, must be ≥ 0 (read by the pre-pass,
// so one value means grey, as the MTL specification says). A material without
// Kd reflects nothing (tinyobjloader's default 0). Faces before any usemtl
// get a default grey material (ρ = 0.5, name "default"), a counted warning.
// All other MTL statements (Ka, Ks, Ns, maps, …) are ignored.
//
// Units: coordinates are in file units, mapped by ToSceneFrame (--scale, --up).
//
// The pre-pass splits lines (at \n, \r\n or a lone \r) and words (at spaces
// and tabs) exactly as tinyobjloader does, so both read the same statements.
//
// Errors (InputError "file:line: what"): unreadable file; control bytes (a
// binary file; form feed and vertical tab too); a `v` with fewer than 3
// coordinates or a non-numeric or non-finite one; a face index that is zero,
// non-numeric, or out of range (positive beyond the vertices so far, negative
// reaching before the first);
// a face with fewer than 3 or more than 255 vertices (tinyobjloader's limit);
// a missing mtllib file (at the mtllib line); usemtl of a material that no
// mtllib defines (at the usemtl line); Kd outside [0, 1], Ke < 0 (at the MTL
// line). Truncated files therefore fail at their last, incomplete statement or
// at the first face that reaches beyond the vertices read.
#include "io/obj_reader.h"

#ifndef TINYOBJLOADER_USE_DOUBLE
#define TINYOBJLOADER_USE_DOUBLE
#endif
#include <tiny_obj_loader.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "util/error.h"
#include "util/parse.h"

namespace beamrad {
namespace {

std::string ReadWholeFile(const std::string& path, const std::string& what) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, 0, "cannot open " + what);
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) throw InputError(path, 0, "error while reading " + what);
  return ss.str();
}

std::string Directory(const std::string& path) {
  size_t slash = path.find_last_of('/');
  return slash == std::string::npos ? std::string() : path.substr(0, slash + 1);
}

// Blanks and line ends as tinyobjloader sees them (IS_SPACE, safeGetline): a
// pre-pass that split lines or words differently would check other lines
// than those tinyobjloader reads.
bool IsSpace(char c) {
  return c == ' ' || c == '\t';
}

std::vector<std::string> Tokens(const std::string& line) {
  std::vector<std::string> out;
  size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && IsSpace(line[i])) ++i;
    size_t b = i;
    while (i < line.size() && !IsSpace(line[i])) ++i;
    if (i > b) out.push_back(line.substr(b, i - b));
  }
  return out;
}

/// Calls fn(line_number, line) for every line (ended by \n, \r\n or a lone
/// \r, as tinyobjloader reads them); rejects control bytes (\f and \v too,
/// which tinyobjloader would take as part of a word).
template <class Fn>
void ForEachLine(const std::string& text, const std::string& file, const char* kind, Fn fn) {
  size_t pos = 0;
  int line_no = 0;
  while (pos < text.size()) {
    size_t end = text.find_first_of("\r\n", pos);
    if (end == std::string::npos) end = text.size();
    const size_t next = end + (text.compare(end, 2, "\r\n") == 0 ? 2 : 1);
    ++line_no;
    std::string line = text.substr(pos, end - pos);
    for (unsigned char c : line) {
      if ((c < 0x20 && !IsSpace(char(c))) || c == 0x7f) {
        char buf[96];
        std::snprintf(buf, sizeof buf, "control byte 0x%02x: binary data, not a text %s file", c,
                      kind);
        throw InputError(file, line_no, buf);
      }
    }
    size_t hash = line.find('#');
    if (hash != std::string::npos) line.erase(hash);
    fn(line_no, line);
    pos = next;
  }
}

struct MtlValues {
  Rgb kd{0.0}, ke{0.0};
  bool has_kd = false, has_ke = false;
  std::string where;  ///< "file:line" of newmtl
};

/// Pre-pass over one MTL file: Kd / Ke per material, range-checked.
void ScanMtl(const std::string& path, std::map<std::string, MtlValues>* out) {
  const std::string text = ReadWholeFile(path, "material library");
  MtlValues* current = nullptr;
  std::string current_name;
  ForEachLine(text, path, "MTL", [&](int line_no, const std::string& line) {
    std::vector<std::string> tok = Tokens(line);
    if (tok.empty()) return;
    if (tok[0] == "newmtl") {
      if (tok.size() < 2) throw InputError(path, line_no, "newmtl without a name");
      // tinyobjloader names the material by the rest of the line.
      size_t b = line.find("newmtl") + 7;
      current_name = line.substr(b);
      while (!current_name.empty() && IsSpace(current_name.back())) current_name.pop_back();
      current = &(*out)[current_name];
      if (current->where.empty()) current->where = path + ":" + std::to_string(line_no);
      return;
    }
    if (tok[0] != "Kd" && tok[0] != "Ke") return;
    const std::string& key = tok[0];
    if (!current) throw InputError(path, line_no, key + " before any newmtl");
    if (tok.size() != 2 && tok.size() != 4)
      throw InputError(path, line_no,
                       key +
                           " needs 1 or 3 numbers (spectral/xyz forms are not "
                           "supported)");
    double c[3];
    for (size_t i = 1; i < tok.size(); ++i)
      if (!ParseDecimal(tok[i], &c[i - 1]))
        throw InputError(path, line_no, key + " value '" + tok[i] + "' is not a finite number");
    if (tok.size() == 2) c[1] = c[2] = c[0];
    const Rgb value(c[0], c[1], c[2]);
    if (key == "Kd") {
      for (double x : c)
        if (x < 0 || x > 1)
          throw InputError(path, line_no,
                           "diffuse reflectance Kd of material '" + current_name +
                               "' outside [0, 1]: " + line.substr(line.find("Kd") + 2));
      current->kd = value;
      current->has_kd = true;
    } else {
      for (double x : c)
        if (x < 0)
          throw InputError(path, line_no,
                           "negative emitted radiance Ke of material '" + current_name +
                               "': " + line.substr(line.find("Ke") + 2));
      current->ke = value;
      current->has_ke = true;
    }
  });
}

struct ObjScan {
  std::vector<int> face_lines;
  std::vector<std::pair<std::string, int>> usemtl;  ///< name, line
  std::vector<std::string> mtl_files;
  int unknown_statements = 0;
  int first_unknown_line = 0;
};

void CheckIndex(const std::string& file, int line_no, const std::string& token,
                const std::string& part, const char* what, const char* whats, long count,
                bool required) {
  if (part.empty()) {
    if (required)
      throw InputError(file, line_no, "face vertex '" + token + "' has no vertex index");
    return;
  }
  long long idx;
  if (!ParseInteger(part, &idx)) {
    // All digits but beyond long: a huge index, not a non-numeric one.
    if (part.find_first_not_of("0123456789+-") == std::string::npos &&
        part.find_first_of("0123456789") != std::string::npos)
      throw InputError(file, line_no,
                       std::string("face ") + what + " index " + part + " out of range (" +
                           std::to_string(count) + " " + (count == 1 ? what : whats) + " so far)");
    throw InputError(file, line_no,
                     std::string("non-numeric face ") + what + " index '" + token + "'");
  }
  if (idx == 0)
    throw InputError(
        file, line_no,
        std::string("face ") + what + " index 0 (OBJ indices start at 1) in '" + token + "'");
  if (idx > count || idx < -count)
    throw InputError(file, line_no,
                     std::string("face ") + what + " index " + std::to_string(idx) +
                         " out of range (" + std::to_string(count) + " " +
                         (count == 1 ? what : whats) + " so far)");
}

ObjScan ScanObj(const std::string& path, const std::string& text) {
  static const std::set<std::string> kKnown = {
      "v",      "vt",         "vn",        "vp",     "f",        "l",        "p",    "g",
      "o",      "s",          "mg",        "usemtl", "mtllib",   "cstype",   "deg",  "bmat",
      "step",   "curv",       "curv2",     "surf",   "parm",     "trim",     "hole", "scrv",
      "sp",     "end",        "con",       "bevel",  "c_interp", "d_interp", "lod",  "usemap",
      "maplib", "shadow_obj", "trace_obj", "ctech",  "stech",    "call",     "csh"};
  ObjScan scan;
  long nv = 0, nvt = 0, nvn = 0;
  const std::string dir = Directory(path);
  ForEachLine(text, path, "OBJ", [&](int line_no, const std::string& line) {
    std::vector<std::string> tok = Tokens(line);
    if (tok.empty()) return;
    const std::string& key = tok[0];
    if (key == "v") {
      if (tok.size() < 4)
        throw InputError(
            path, line_no,
            "vertex has " + std::to_string(tok.size() - 1) + " coordinates (3 needed)");
      for (size_t i = 1; i < tok.size(); ++i) {
        double x;
        if (!ParseDecimal(tok[i], &x))
          throw InputError(path, line_no,
                           "vertex coordinate '" + tok[i] + "' is not a finite number");
      }
      ++nv;
    } else if (key == "vt") {
      ++nvt;
    } else if (key == "vn") {
      ++nvn;
    } else if (key == "f") {
      const size_t n = tok.size() - 1;
      if (n < 3)
        throw InputError(path, line_no, "face has " + std::to_string(n) + " vertices (3 needed)");
      if (n > 255)
        throw InputError(path, line_no,
                         "face has " + std::to_string(n) + " vertices (at most 255 supported)");
      for (size_t i = 1; i < tok.size(); ++i) {
        const std::string& t = tok[i];
        size_t s1 = t.find('/');
        size_t s2 = s1 == std::string::npos ? std::string::npos : t.find('/', s1 + 1);
        if (s2 != std::string::npos && t.find('/', s2 + 1) != std::string::npos)
          throw InputError(path, line_no, "malformed face vertex '" + t + "'");
        CheckIndex(path, line_no, t, t.substr(0, s1), "vertex", "vertices", nv, true);
        if (s1 != std::string::npos)
          CheckIndex(path, line_no, t, t.substr(s1 + 1, s2 == std::string::npos ? s2 : s2 - s1 - 1),
                     "texture coordinate", "texture coordinates", nvt, false);
        if (s2 != std::string::npos)
          CheckIndex(path, line_no, t, t.substr(s2 + 1), "normal", "normals", nvn, false);
      }
      scan.face_lines.push_back(line_no);
    } else if (key == "usemtl") {
      if (tok.size() < 2) throw InputError(path, line_no, "usemtl without a material name");
      scan.usemtl.emplace_back(tok[1], line_no);
    } else if (key == "mtllib") {
      if (tok.size() < 2) throw InputError(path, line_no, "mtllib without a file name");
      for (size_t i = 1; i < tok.size(); ++i) {
        const std::string mtl = tok[i][0] == '/' ? tok[i] : dir + tok[i];
        std::ifstream probe(mtl);
        if (!probe)
          throw InputError(path, line_no,
                           "material library '" + tok[i] + "' not found (looked for " + mtl + ")");
        scan.mtl_files.push_back(mtl);
      }
    } else if (!kKnown.count(key)) {
      if (scan.unknown_statements++ == 0) scan.first_unknown_line = line_no;
    }
  });
  return scan;
}

/// The materials tinyobjloader read, with Kd and Ke as our pre-pass read them
/// where the MTL gives them; returns the Scene::materials index of the first.
uint32_t AddMaterials(const std::vector<tinyobj::material_t>& mats,
                      const std::map<std::string, MtlValues>& mtl_values, Scene* scene) {
  const uint32_t first_material = uint32_t(scene->materials.size());
  for (const tinyobj::material_t& m : mats) {
    Material mat;
    mat.name = m.name;
    auto it = mtl_values.find(m.name);
    mat.reflectance = it != mtl_values.end() && it->second.has_kd
                          ? it->second.kd
                          : Rgb(m.diffuse[0], m.diffuse[1], m.diffuse[2]);
    mat.emission = it != mtl_values.end() && it->second.has_ke
                       ? it->second.ke
                       : Rgb(m.emission[0], m.emission[1], m.emission[2]);
    scene->materials.push_back(mat);
  }
  return first_material;
}

/// One Surface per face tinyobjloader read, in file order, named by its shape
/// and sourced at its f statement's line; faces without a material get the
/// default grey (made on first use, counted).
void AddSurfaces(const std::string& path, const LoadOptions& options, const ObjScan& scan,
                 const tinyobj::ObjReader& reader, uint32_t first_material, Scene* scene,
                 LoadWarnings* warnings) {
  const tinyobj::attrib_t& attrib = reader.GetAttrib();
  const size_t materials = reader.GetMaterials().size();
  int default_material = -1;
  size_t face = 0;
  for (const tinyobj::shape_t& shape : reader.GetShapes()) {
    const tinyobj::mesh_t& mesh = shape.mesh;
    size_t index = 0;
    for (size_t f = 0; f < mesh.num_face_vertices.size(); ++f, ++face) {
      if (face >= scan.face_lines.size())
        throw InputError(path, 0, "tinyobjloader read more faces than the file's f statements");
      Surface s;
      s.name = shape.name;
      s.source = path + ":" + std::to_string(scan.face_lines[face]);
      const int n = mesh.num_face_vertices[f];
      for (int k = 0; k < n; ++k, ++index) {
        const int vi = mesh.indices[index].vertex_index;
        if (vi < 0 || 3 * size_t(vi) + 2 >= attrib.vertices.size())
          throw InputError(s.source + ": face vertex index out of range");
        const Vec3 p(attrib.vertices[3 * vi], attrib.vertices[3 * vi + 1],
                     attrib.vertices[3 * vi + 2]);
        s.polygon.push_back(ToSceneFrame(options, p));
      }
      const int mid = f < mesh.material_ids.size() ? mesh.material_ids[f] : -1;
      if (mid >= 0 && size_t(mid) < materials) {
        s.material = first_material + uint32_t(mid);
      } else {
        if (default_material < 0) {
          Material grey;
          grey.name = "default";
          grey.reflectance = Rgb(0.5);
          default_material = int(scene->materials.size());
          scene->materials.push_back(grey);
        }
        s.material = uint32_t(default_material);
        warnings->Add("gave {count} faces without a material the default grey (reflectance 0.5)",
                      s.source);
      }
      scene->surfaces.push_back(std::move(s));
    }
  }
  if (face != scan.face_lines.size())
    throw InputError(path, 0,
                     "tinyobjloader read " + std::to_string(face) + " faces but the file has " +
                         std::to_string(scan.face_lines.size()) + " f statements");
}

}  // namespace

void ReadObj(const std::string& path, const LoadOptions& options, Scene* scene,
             LoadWarnings* warnings) {
  const std::string text = ReadWholeFile(path, "OBJ file");
  const ObjScan scan = ScanObj(path, text);
  if (scan.unknown_statements > 0)
    warnings->Add("ignored {count} unknown OBJ statements",
                  path + ":" + std::to_string(scan.first_unknown_line), scan.unknown_statements);

  std::map<std::string, MtlValues> mtl_values;
  for (const std::string& mtl : scan.mtl_files) ScanMtl(mtl, &mtl_values);

  tinyobj::ObjReaderConfig config;
  config.triangulate = false;
  config.vertex_color = false;
  config.mtl_search_path = Directory(path);
  tinyobj::ObjReader reader;
  if (!reader.ParseFromFile(path, config))
    throw InputError(path, 0, "tinyobjloader: " + reader.Error());

  const std::vector<tinyobj::material_t>& mats = reader.GetMaterials();
  std::map<std::string, int> by_name;
  for (size_t i = 0; i < mats.size(); ++i) by_name.emplace(mats[i].name, int(i));
  for (const auto& [name, line] : scan.usemtl)
    if (!by_name.count(name))
      throw InputError(path, line,
                       "unknown material '" + name + "' (not defined by any mtllib file)");
  const uint32_t first_material = AddMaterials(mats, mtl_values, scene);
  AddSurfaces(path, options, scan, reader, first_material, scene, warnings);
}

}  // namespace beamrad
