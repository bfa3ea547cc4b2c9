// tests/io/mesh_writers_test.cpp — .vtp and .ply read back by the libraries
// ParaView and mesh viewers use (radiosity/vtp_writer.h, radiosity/ply_writer.h).
#include <gtest/gtest.h>

// OpenMesh: MeshIO.hh before the mesh kernel.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include <OpenMesh/Core/IO/MeshIO.hh>
#include <OpenMesh/Core/Mesh/PolyMesh_ArrayKernelT.hh>
#pragma GCC diagnostic pop

#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkDataArray.h>
#include <vtkFieldData.h>
#include <vtkFloatArray.h>
#include <vtkIdList.h>
#include <vtkIntArray.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkStringArray.h>
#include <vtkUnsignedCharArray.h>
#include <vtkXMLPolyDataReader.h>

#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <map>
#include <stdexcept>

#include "io/ply_writer.h"
#include "io/vtp_writer.h"
#include "tests/io/output_test_util.h"

namespace beamrad {
namespace {

using testing::ReadBytes;
using testing::ScratchDir;

// Two quads sharing an edge and a triangle sharing an edge with the second quad.
ExportMesh SmallMesh() {
  ExportMesh m;
  m.positions = {{0, 0, 0},   {1, 0, 0},     {1, 1, 0.125},   {0, 1, 0.125},
                 {2, 0, 0.0}, {2, 1, 0.125}, {3, 0.5, 0.0625}};
  // Values that need double precision to survive.
  m.positions[0] += Vec3(0.1234567890123, -2.5e-9, 1e-12);
  for (size_t i = 0; i < m.positions.size(); ++i) {
    const double t = double(i);
    m.normals.push_back(Normalize(Vec3(0.1 * t, -0.05, 1.0)));
    m.radiosity.push_back(Rgb(1.5 + t, 2.25 * t, 0.1 + t));
    m.irradiance.push_back(Rgb(10 + t, 20 + t, 30 + t));
    m.direct_irradiance.push_back(Rgb(5 + t, 6 + t, 7 + t));
    m.illuminance_lux.push_back(float(100.5 * t));
    m.colors.push_back({uint8_t(10 * i), uint8_t(255 - 20 * i), uint8_t(3 * i + 1)});
  }
  m.cells = {{0, 1, 2, 3}, {1, 4, 5, 2}, {4, 6, 5, 0xFFFFFFFFu}};
  m.cell_sizes = {4, 4, 3};
  m.cell_surface_id = {7, 7, 9};
  m.cell_material_id = {0, 2, 1};
  m.cell_reflectance = {Rgb(0.725, 0.71, 0.68), Rgb(0.63, 0.065, 0.05), Rgb(0.14, 0.45, 0.091)};
  m.field_data = {
      {"units.radiosity", "W/m^2"}, {"exposure", "0.25"}, {"solver", "shooting; eps 1e-3"}};
  return m;
}

vtkSmartPointer<vtkPolyData> ReadVtp(const std::string& path) {
  vtkNew<vtkXMLPolyDataReader> reader;
  reader->SetFileName(path.c_str());
  reader->Update();
  vtkSmartPointer<vtkPolyData> out = reader->GetOutput();
  return out;
}

/// A three-component float array: positions and normals (Vec3) or colours (Rgb).
template <typename Triple>
void ExpectVec3Array(vtkDataArray* array, const std::vector<Triple>& expected, const char* name) {
  ASSERT_NE(array, nullptr) << name;
  EXPECT_TRUE(vtkFloatArray::SafeDownCast(array) != nullptr) << name << " is not float";
  ASSERT_EQ(array->GetNumberOfComponents(), 3) << name;
  ASSERT_EQ(array->GetNumberOfTuples(), vtkIdType(expected.size())) << name;
  for (size_t i = 0; i < expected.size(); ++i) {
    for (int c = 0; c < 3; ++c) {
      EXPECT_FLOAT_EQ(array->GetComponent(vtkIdType(i), c), float(expected[i][c]))
          << name << "[" << i << "][" << c << "]";
    }
  }
}

TEST(VtpWriter, RoundTripsGeometryAndArrays) {
  ScratchDir dir;
  const ExportMesh mesh = SmallMesh();
  const std::string path = dir.File("small.vtp");
  WriteVtp(path, mesh);
  EXPECT_EQ(dir.Entries(), std::vector<std::string>{"small.vtp"});

  const std::string bytes = ReadBytes(path);
  EXPECT_NE(bytes.find("type=\"PolyData\""), std::string::npos);
  EXPECT_NE(bytes.find("compressor=\"vtkZLibDataCompressor\""), std::string::npos);
  EXPECT_NE(bytes.find("<AppendedData encoding=\"raw\">"), std::string::npos);

  vtkSmartPointer<vtkPolyData> poly = ReadVtp(path);
  ASSERT_EQ(poly->GetNumberOfPoints(), 7);
  ASSERT_EQ(poly->GetNumberOfPolys(), 3);
  EXPECT_EQ(poly->GetPoints()->GetDataType(), VTK_DOUBLE);
  for (vtkIdType i = 0; i < 7; ++i) {
    double p[3];
    poly->GetPoint(i, p);
    for (int c = 0; c < 3; ++c) EXPECT_EQ(p[c], mesh.positions[i][c]) << i;
  }
  vtkNew<vtkIdList> ids;
  for (vtkIdType c = 0; c < 3; ++c) {
    poly->GetCellPoints(c, ids);
    ASSERT_EQ(ids->GetNumberOfIds(), mesh.cell_sizes[c]);
    for (vtkIdType k = 0; k < ids->GetNumberOfIds(); ++k) {
      EXPECT_EQ(ids->GetId(k), vtkIdType(mesh.cells[c][k])) << c << "," << k;
    }
  }

  vtkPointData* pd = poly->GetPointData();
  vtkDataArray* scalars = pd->GetScalars();
  ASSERT_NE(scalars, nullptr) << "no active scalars";
  EXPECT_STREQ(scalars->GetName(), "Colors");
  auto* colors = vtkUnsignedCharArray::SafeDownCast(scalars);
  ASSERT_NE(colors, nullptr) << "Colors is not unsigned char";
  ASSERT_EQ(colors->GetNumberOfComponents(), 3);
  for (vtkIdType i = 0; i < 7; ++i) {
    for (int c = 0; c < 3; ++c) EXPECT_EQ(colors->GetValue(3 * i + c), mesh.colors[i][c]);
  }
  ASSERT_NE(pd->GetNormals(), nullptr);
  EXPECT_STREQ(pd->GetNormals()->GetName(), "Normals");
  ExpectVec3Array(pd->GetNormals(), mesh.normals, "Normals");
  ExpectVec3Array(pd->GetArray("radiosity"), mesh.radiosity, "radiosity");
  ExpectVec3Array(pd->GetArray("irradiance"), mesh.irradiance, "irradiance");
  ExpectVec3Array(pd->GetArray("direct_irradiance"), mesh.direct_irradiance, "direct_irradiance");
  auto* lux = vtkFloatArray::SafeDownCast(pd->GetArray("illuminance_lux"));
  ASSERT_NE(lux, nullptr);
  ASSERT_EQ(lux->GetNumberOfComponents(), 1);
  for (vtkIdType i = 0; i < 7; ++i) EXPECT_FLOAT_EQ(lux->GetValue(i), mesh.illuminance_lux[i]);

  vtkCellData* cd = poly->GetCellData();
  auto* surface = vtkIntArray::SafeDownCast(cd->GetArray("surface_id"));
  auto* material = vtkIntArray::SafeDownCast(cd->GetArray("material_id"));
  ASSERT_NE(surface, nullptr);
  ASSERT_NE(material, nullptr);
  for (vtkIdType c = 0; c < 3; ++c) {
    EXPECT_EQ(surface->GetValue(c), mesh.cell_surface_id[c]);
    EXPECT_EQ(material->GetValue(c), mesh.cell_material_id[c]);
  }
  ExpectVec3Array(cd->GetArray("reflectance"), mesh.cell_reflectance, "reflectance");

  vtkFieldData* fd = poly->GetFieldData();
  for (const auto& [key, value] : mesh.field_data) {
    auto* entry = vtkStringArray::SafeDownCast(fd->GetAbstractArray(key.c_str()));
    ASSERT_NE(entry, nullptr) << key;
    ASSERT_EQ(entry->GetNumberOfValues(), 1) << key;
    EXPECT_EQ(entry->GetValue(0), value) << key;
  }
}

TEST(VtpWriter, OmitsEmptyOptionalArrays) {
  ScratchDir dir;
  ExportMesh mesh = SmallMesh();
  mesh.direct_irradiance.clear();
  mesh.cell_reflectance.clear();
  mesh.field_data.clear();
  WriteVtp(dir.File("m.vtp"), mesh);
  vtkSmartPointer<vtkPolyData> poly = ReadVtp(dir.File("m.vtp"));
  EXPECT_EQ(poly->GetNumberOfPolys(), 3);
  EXPECT_EQ(poly->GetPointData()->GetArray("direct_irradiance"), nullptr);
  EXPECT_NE(poly->GetPointData()->GetArray("irradiance"), nullptr);
  EXPECT_EQ(poly->GetCellData()->GetArray("reflectance"), nullptr);
}

TEST(VtpWriter, RejectsInconsistentMeshWithoutWriting) {
  ScratchDir dir;
  ExportMesh bad_size = SmallMesh();
  bad_size.radiosity.pop_back();
  EXPECT_THROW(WriteVtp(dir.File("a.vtp"), bad_size), std::invalid_argument);
  ExportMesh bad_index = SmallMesh();
  bad_index.cells[2][1] = 7;
  EXPECT_THROW(WriteVtp(dir.File("b.vtp"), bad_index), std::invalid_argument);
  ExportMesh bad_count = SmallMesh();
  bad_count.cell_sizes[0] = 5;
  EXPECT_THROW(WriteVtp(dir.File("c.vtp"), bad_count), std::invalid_argument);
  EXPECT_TRUE(dir.Entries().empty());
}

TEST(VtpWriter, UnwritableDirectoryNamesThePath) {
  ScratchDir dir;
  const std::string path = dir.File("missing/out.vtp");
  try {
    WriteVtp(path, SmallMesh());
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
  }
}

using OmMesh = OpenMesh::PolyMesh_ArrayKernelT<>;

TEST(PlyWriter, RoundTripsColoursAndFaces) {
  ScratchDir dir;
  const ExportMesh mesh = SmallMesh();
  const std::string path = dir.File("small.ply");
  WritePly(path, mesh);
  EXPECT_EQ(dir.Entries(), std::vector<std::string>{"small.ply"});

  const std::string bytes = ReadBytes(path);
  const std::string header = bytes.substr(0, bytes.find("end_header"));
  EXPECT_EQ(header.rfind("ply\nformat binary_little_endian 1.0\n", 0), 0u) << header;
  EXPECT_NE(header.find("element vertex 7"), std::string::npos) << header;
  EXPECT_NE(header.find("element face 3"), std::string::npos) << header;
  EXPECT_NE(header.find("property uchar red"), std::string::npos) << header;
  EXPECT_NE(header.find("property uchar green"), std::string::npos) << header;
  EXPECT_NE(header.find("property uchar blue"), std::string::npos) << header;

  OmMesh read;
  read.request_vertex_colors();
  read.request_vertex_normals();
  OpenMesh::IO::Options options =
      OpenMesh::IO::Options::VertexColor | OpenMesh::IO::Options::VertexNormal;
  ASSERT_TRUE(OpenMesh::IO::read_mesh(read, path, options));
  EXPECT_TRUE(options.check(OpenMesh::IO::Options::VertexColor));
  EXPECT_TRUE(options.check(OpenMesh::IO::Options::VertexNormal));
  ASSERT_EQ(read.n_vertices(), 7u);
  ASSERT_EQ(read.n_faces(), 3u);
  for (auto vh : read.vertices()) {
    const size_t i = vh.idx();
    const auto p = read.point(vh);
    const auto c = read.color(vh);
    const auto n = read.normal(vh);
    for (int k = 0; k < 3; ++k) {
      EXPECT_FLOAT_EQ(p[k], float(mesh.positions[i][k])) << i;
      EXPECT_EQ(c[k], mesh.colors[i][k]) << i;
      EXPECT_FLOAT_EQ(n[k], float(mesh.normals[i][k])) << i;
    }
  }
  for (auto fh : read.faces()) {
    const size_t f = fh.idx();
    std::vector<int> ids;
    for (auto vh : read.fv_range(fh)) ids.push_back(vh.idx());
    ASSERT_EQ(ids.size(), mesh.cell_sizes[f]) << f;
    // OpenMesh may start a face's cycle at another vertex: compare cyclically.
    size_t start = 0;
    while (start < ids.size() && ids[start] != int(mesh.cells[f][0])) ++start;
    ASSERT_LT(start, ids.size()) << f;
    for (size_t k = 0; k < ids.size(); ++k) {
      EXPECT_EQ(ids[(start + k) % ids.size()], int(mesh.cells[f][k])) << f << "," << k;
    }
  }
}

TEST(PlyWriter, KeepsNonManifoldCellsByDuplicatingVertices) {
  // Three triangles on one edge (0, 1): OpenMesh's halfedge mesh cannot hold
  // the third, so it gets its own vertices; all three must be written.
  ExportMesh m;
  m.positions = {{0, 0, 0}, {1, 0, 0}, {0.5, 1, 0}, {0.5, -1, 0}, {0.5, 0, 1}};
  m.colors = {{1, 2, 3}, {4, 5, 6}, {7, 8, 9}, {10, 11, 12}, {13, 14, 15}};
  m.cells = {{0, 1, 2, 0}, {1, 0, 3, 0}, {0, 1, 4, 0}};
  m.cell_sizes = {3, 3, 3};
  ScratchDir dir;
  WritePly(dir.File("fan.ply"), m);
  OmMesh read;
  read.request_vertex_colors();
  OpenMesh::IO::Options options = OpenMesh::IO::Options::VertexColor;
  ASSERT_TRUE(OpenMesh::IO::read_mesh(read, dir.File("fan.ply"), options));
  EXPECT_EQ(read.n_faces(), 3u);
  EXPECT_EQ(read.n_vertices(), 8u);  // 5 shared + 3 copies for the third triangle
  // Each vertex keeps the colour of its position.
  for (auto vh : read.vertices()) {
    const auto p = read.point(vh);
    bool found = false;
    for (size_t i = 0; i < m.positions.size(); ++i) {
      if (p[0] == float(m.positions[i].x) && p[1] == float(m.positions[i].y) &&
          p[2] == float(m.positions[i].z)) {
        EXPECT_EQ(read.color(vh)[0], m.colors[i][0]);
        found = true;
      }
    }
    EXPECT_TRUE(found);
  }
}

TEST(PlyWriter, ClosedManifoldKeepsItsSharedVertices) {
  // A unit cube of six outward quads: a closed, consistently oriented manifold.
  ExportMesh m;
  for (int i = 0; i < 8; ++i) m.positions.push_back(Vec3(i & 1, (i >> 1) & 1, (i >> 2) & 1));
  m.cells = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  m.cell_sizes.assign(6, 4);
  ScratchDir dir;
  WritePly(dir.File("cube.ply"), m);
  OmMesh read;
  ASSERT_TRUE(OpenMesh::IO::read_mesh(read, dir.File("cube.ply")));
  EXPECT_EQ(read.n_vertices(), 8u);
  EXPECT_EQ(read.n_faces(), 6u);
  for (auto eh : read.edges()) EXPECT_FALSE(read.is_boundary(eh));
}

TEST(PlyWriter, FileNameExtensionDoesNotMatter) {
  ScratchDir dir;
  WritePly(dir.File("mesh.out"), SmallMesh());
  EXPECT_EQ(ReadBytes(dir.File("mesh.out")).rfind("ply\n", 0), 0u);
}

TEST(PlyWriter, RejectsBadMeshAndUnwritableDirectory) {
  ScratchDir dir;
  ExportMesh bad = SmallMesh();
  bad.colors.pop_back();
  EXPECT_THROW(WritePly(dir.File("a.ply"), bad), std::invalid_argument);
  EXPECT_TRUE(dir.Entries().empty());
  const std::string path = dir.File("missing/out.ply");
  try {
    WritePly(path, SmallMesh());
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
  }
}

// Issue 19: the .vtp names the surfaces and materials (field data indexed by the cell ids),
// the .ply carries illuminance as MeshLab's per-vertex quality and the radiosity as floats.
TEST(VtpWriter, WritesSurfaceAndMaterialNameTables) {
  ScratchDir dir;
  ExportMesh mesh = SmallMesh();
  mesh.surface_names.assign(10, "");
  mesh.surface_names[7] = "desk";
  mesh.surface_names[9] = "floor";
  mesh.material_names = {"white", "wood", "grey paint"};
  const std::string path = dir.File("names.vtp");
  WriteVtp(path, mesh);
  vtkSmartPointer<vtkPolyData> poly = ReadVtp(path);
  vtkFieldData* fd = poly->GetFieldData();
  auto* surfaces = vtkStringArray::SafeDownCast(fd->GetAbstractArray("surface_names"));
  auto* materials = vtkStringArray::SafeDownCast(fd->GetAbstractArray("material_names"));
  ASSERT_NE(surfaces, nullptr);
  ASSERT_NE(materials, nullptr);
  ASSERT_EQ(surfaces->GetNumberOfValues(), 10);
  ASSERT_EQ(materials->GetNumberOfValues(), 3);
  auto* surface_id = vtkIntArray::SafeDownCast(poly->GetCellData()->GetArray("surface_id"));
  auto* material_id = vtkIntArray::SafeDownCast(poly->GetCellData()->GetArray("material_id"));
  ASSERT_NE(surface_id, nullptr);
  ASSERT_NE(material_id, nullptr);
  const char* cell_surface[3] = {"desk", "desk", "floor"};
  const char* cell_material[3] = {"white", "grey paint", "wood"};
  for (vtkIdType c = 0; c < 3; ++c) {
    EXPECT_EQ(surfaces->GetValue(surface_id->GetValue(c)), cell_surface[c]) << c;
    EXPECT_EQ(materials->GetValue(material_id->GetValue(c)), cell_material[c]) << c;
  }
}

TEST(PlyWriter, WritesIlluminanceAsQualityAndRadiosityAsFloats) {
  ScratchDir dir;
  const ExportMesh mesh = SmallMesh();
  const std::string path = dir.File("lux.ply");
  WritePly(path, mesh);
  const std::string bytes = ReadBytes(path);
  const std::string header = bytes.substr(0, bytes.find("end_header"));
  for (const char* p : {"property float quality", "property float radiosity_r",
                        "property float radiosity_g", "property float radiosity_b"})
    EXPECT_NE(header.find(p), std::string::npos) << p << "\n" << header;

  OmMesh read;
  read.request_vertex_colors();
  read.request_vertex_normals();
  OpenMesh::IO::Options options = OpenMesh::IO::Options::VertexColor |
                                  OpenMesh::IO::Options::VertexNormal |
                                  OpenMesh::IO::Options::Custom;
  ASSERT_TRUE(OpenMesh::IO::read_mesh(read, path, options));
  OpenMesh::VPropHandleT<float> quality, radiosity[3];
  ASSERT_TRUE(read.get_property_handle(quality, "quality"));
  for (int c = 0; c < 3; ++c)
    ASSERT_TRUE(read.get_property_handle(radiosity[c], std::string("radiosity_") + "rgb"[c]));
  ASSERT_EQ(read.n_vertices(), 7u);
  for (auto vh : read.vertices()) {
    const size_t i = vh.idx();
    EXPECT_FLOAT_EQ(read.property(quality, vh), mesh.illuminance_lux[i]) << i;
    for (int c = 0; c < 3; ++c)
      EXPECT_FLOAT_EQ(read.property(radiosity[c], vh), float(mesh.radiosity[i][c])) << i;
    const auto color = read.color(vh);  // the standard properties are still read as before
    for (int k = 0; k < 3; ++k) EXPECT_EQ(color[k], mesh.colors[i][k]) << i;
  }
}

// End to end: a solved OBJ's .vtp names its groups and materials, so ParaView can select
// "floor"; its .ply's quality is the .vtp's illuminance_lux.
TEST(MeshWriters, SolvedSceneCarriesNamesAndLux) {
  ScratchDir dir;
  std::ofstream(dir.File("room.mtl")) << "newmtl white\nKd 0.6 0.6 0.6\nnewmtl lamp\nKe 10 10 10\n";
  std::ofstream(dir.File("room.obj"))
      << "mtllib room.mtl\nv 0 0 0\nv 2 0 0\nv 2 2 0\nv 0 2 0\nv 0 0 2\nv 2 0 2\nv 2 2 2\n"
         "v 0 2 2\nv 0.8 0.8 1.99\nv 0.8 1.2 1.99\nv 1.2 1.2 1.99\nv 1.2 0.8 1.99\n"
         "usemtl white\ng floor\nf 1 2 3 4\ng ceiling\nf 5 8 7 6\ng walls\nf 1 4 8 5\n"
         "f 2 6 7 3\nf 1 5 6 2\nf 4 3 7 8\ng light\nusemtl lamp\nf 9 10 11 12\n";
  const std::string cmd = std::string("\"") + BEAMRAD_BINARY + "\" solve " + dir.File("room.obj") +
                          " -q --mesh-size 0.5 -o " + dir.File("room.vtp") + " -o " +
                          dir.File("room.ply") + " 2>/dev/null";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  vtkSmartPointer<vtkPolyData> poly = ReadVtp(dir.File("room.vtp"));
  auto* surfaces =
      vtkStringArray::SafeDownCast(poly->GetFieldData()->GetAbstractArray("surface_names"));
  auto* materials =
      vtkStringArray::SafeDownCast(poly->GetFieldData()->GetAbstractArray("material_names"));
  ASSERT_NE(surfaces, nullptr);
  ASSERT_NE(materials, nullptr);
  auto* surface_id = vtkIntArray::SafeDownCast(poly->GetCellData()->GetArray("surface_id"));
  auto* material_id = vtkIntArray::SafeDownCast(poly->GetCellData()->GetArray("material_id"));
  ASSERT_NE(surface_id, nullptr);
  std::map<std::string, int> cells;
  for (vtkIdType c = 0; c < poly->GetNumberOfCells(); ++c) {
    const std::string name = surfaces->GetValue(surface_id->GetValue(c));
    ++cells[name];
    EXPECT_EQ(materials->GetValue(material_id->GetValue(c)), name == "light" ? "lamp" : "white");
  }
  EXPECT_EQ(cells.size(), 4u);
  EXPECT_GT(cells["floor"], 0);
  EXPECT_EQ(cells["floor"], cells["ceiling"]);
  EXPECT_GT(cells["walls"], 0);

  auto* lux = vtkFloatArray::SafeDownCast(poly->GetPointData()->GetArray("illuminance_lux"));
  ASSERT_NE(lux, nullptr);
  OmMesh read;
  OpenMesh::IO::Options options = OpenMesh::IO::Options::Custom;
  ASSERT_TRUE(OpenMesh::IO::read_mesh(read, dir.File("room.ply"), options));
  OpenMesh::VPropHandleT<float> quality;
  ASSERT_TRUE(read.get_property_handle(quality, "quality"));
  ASSERT_EQ(read.n_vertices(), size_t(poly->GetNumberOfPoints()));  // a manifold mesh
  double peak = 0;
  for (auto vh : read.vertices()) {
    EXPECT_FLOAT_EQ(read.property(quality, vh), lux->GetValue(vh.idx())) << vh.idx();
    peak = std::max(peak, double(read.property(quality, vh)));
  }
  EXPECT_GT(peak, 0);
}

}  // namespace
}  // namespace beamrad
