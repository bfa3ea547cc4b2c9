// radiosity/io/ply_writer.h — the solved mesh as a coloured PLY (.ply), for
// MeshLab, Blender and other mesh viewers.
//
// File: binary little-endian PLY written by OpenMesh, atomically
// (atomic_file.h).
//   element vertex: float x y z (metres, Z up); float nx ny nz when the
//                   ExportMesh has normals; uchar red green blue when it has
//                   colours (tone-mapped sRGB, tonemap.h); float quality =
//                   illuminance in lux (MeshLab's per-vertex quality: its
//                   colour map and histogram) and float radiosity_r,
//                   radiosity_g, radiosity_b (W/m²) when it has them.
//   element face:   list of vertex indices (triangles and quads, as given by
//                   cell_sizes), counter-clockwise seen from the front.
// The other radiometric arrays and the name tables are in the .vtp.
//
// OpenMesh stores a halfedge mesh. A cell that would make it non-manifold
// (an edge used by a third face or twice in the same direction, or a
// non-manifold vertex) is kept by giving it its own copies of its vertices,
// with the same position, normal and colour — as OpenMesh's own readers do —
// so every cell is written, and the vertex count can exceed positions.size().
//
// Errors: std::invalid_argument for an inconsistent ExportMesh;
// std::runtime_error naming the path when the file cannot be written.
#pragma once

#include <string>

#include "io/export_mesh.h"

namespace beamrad {

void WritePly(const std::string& path, const ExportMesh& mesh);

}  // namespace beamrad
