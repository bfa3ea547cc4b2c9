// radiosity/io/ply_internal.h — what the PLY and OFF readers share (ply_reader.cpp:
// the entry points, OpenMesh and the surfaces; ply_check.cpp: the PLY pre-pass;
// off_reader.cpp: ASCII OFF and the binary OFF checks): the importer OpenMesh's
// readers and ours fill, and the line helpers of the pre-passes. Not a public
// interface: included only by those three files.
#pragma once

#include <OpenMesh/Core/IO/importer/BaseImporter.hh>
#include <array>
#include <cmath>
#include <cstdint>
#include <istream>
#include <optional>
#include <string>
#include <vector>

#include "beams/math.h"

namespace beamrad::ply_internal {

namespace OM = OpenMesh;

using Colour8 = std::array<uint8_t, 3>;

inline uint8_t ToByte(float f) {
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

// --- line helpers of the pre-passes (ply_reader.cpp) ----------------------------

/// The words of a line, split at white space.
std::vector<std::string> SplitWhite(const std::string& line);

/// "'nan' is not a finite number", or "binary data ..." for unprintable bytes.
std::string NotANumber(const std::string& token, const char* format);

/// Next line with a token, '#' comments removed where `hash_comments`.
bool NextTokens(std::istream& in, int* line_no, bool hash_comments,
                std::vector<std::string>* tokens);

/// "1 vertex", "3 faces", "2 'edge' elements".
std::string Counted(long long n, const std::string& element);

// --- the pre-passes -----------------------------------------------------------------

/// The PLY pre-pass (ply_check.cpp): throws InputError naming the line for
/// what OpenMesh's PLY reader would misread, loop on or crash on.
void PrecheckPly(const std::string& path);

/// Reads an ASCII OFF file into *importer, line by line, checking every value
/// (errors name the line). OpenMesh's OFF reader is not used for ASCII files:
/// it reads words, not lines, skips no comments, ignores counts on the
/// keyword line and leaves face colours unread, so a file that is valid line
/// by line could misalign it onto a negative number read as an unsigned
/// vertex count (four billion indices: out of memory). Binary OFF goes to
/// OpenMesh after CheckBinaryOff. Returns false for a binary file.
bool ReadAsciiOff(const std::string& path, CollectingImporter* importer);

/// Binary OFF (OpenMesh reads it): only plain "OFF BINARY", whose records
/// OpenMesh 9 reads as 3 float coordinates per vertex and, per face, a count
/// and that many indices, all 32-bit little-endian. Its face loop does not
/// stop at the end of the file, so the counts, every face's size and every
/// index are checked here against the bytes the file has.
void CheckBinaryOff(const std::string& path);

}  // namespace beamrad::ply_internal
