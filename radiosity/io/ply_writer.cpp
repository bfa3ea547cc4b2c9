// radiosity/io/ply_writer.cpp — see ply_writer.h for the file layout.
#include "io/ply_writer.h"

// MeshIO.hh must come before the mesh kernel headers (OpenMesh requirement).
// OpenMesh's VectorT leaves its default-constructed elements uninitialised,
// which GCC reports inside OpenMesh's own property code.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include <OpenMesh/Core/IO/MeshIO.hh>
#include <OpenMesh/Core/Mesh/PolyMesh_ArrayKernelT.hh>
#pragma GCC diagnostic pop

#include <fstream>
#include <stdexcept>

#include "util/atomic_file.h"

namespace beamrad {
namespace {

using PlyMesh = OpenMesh::PolyMesh_ArrayKernelT<>;

void CheckSize(size_t size, size_t expected, const char* what) {
  if (size != 0 && size != expected) {
    throw std::invalid_argument("WritePly: '" + std::string(what) + "' has " +
                                std::to_string(size) + " entries for " + std::to_string(expected) +
                                " points");
  }
}

void CheckMesh(const ExportMesh& mesh) {
  const size_t points = mesh.positions.size();
  CheckSize(mesh.normals.size(), points, "normals");
  CheckSize(mesh.colors.size(), points, "colors");
  CheckSize(mesh.illuminance_lux.size(), points, "illuminance_lux");
  CheckSize(mesh.radiosity.size(), points, "radiosity");
  if (mesh.cell_sizes.size() != mesh.cells.size()) {
    throw std::invalid_argument("WritePly: " + std::to_string(mesh.cell_sizes.size()) +
                                " cell sizes for " + std::to_string(mesh.cells.size()) + " cells");
  }
  for (size_t c = 0; c < mesh.cells.size(); ++c) {
    const int n = mesh.cell_sizes[c];
    if (n != 3 && n != 4) {
      throw std::invalid_argument("WritePly: cell " + std::to_string(c) + " has " +
                                  std::to_string(n) + " vertices (3 or 4 expected)");
    }
    for (int k = 0; k < n; ++k) {
      if (mesh.cells[c][k] >= points) {
        throw std::invalid_argument("WritePly: cell " + std::to_string(c) + " uses point " +
                                    std::to_string(mesh.cells[c][k]) + " of " +
                                    std::to_string(points));
      }
    }
  }
}

// The conditions under which PolyConnectivity::add_face rejects a face with a
// "complex vertex" / "complex edge" message, checked first so that such faces
// go straight to their own vertices without noise on OpenMesh's error stream
// (silencing that stream instead would touch process-wide state).
bool CanAddManifold(const PlyMesh& mesh, const std::vector<PlyMesh::VertexHandle>& face) {
  const size_t n = face.size();
  for (size_t i = 0; i < n; ++i) {
    for (size_t j = i + 1; j < n; ++j) {
      if (face[i] == face[j]) return false;
    }
    if (!mesh.is_boundary(face[i])) return false;
    const auto he = mesh.find_halfedge(face[i], face[(i + 1) % n]);
    if (he.is_valid() && !mesh.is_boundary(he)) return false;
  }
  return true;
}

// Per-vertex float properties beyond OpenMesh's standard ones: `quality` = illuminance in
// lux (MeshLab's per-vertex quality: colour-map and histogram it), radiosity_r/g/b in W/m².
struct ExtraProperties {
  OpenMesh::VPropHandleT<float> quality, radiosity[3];
  bool has_quality = false, has_radiosity = false;
};

void BuildMesh(const ExportMesh& in, PlyMesh* out, ExtraProperties* extra) {
  const bool has_normals = !in.normals.empty();
  const bool has_colors = !in.colors.empty();
  if (has_normals) out->request_vertex_normals();
  if (has_colors) out->request_vertex_colors();
  extra->has_quality = !in.illuminance_lux.empty();
  extra->has_radiosity = !in.radiosity.empty();
  if (extra->has_quality) {
    out->add_property(extra->quality, "quality");
    out->property(extra->quality).set_persistent(true);
  }
  if (extra->has_radiosity)
    for (int c = 0; c < 3; ++c) {
      out->add_property(extra->radiosity[c], std::string("radiosity_") + "rgb"[c]);
      out->property(extra->radiosity[c]).set_persistent(true);
    }

  auto add_vertex = [&](size_t i) {
    const Vec3& p = in.positions[i];
    auto vh = out->add_vertex(PlyMesh::Point(float(p.x), float(p.y), float(p.z)));
    if (has_normals) {
      const Vec3& n = in.normals[i];
      out->set_normal(vh, PlyMesh::Normal(float(n.x), float(n.y), float(n.z)));
    }
    if (has_colors) {
      const auto& c = in.colors[i];
      out->set_color(vh, PlyMesh::Color(c[0], c[1], c[2]));
    }
    if (extra->has_quality) out->property(extra->quality, vh) = in.illuminance_lux[i];
    if (extra->has_radiosity)
      for (int c = 0; c < 3; ++c)
        out->property(extra->radiosity[c], vh) = float(in.radiosity[i][c]);
    return vh;
  };

  std::vector<PlyMesh::VertexHandle> shared(in.positions.size());
  for (size_t i = 0; i < in.positions.size(); ++i) shared[i] = add_vertex(i);

  std::vector<PlyMesh::VertexHandle> face;
  for (size_t c = 0; c < in.cells.size(); ++c) {
    face.clear();
    for (int k = 0; k < in.cell_sizes[c]; ++k) face.push_back(shared[in.cells[c][k]]);
    PlyMesh::FaceHandle fh;
    if (CanAddManifold(*out, face)) fh = out->add_face(face);
    if (!fh.is_valid()) {
      face.clear();
      for (int k = 0; k < in.cell_sizes[c]; ++k) face.push_back(add_vertex(in.cells[c][k]));
      fh = out->add_face(face);
      if (!fh.is_valid()) {
        throw std::logic_error("WritePly: OpenMesh rejected isolated cell " + std::to_string(c));
      }
    }
  }
}

}  // namespace

void WritePly(const std::string& path, const ExportMesh& mesh) {
  CheckMesh(mesh);
  PlyMesh ply;
  ExtraProperties extra;
  BuildMesh(mesh, &ply, &extra);

  OpenMesh::IO::Options options = OpenMesh::IO::Options::Binary | OpenMesh::IO::Options::LSB;
  if (!mesh.normals.empty()) options += OpenMesh::IO::Options::VertexNormal;
  if (!mesh.colors.empty()) options += OpenMesh::IO::Options::VertexColor;
  if (extra.has_quality || extra.has_radiosity) options += OpenMesh::IO::Options::Custom;

  WriteFileAtomically(path, [&](const std::string& temp) {
    // Through a stream with an explicit format, so that the file name's
    // extension (whatever the user chose) does not matter to OpenMesh.
    std::ofstream out(temp, std::ios::binary | std::ios::trunc);
    if (!out) throw std::runtime_error("cannot write '" + path + "': cannot open " + temp);
    if (!OpenMesh::IO::write_mesh(ply, out, ".ply", options)) {
      throw std::runtime_error("cannot write '" + path + "': OpenMesh's PLY writer failed");
    }
    out.close();
    if (!out) throw std::runtime_error("cannot write '" + path + "': write error");
  });
}

}  // namespace beamrad
