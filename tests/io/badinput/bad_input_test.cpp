// tests/io/badinput/bad_input_test.cpp — the bad-input corpus (issue 8, requirement 1).
//
// Runs the beamrad binary (BEAMRAD_BINARY) on every case of the table below:
// the files under tests/io/badinput/corpus/ plus a few generated here (binary
// junk, binary PLY, directories), each with
//   -o T/out.vtp -o T/out.ply --stats T/out.json
// into an empty folder T. Every case must: exit 1 (bad input) or 2 (bad usage),
// not from a signal, within `timeout 60`; print as its first stderr line one
// error naming the file (and line) and what is wrong (the case's substrings),
// and no other line but warnings; leave T empty (no output, no temporary
// file) and the inputs untouched. Then the recoverable oddities: a zero-area
// and a duplicate face are dropped with one counted warning and the solve
// succeeds; a sliver meshes quickly; an unknown MGF entity is a counted warning.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "tests/common/cli_util.h"

namespace {

namespace fs = std::filesystem;

const fs::path kCorpus = fs::path(BEAMRAD_SOURCE_DIR) / "tests" / "io" / "badinput" / "corpus";

struct Case {
  std::string name;
  std::string args;                 ///< @C corpus folder, @I generated inputs, @T output folder
  int code;                         ///< 1 bad input, 2 bad usage
  std::vector<std::string> expect;  ///< substrings of the first stderr line
  bool standard_outputs = true;     ///< append -o @T/out.vtp -o @T/out.ply --stats @T/out.json
};

std::ostream& operator<<(std::ostream& os, const Case& c) {
  return os << c.name;
}

// clang-format off
std::vector<Case> Cases() {
  const std::string box = "solve @C/box.obj";
  const std::string sensors = box + " --sensors-out @T/out.csv --sensors ";
  const std::string lum = box + " --luminaire '";
  return {
    // --- OBJ
    {"obj_truncated", "solve @C/obj_truncated.obj", 1, {"obj_truncated.obj:4:", "vertex has 2 coordinates"}},
    {"obj_binary_junk", "solve @I/junk.obj", 1, {"junk.obj:", "binary data"}},
    {"obj_face_two_vertices", "solve @C/obj_face_two_vertices.obj", 1, {"obj_face_two_vertices.obj:24:", "face has 2 vertices"}},
    {"obj_index_out_of_range", "solve @C/obj_index_out_of_range.obj", 1, {"obj_index_out_of_range.obj:24:", "index 13 out of range"}},
    {"obj_negative_index", "solve @C/obj_negative_index.obj", 1, {"obj_negative_index.obj:24:", "index -13 out of range"}},
    {"obj_index_zero", "solve @C/obj_index_zero.obj", 1, {"obj_index_zero.obj:24:", "index 0"}},
    {"obj_huge_index", "solve @C/obj_huge_index.obj", 1, {"obj_huge_index.obj:24:", "index 99999999999999999999 out of range"}},
    {"obj_nan_vertex", "solve @C/obj_nan_vertex.obj", 1, {"obj_nan_vertex.obj:23:", "'nan' is not a finite number"}},
    {"obj_inf_vertex", "solve @C/obj_inf_vertex.obj", 1, {"obj_inf_vertex.obj:23:", "'1e999' is not a finite number"}},
    {"obj_huge_coordinates", "solve @C/obj_huge_coordinates.obj", 1, {"obj_huge_coordinates.obj:27:", "beyond"}},
    {"obj_missing_mtl", "solve @C/obj_missing_mtl.obj", 1, {"obj_missing_mtl.obj:1:", "material library 'no_such_file.mtl' not found"}},
    {"obj_unknown_material", "solve @C/obj_unknown_material.obj", 1, {"obj_unknown_material.obj:23:", "unknown material 'ghost'"}},
    {"obj_non_planar", "solve @C/obj_non_planar.obj", 1, {"obj_non_planar.obj:28:", "non-planar polygon"}},
    {"obj_self_intersecting", "solve @C/obj_self_intersecting.obj", 1, {"obj_self_intersecting.obj:28:", "self-intersecting"}},
    {"obj_too_many_vertices", "solve @C/obj_too_many_vertices.obj", 1, {"obj_too_many_vertices.obj:24:", "300 vertices"}},
    {"obj_no_emitters", "solve @C/obj_no_emitters.obj", 1, {"obj_no_emitters.obj:", "no emitters"}},
    {"obj_empty", "solve @C/obj_empty.obj", 1, {"obj_empty.obj:", "no faces in the scene"}},
    {"obj_comments_only", "solve @C/obj_comments_only.obj", 1, {"obj_comments_only.obj:", "no faces in the scene"}},
    {"obj_only_degenerate", "solve @C/obj_only_degenerate.obj", 1, {"obj_only_degenerate.obj:", "no faces left after dropping 3 degenerate"}},
    {"obj_directory", "solve @I/dir.obj", 1, {"dir.obj:", "is a directory"}},
    {"obj_missing_file", "solve @C/no_such_scene.obj", 1, {"no_such_scene.obj:", "cannot open"}},
    {"scene_unknown_format", "solve @C/csv_ok.csv", 1, {"csv_ok.csv:", "unknown scene format '.csv'"}},
    // --- MTL
    {"mtl_kd_above_one", "solve @C/mtl_kd_above_one.obj", 1, {"mtl_kd_above_one.mtl:2:", "Kd", "outside [0, 1]"}},
    {"mtl_kd_negative", "solve @C/mtl_kd_negative.obj", 1, {"mtl_kd_negative.mtl:2:", "outside [0, 1]"}},
    {"mtl_ke_negative", "solve @C/mtl_ke_negative.obj", 1, {"mtl_ke_negative.mtl:5:", "negative emitted radiance Ke"}},
    {"mtl_kd_nan", "solve @C/mtl_kd_nan.obj", 1, {"mtl_kd_nan.mtl:2:", "'nan' is not a finite number"}},
    {"mtl_truncated", "solve @C/mtl_truncated.obj", 1, {"mtl_truncated.mtl:5:", "Ke needs 1 or 3 numbers"}},
    {"mtl_kd_before_newmtl", "solve @C/mtl_kd_before_newmtl.obj", 1, {"mtl_kd_before_newmtl.mtl:1:", "Kd before any newmtl"}},
    {"mtl_binary_junk", "solve @I/junk_mtl.obj", 1, {"junk.mtl:", "binary data"}},
    // --- PLY
    {"ply_truncated", "solve @C/ply_truncated.ply", 1, {"ply_truncated.ply:13:", "truncated"}},
    {"ply_binary_junk", "solve @I/junk.ply", 1, {"junk.ply:1:", "not a PLY file"}},
    {"ply_junk_after_magic", "solve @I/junk_header.ply", 1, {"junk_header.ply:", "no end_header"}},
    {"ply_index_out_of_range", "solve @C/ply_index_out_of_range.ply", 1, {"ply_index_out_of_range.ply:23:", "vertex index 8 out of range"}},
    {"ply_negative_index", "solve @C/ply_negative_index.ply", 1, {"ply_negative_index.ply:23:", "vertex index -6 out of range"}},
    {"ply_face_two_vertices", "solve @C/ply_face_two_vertices.ply", 1, {"ply_face_two_vertices.ply:23:", "face 5 has 2 vertices"}},
    {"ply_nan_vertex", "solve @C/ply_nan_vertex.ply", 1, {"ply_nan_vertex.ply:16:", "'nan' is not a finite number"}},
    {"ply_binary_nan_vertex", "solve @I/nan_binary.ply", 1, {"nan_binary.ply: face", "non-finite vertex coordinate"}},
    {"ply_absurd_counts", "solve @C/ply_absurd_counts.ply", 1, {"ply_absurd_counts.ply:23:", "4000000000 vertices"}},
    {"ply_binary_absurd_counts", "solve @I/absurd.ply", 1, {"absurd.ply:", "absurd element counts"}},
    {"ply_negative_counts", "solve @C/ply_negative_counts.ply", 1, {"ply_negative_counts.ply:3:", "negative count -8"}},
    {"ply_no_faces", "solve @C/ply_no_faces.ply", 1, {"ply_no_faces.ply:", "no faces in the scene"}},
    {"ply_empty", "solve @C/ply_empty.ply", 1, {"ply_empty.ply:", "empty file"}},
    {"ply_no_end_header", "solve @C/ply_no_end_header.ply", 1, {"ply_no_end_header.ply:", "no end_header"}},
    {"ply_not_ply", "solve @C/ply_not_ply.ply", 1, {"ply_not_ply.ply:1:", "not a PLY file"}},
    {"ply_no_emitters", "solve @C/ply_cube.ply", 1, {"ply_cube.ply:", "no emitters"}},
    // --- OFF
    {"off_truncated", "solve @C/off_truncated.off", 1, {"off_truncated.off:12:", "truncated OFF file"}},
    {"off_binary_junk", "solve @I/junk.off", 1, {"junk.off:", "not an OFF file"}},
    {"off_index_out_of_range", "solve @C/off_index_out_of_range.off", 1, {"off_index_out_of_range.off:16:", "vertex index 99 out of range"}},
    {"off_negative_index", "solve @C/off_negative_index.off", 1, {"off_negative_index.off:16:", "vertex index -1 out of range"}},
    {"off_face_two_vertices", "solve @C/off_face_two_vertices.off", 1, {"off_face_two_vertices.off:16:", "face 5 has 2 vertices"}},
    {"off_absurd_counts", "solve @C/off_absurd_counts.off", 1, {"off_absurd_counts.off:16:", "2000000000 vertices"}},
    {"off_negative_counts", "solve @C/off_negative_counts.off", 1, {"off_negative_counts.off:2:", "negative count -8"}},
    {"off_nan_vertex", "solve @C/off_nan_vertex.off", 1, {"off_nan_vertex.off:9:", "'nan' is not a finite number"}},
    {"off_no_faces", "solve @C/off_no_faces.off", 1, {"off_no_faces.off:", "no faces in the scene"}},
    // --- MGF (radiosity/mgf_reader.cpp; mgf_box.mgf is the good file, 38 lines)
    {"mgf_truncated", "solve @C/mgf_truncated.mgf", 1, {"mgf_truncated.mgf:17:", "'p' takes 3 arguments (p x y z), got 2"}},
    {"mgf_binary_junk", "solve @I/junk.mgf", 1, {"junk.mgf:2:", "control byte 0x12: binary data, not an MGF file"}},
    {"mgf_undefined_vertex", "solve @C/mgf_undefined_vertex.mgf", 1, {"mgf_undefined_vertex.mgf:31:", "undefined vertex 'v99'"}},
    {"mgf_undefined_material", "solve @C/mgf_undefined_material.mgf", 1, {"mgf_undefined_material.mgf:30:", "undefined material 'grey' (define it with 'm grey =')"}},
    {"mgf_missing_include", "solve @C/mgf_missing_include.mgf", 1, {"mgf_missing_include.mgf:39:", "cannot open included file 'no_such_file.mgf'"}},
    {"mgf_absolute_include", "solve @C/mgf_absolute_include.mgf", 1, {"mgf_absolute_include.mgf:39:", "absolute include path '/etc/passwd'"}},
    {"mgf_include_cycle", "solve @C/mgf_include_cycle.mgf", 1, {"mgf_include_cycle_b.mgf:2:", "include cycle:", "(included from @C/mgf_include_cycle.mgf:39)"}},
    {"mgf_face_two_vertices", "solve @C/mgf_face_two_vertices.mgf", 1, {"mgf_face_two_vertices.mgf:31:", "'f' takes at least 3 arguments (f v1 v2 v3 ...), got 2"}},
    {"mgf_nan_vertex", "solve @C/mgf_nan_vertex.mgf", 1, {"mgf_nan_vertex.mgf:19:", "'p' argument 'nan' is not a finite number"}},
    {"mgf_inf_vertex", "solve @C/mgf_inf_vertex.mgf", 1, {"mgf_inf_vertex.mgf:19:", "'p' argument '1e999' is not a finite number"}},
    {"mgf_huge_coordinates", "solve @C/mgf_huge_coordinates.mgf", 1, {"mgf_huge_coordinates.mgf:32:", "vertex (2e+10 2 2) m lies beyond"}},
    {"mgf_ed_negative", "solve @C/mgf_ed_negative.mgf", 1, {"mgf_ed_negative.mgf:5:", "diffuse emittance ed -1000 is negative"}},
    {"mgf_ed_absurd", "solve @C/mgf_ed_absurd.mgf", 1, {"mgf_ed_absurd.mgf:5:", "diffuse emittance ed 1e300 is absurd"}},
    {"mgf_rd_above_one", "solve @C/mgf_rd_above_one.mgf", 1, {"mgf_rd_above_one.mgf:3:", "diffuse reflectance rd 1.5 outside [0, 1]"}},
    {"mgf_unclosed_xf", "solve @C/mgf_unclosed_xf.mgf", 1, {"mgf_unclosed_xf.mgf:30:", "xf not ended in this file"}},
    {"mgf_no_emitters", "solve @C/mgf_no_emitters.mgf", 1, {"mgf_no_emitters.mgf:", "no emitters"}},
    {"mgf_directory", "solve @I/dir.mgf", 1, {"dir.mgf:", "is a directory"}},
    // --- photometric files (radiosity/ies_reader.cpp, eulumdat_reader.cpp) and placements (luminaires.h)
    {"ies_truncated", lum + "@C/ies_truncated.ies at 1 1 1'", 1, {"ies_truncated.ies:11:", "file ends where candela value 3 of 5"}},
    {"ies_wrong_counts", lum + "@C/ies_wrong_counts.ies at 1 1 1'", 1, {"ies_wrong_counts.ies:10:", "numbers after the candela table"}},
    {"ies_negative_candela", lum + "@C/ies_negative_candela.ies at 1 1 1'", 1, {"ies_negative_candela.ies:10:", "negative candela value -3"}},
    {"ies_unknown_type", lum + "@C/ies_unknown_type.ies at 1 1 1'", 1, {"ies_unknown_type.ies:5:", "unknown photometric type 4"}},
    {"ies_type_a_bad_angle", lum + "@C/ies_type_a_bad_angle.ies at 1 1 1'", 1, {"ies_type_a_bad_angle.ies:8:", "horizontal angle 120 outside [-90, 90]"}},
    {"ies_no_tilt", lum + "@C/ies_no_tilt.ies at 1 1 1'", 1, {"ies_no_tilt.ies:10:", "no TILT= line"}},
    {"ies_bad_horizontal", lum + "@C/ies_bad_horizontal.ies at 1 1 1'", 1, {"ies_bad_horizontal.ies:8:", "horizontal angles from 0 to 120 match no type C symmetry"}},
    {"ies_not_ascending", lum + "@C/ies_not_ascending.ies at 1 1 1'", 1, {"ies_not_ascending.ies:7:", "vertical angles not ascending (22.5 after 45)"}},
    {"ies_missing_tilt_file", lum + "@C/ies_missing_tilt_file.ies at 1 1 1'", 1, {"ies_missing_tilt_file.ies:4:", "cannot open TILT file"}},
    {"ies_negative_count", lum + "@C/ies_negative_count.ies at 1 1 1'", 1, {"ies_negative_count.ies:5:", "-5 vertical angles (must be 2 to 100000)"}},
    {"ies_negative_lumens", lum + "@C/ies_negative_lumens.ies at 1 1 1'", 1, {"ies_negative_lumens.ies:5:", "lumens per lamp -500 (must be > 0, or -1 for absolute photometry)"}},
    {"ies_bad_units", lum + "@C/ies_bad_units.ies at 1 1 1'", 1, {"ies_bad_units.ies:5:", "unknown units type 3"}},
    {"ies_huge_multiplier", lum + "@C/ies_huge_multiplier.ies at 1 1 1'", 1, {"ies_huge_multiplier.ies:9:", "candela value 100 × the factors 1e+308 is not a finite number"}},
    {"ies_missing", lum + "@C/no_such_file.ies at 1 1 1'", 1, {"--luminaire 1:", "cannot open photometric file"}},
    {"ldt_truncated", lum + "@C/ldt_truncated.ldt at 1 1 1'", 1, {"ldt_truncated.ldt:48:", "file ends where intensity 3 of 3"}},
    {"ldt_bad_ityp", lum + "@C/ldt_bad_ityp.ldt at 1 1 1'", 1, {"ldt_bad_ityp.ldt:2:", "type indicator Ityp 9 (must be 0 to 3)"}},
    {"ldt_bad_isym", lum + "@C/ldt_bad_isym.ldt at 1 1 1'", 1, {"ldt_bad_isym.ldt:3:", "symmetry indicator Isym 7 (must be 0 to 4)"}},
    {"ldt_negative_intensity", lum + "@C/ldt_negative_intensity.ldt at 1 1 1'", 1, {"ldt_negative_intensity.ldt:49:", "negative intensity -5"}},
    {"ldt_short_header", lum + "@C/ldt_short_header.ldt at 1 1 1'", 1, {"ldt_short_header.ldt:12:", "file ends before line 16"}},
    {"ldt_wrong_counts", lum + "@C/ldt_wrong_counts.ldt at 1 1 1'", 1, {"ldt_wrong_counts.ldt:47:", "γ-angle 300 outside [0, 180]"}},
    {"luminaires_missing_z", box + " --luminaires @C/luminaires_missing_z.txt", 1, {"luminaires_missing_z.txt:2:", "missing z"}},
    // --- sensors CSV
    {"csv_bad_header", sensors + "@C/csv_bad_header.csv", 1, {"csv_bad_header.csv:1:", "expected the header 'x,y,z,nx,ny,nz'"}},
    {"csv_wrong_field_count", sensors + "@C/csv_wrong_field_count.csv", 1, {"csv_wrong_field_count.csv:3:", "found 5"}},
    {"csv_nan", sensors + "@C/csv_nan.csv", 1, {"csv_nan.csv:3:", "field 2 ('nan') is not a finite decimal number"}},
    {"csv_inf", sensors + "@C/csv_inf.csv", 1, {"csv_inf.csv:2:", "field 3 (", "is not a finite decimal number"}},
    {"csv_zero_normal", sensors + "@C/csv_zero_normal.csv", 1, {"csv_zero_normal.csv:2:", "sensor normal is zero"}},
    {"csv_not_a_number", sensors + "@C/csv_not_a_number.csv", 1, {"csv_not_a_number.csv:2:", "('one') is not a finite decimal number"}},
    {"csv_empty", sensors + "@C/csv_empty.csv", 1, {"csv_empty.csv:", "empty sensors file"}},
    {"csv_truncated", sensors + "@C/csv_truncated.csv", 1, {"csv_truncated.csv:3:", "found 3"}},
    {"csv_binary_junk", sensors + "@I/junk.csv", 1, {"junk.csv:", "binary data"}},
    {"csv_missing", sensors + "@C/no_such_sensors.csv", 1, {"no_such_sensors.csv:", "cannot open sensors file"}},
    {"csv_directory", sensors + "@I/dir.obj", 1, {"dir.obj:", "is a directory"}},
    // --- command line
    {"cli_no_subcommand", "", 2, {"usage error", "subcommand is required"}, false},
    {"cli_unknown_option", box + " --no-such-option", 2, {"usage error", "--no-such-option"}},
    {"cli_extra_scene", box + " @C/box.obj", 2, {"usage error", "box.obj"}},
    // An absurd size is refused before meshing: by --max-memory (exit 1), or, with a huge
    // --max-memory, by the mesher's element cap (exit 2).
    {"cli_mesh_size_absurd", box + " --mesh-size 1e-9", 1, {"this solve needs about", "at --mesh-size 1e-09 m", "more than --max-memory", "use a larger --mesh-size or raise --max-memory"}},
    {"cli_patch_size_absurd", box + " --patch-size 1e-9", 1, {"this solve needs about", "more than --max-memory", "use a larger --patch-size or raise --max-memory"}},
    {"cli_mesh_size_element_cap", box + " --mesh-size 1e-4 --max-memory 1000000T", 2, {"--mesh-size 0.0001 m would create more than"}},
    {"cli_patch_size_element_cap", box + " --patch-size 1e-4 --max-memory 1000000T", 2, {"--patch-size 0.0001 m would create more than"}},
    {"cli_max_memory_tiny", box + " --max-memory 1M", 1, {"this solve needs about", "more than --max-memory 1 MiB"}},
    {"cli_max_memory_unit", box + " --max-memory 8X", 2, {"--max-memory '8X': unknown unit"}},
    {"cli_mesh_size_zero", box + " --mesh-size 0", 2, {"--mesh-size must be a positive"}},
    {"cli_mesh_size_nan", box + " --mesh-size nan", 2, {"--mesh-size"}},
    {"cli_mesh_size_text", box + " --mesh-size abc", 2, {"--mesh-size", "abc"}},
    {"cli_patch_size_negative", box + " --patch-size -1", 2, {"--patch-size must be a positive"}},
    {"cli_converge", box + " --converge 1.5", 2, {"--converge must be in (0, 1)"}},
    {"cli_threads_negative", box + " --threads -2", 2, {"--threads must be"}},
    {"cli_max_shots_negative", box + " --max-shots -1", 2, {"--max-shots", "-1"}},
    {"cli_cull_unknown", box + " --cull sideways", 2, {"--cull: unknown mode 'sideways'"}},
    {"cli_grid_huge", box + " --grid 100000", 2, {"--grid must be in [0, 512]"}},
    {"cli_occluders_negative", box + " --occluders -1", 2, {"--occluders must be"}},
    {"cli_kappa_zero", box + " --kappa 0", 2, {"--kappa must be a positive number"}},
    {"cli_exposure_inf", box + " --exposure inf", 2, {"--exposure must be a finite number"}},
    {"cli_scale_zero", box + " --scale 0", 2, {"--scale must be a positive"}},
    {"cli_up_unknown", box + " --up w", 2, {"--up must be one of"}},
    {"cli_emit_malformed", "solve @C/ply_cube.ply --emit 'z>1'", 2, {"--emit 'z>1'", "missing SELECTOR=KE"}},
    {"cli_emit_on_obj", box + " --emit 'z>1=5'", 2, {"--emit applies to PLY and OFF"}},
    {"cli_output_format", box + " -o @T/out.xyz", 2, {"out.xyz", "unknown output format '.xyz'"}},
    {"cli_sensors_without_out", box + " --sensors @C/csv_ok.csv", 2, {"--sensors and --sensors-out must be given together"}},
    {"cli_output_parent_is_a_file", box + " -o @I/blocker/out.ply", 2, {"-o ", "blocker' is not a directory"}},
    {"cli_stats_parent_is_a_file", box + " -o @T/out.vtp --stats @I/blocker/out.json", 2, {"--stats ", "blocker' is not a directory"}, false},
    {"cli_sensors_out_is_a_directory", box + " --sensors @C/csv_ok.csv --sensors-out @I/dir.obj", 2, {"--sensors-out ", "is a directory"}},
    {"cli_output_overwrites_scene", "solve @I/scene.ply --emit 'z>1=5' -o @I/scene.ply", 2, {"scene.ply", "would overwrite the input file"}},
  };
}
// clang-format on

using beamrad::testing::Slurp;

void Spit(const fs::path& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary) << bytes;
}

std::string Junk(size_t n, uint32_t seed) {
  std::mt19937 rng(seed);  // the engine's output is standardised: the same bytes everywhere
  std::string s(n, '\0');
  for (char& c : s) c = char(rng() & 0xff);
  return s;
}

// A 2 m cube as binary little-endian PLY, one coordinate NaN.
std::string BinaryPlyWithNan() {
  std::string s =
      "ply\nformat binary_little_endian 1.0\nelement vertex 8\nproperty float x\nproperty float y\n"
      "property float z\nelement face 6\nproperty list uchar int vertex_indices\nend_header\n";
  const float v[8][3] = {{0, 0, 0}, {2, 0, 0}, {2, 2, 0}, {0, 2, 0},
                         {0, 0, 2}, {2, 0, 2}, {2, 2, 2}, {0, 2, std::nanf("")}};
  const int32_t f[6][4] = {{0, 1, 2, 3}, {4, 7, 6, 5}, {0, 3, 7, 4},
                           {1, 5, 6, 2}, {0, 4, 5, 1}, {3, 2, 6, 7}};
  s.append(reinterpret_cast<const char*>(v), sizeof v);  // the test machines are little-endian
  for (const auto& face : f) {
    s += char(4);
    s.append(reinterpret_cast<const char*>(face), sizeof face);
  }
  return s;
}

/// Every file under `dir` with its contents.
std::map<std::string, std::string> Snapshot(const fs::path& dir) {
  std::map<std::string, std::string> files;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    files[fs::relative(e.path(), dir).string()] = e.is_regular_file() ? Slurp(e.path()) : "<dir>";
  return files;
}

std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) lines.push_back(line);
  return lines;
}

bool IsWarning(const std::string& line) {
  return line.rfind("beamrad: warning:", 0) == 0;
}

using Result = beamrad::testing::CommandResult;  // exit code: 128 + signal when killed, 124 when
                                                 // `timeout` struck

class BadInput : public ::testing::TestWithParam<Case> {
 public:
  // Generated inputs, once per test process (ctest runs every case in its own).
  static void SetUpTestSuite() {
    root_ = fs::path(::testing::TempDir()) / ("beamrad_badinput_" + std::to_string(getpid()));
    fs::remove_all(root_);
    const fs::path in = root_ / "in";
    fs::create_directories(in / "dir.obj");
    Spit(in / "junk.obj", Junk(4096, 1));
    Spit(in / "junk.mtl", Junk(4096, 2));
    Spit(in / "junk_mtl.obj", "mtllib junk.mtl\n" + Slurp(kCorpus / "box.obj").substr(15));
    Spit(in / "junk.ply", Junk(4096, 3));
    Spit(in / "junk_header.ply", "ply\n" + Junk(4096, 4));
    Spit(in / "junk.off", Junk(4096, 5));
    Spit(in / "junk.csv", Junk(4096, 6));
    Spit(in / "junk.mgf", Junk(4096, 8));
    fs::create_directories(in / "dir.mgf");
    Spit(in / "nan_binary.ply", BinaryPlyWithNan());
    Spit(in / "absurd.ply",
         "ply\nformat binary_little_endian 1.0\nelement vertex 4000000000\nproperty float x\n"
         "property float y\nproperty float z\nelement face 4000000000\n"
         "property list uchar int vertex_indices\nend_header\n" +
             Junk(100, 7));
    Spit(in / "blocker", "a regular file where a folder is expected\n");
    fs::copy_file(kCorpus / "ply_cube.ply", in / "scene.ply");
  }
  static void TearDownTestSuite() { fs::remove_all(root_); }

 protected:
  void SetUp() override {
    out_ = root_ / ("out_" + GetParam().name);
    fs::remove_all(out_);
    fs::create_directories(out_);
  }

  std::string Expand(std::string args) const {
    const std::pair<const char*, std::string> vars[] = {
        {"@C", kCorpus.string()}, {"@I", (root_ / "in").string()}, {"@T", out_.string()}};
    for (const auto& [var, value] : vars)
      for (size_t at = args.find(var); at != std::string::npos;
           at = args.find(var, at + value.size()))
        args.replace(at, 2, value);
    return args;
  }

  Result Run(const std::string& args) {
    return beamrad::testing::RunCapturingStderr(
        std::string("timeout 60 \"") + BEAMRAD_BINARY + "\" " + Expand(args),
        root_ / ("stderr_" + GetParam().name + ".txt"));
  }

  static fs::path root_;
  fs::path out_;
};

fs::path BadInput::root_;

TEST_P(BadInput, FailsWithOneLineNamingTheFileAndLeavesNothing) {
  const Case& c = GetParam();
  const auto corpus_before = Snapshot(kCorpus);
  const auto inputs_before = Snapshot(root_ / "in");
  std::string args = c.args;
  if (c.standard_outputs) args += " -o @T/out.vtp -o @T/out.ply --stats @T/out.json";
  const Result r = Run(args);

  EXPECT_NE(r.exit_code, 124) << "timed out (60 s)\n" << r.err;
  EXPECT_LT(r.exit_code, 128) << "killed by signal " << r.exit_code - 128 << "\n" << r.err;
  EXPECT_EQ(r.exit_code, c.code) << r.err;

  const std::vector<std::string> lines = Lines(r.err);
  ASSERT_FALSE(lines.empty()) << "no error message";
  const std::string& first = lines[0];
  EXPECT_TRUE(first.rfind(c.code == 1 ? "beamrad: error: " : "beamrad: usage error: ", 0) == 0)
      << "first stderr line is not the error:\n"
      << r.err;
  for (const std::string& s : c.expect)
    EXPECT_NE(first.find(Expand(s)), std::string::npos) << "'" << s << "' not in: " << first;
  for (size_t i = 1; i < lines.size(); ++i)
    EXPECT_TRUE(IsWarning(lines[i])) << "more than one error line:\n" << r.err;

  EXPECT_TRUE(fs::is_empty(out_)) << "output or temporary files left behind in " << out_;
  for (const auto& entry : fs::recursive_directory_iterator(out_))
    ADD_FAILURE() << "left behind: " << entry.path();
  EXPECT_EQ(Snapshot(kCorpus), corpus_before) << "the corpus changed";
  EXPECT_EQ(Snapshot(root_ / "in"), inputs_before) << "an input changed";
  fs::remove_all(out_);
}

INSTANTIATE_TEST_SUITE_P(Corpus, BadInput, ::testing::ValuesIn(Cases()),
                         [](const ::testing::TestParamInfo<Case>& info) {
                           return info.param.name;
                         });

TEST(BadInputCorpus, CoversEveryFormatAndUsesEveryFile) {
  std::map<std::string, int> per_kind;
  for (const Case& c : Cases()) ++per_kind[c.name.substr(0, c.name.find('_'))];
  EXPECT_GE(Cases().size(), 25u);
  for (const char* kind : {"obj", "mtl", "ply", "off", "mgf", "csv", "cli"})
    EXPECT_GE(per_kind[kind], 5) << kind;
  // Every corpus file is exercised by a case (an OBJ case reads its MTL).
  std::string all_args;
  for (const Case& c : Cases()) all_args += c.args + " ";
  for (const char* odd :
       {"odd_zero_area_face", "odd_duplicate_face", "odd_sliver_face", "csv_header_only", "mgf_box",
        "mgf_unknown_entity", "mgf_include_cycle_b", "ldt_ok"})
    all_args += odd;
  for (const auto& entry : fs::directory_iterator(kCorpus)) {
    const std::string stem = entry.path().stem().string();
    EXPECT_NE(all_args.find(stem), std::string::npos) << entry.path() << " is in no case";
  }
}

// --- recoverable oddities ------------------------------------------------------

class Recoverable : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::path(::testing::TempDir()) /
           ("beamrad_recoverable_" +
            std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  // Solves `scene` into dir_ (out.vtp, out.ply, out.json); returns the warning lines.
  std::vector<std::string> Solve(const fs::path& scene, const std::string& extra = "") {
    const fs::path err = dir_ / "stderr.txt";
    const std::string cmd = std::string("timeout 60 \"") + BEAMRAD_BINARY + "\" solve \"" +
                            scene.string() + "\" --quiet --mesh-size 0.5 -o " +
                            (dir_ / "out.vtp").string() + " -o " + (dir_ / "out.ply").string() +
                            " --stats " + (dir_ / "out.json").string() + " " + extra +
                            " >/dev/null 2>\"" + err.string() + "\" </dev/null";
    const int status = std::system(cmd.c_str());
    const std::string text = Slurp(err);
    fs::remove(err);
    EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << text;
    std::vector<std::string> warnings;
    for (const std::string& line : Lines(text)) {
      // -q keeps the summary, the phase times and the "wrote" lines (issue 19).
      if (line.rfind("beamrad: " + scene.string() + ": ", 0) == 0 ||
          line.rfind("beamrad: time: ", 0) == 0 || line.rfind("beamrad: wrote ", 0) == 0)
        continue;
      EXPECT_TRUE(IsWarning(line)) << line;
      if (IsWarning(line)) warnings.push_back(line);
    }
    for (const char* out : {"out.vtp", "out.ply", "out.json"})
      EXPECT_TRUE(fs::exists(dir_ / out)) << out;
    for (const auto& entry : fs::directory_iterator(dir_))
      EXPECT_EQ(entry.path().filename().string().find(".tmp-"), std::string::npos) << entry.path();
    return warnings;
  }
  nlohmann::json Stats() const { return nlohmann::json::parse(Slurp(dir_ / "out.json")); }

  fs::path dir_;
};

TEST_F(Recoverable, ZeroAreaFaceIsDroppedWithOneCountedWarning) {
  const std::vector<std::string> warnings = Solve(kCorpus / "odd_zero_area_face.obj");
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_NE(warnings[0].find("dropped 1 zero-area faces"), std::string::npos) << warnings[0];
  EXPECT_NE(warnings[0].find("(first at " + (kCorpus / "odd_zero_area_face.obj").string() + ":27)"),
            std::string::npos)
      << warnings[0];
  const nlohmann::json stats = Stats();
  EXPECT_EQ(stats["load_warnings"], 1);
  EXPECT_EQ(stats["surfaces"], 7);
  EXPECT_TRUE(stats["converged"].get<bool>());
}

TEST_F(Recoverable, DuplicateFaceIsDroppedWithOneCountedWarning) {
  const std::vector<std::string> warnings = Solve(kCorpus / "odd_duplicate_face.obj");
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_NE(warnings[0].find("dropped 1 duplicate faces"), std::string::npos) << warnings[0];
  EXPECT_NE(warnings[0].find("odd_duplicate_face.obj:24)"), std::string::npos) << warnings[0];
  const nlohmann::json stats = Stats();
  EXPECT_EQ(stats["load_warnings"], 1);
  EXPECT_EQ(stats["surfaces"], 7);
  EXPECT_TRUE(stats["converged"].get<bool>());
}

// A 1.8 m × 10 µm triangle: Delaunay refinement used to shrink its triangles to
// its width (≈ 10⁵ patches, hours); now a few needle patches.
TEST_F(Recoverable, SliverFaceIsMeshedIntoAFewElements) {
  EXPECT_TRUE(Solve(kCorpus / "odd_sliver_face.obj").empty());
  const nlohmann::json stats = Stats();
  EXPECT_EQ(stats["surfaces"], 8);
  EXPECT_LT(stats["elements"].get<int>(), 1000);
  EXPECT_TRUE(stats["converged"].get<bool>());
}

TEST_F(Recoverable, MgfBoxSolves) {
  EXPECT_TRUE(Solve(kCorpus / "mgf_box.mgf").empty());
  const nlohmann::json stats = Stats();
  EXPECT_EQ(stats["surfaces"], 14);  // MGF faces are two-sided: 7 faces and their backs
  EXPECT_EQ(stats["two_sided_surfaces"], 7);
  EXPECT_TRUE(stats["converged"].get<bool>());
}

// MGF's reference parser skips what it does not know, and real files rely on
// it (graz.mgf has stray path lines): one counted warning, not an error.
TEST_F(Recoverable, UnknownMgfEntityIsACountedWarning) {
  const std::vector<std::string> warnings = Solve(kCorpus / "mgf_unknown_entity.mgf");
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_NE(warnings[0].find("ignored 1 unknown MGF entities (first at " +
                             (kCorpus / "mgf_unknown_entity.mgf").string() + ":31)"),
            std::string::npos)
      << warnings[0];
  EXPECT_EQ(Stats()["load_warnings"], 1);
  EXPECT_EQ(Stats()["surfaces"], 14);  // 7 two-sided faces
}

TEST_F(Recoverable, HeaderOnlySensorsFileGivesAHeaderOnlyCsv) {
  Solve(kCorpus / "box.obj", "--sensors " + (kCorpus / "csv_header_only.csv").string() +
                                 " --sensors-out " + (dir_ / "out.csv").string());
  EXPECT_EQ(Slurp(dir_ / "out.csv"),
            "x,y,z,nx,ny,nz,E_r,E_g,E_b,illuminance_lux,illuminance_lux_shot,unshot_lux,error_"
            "estimate_lux,error_bound_lux\n");
  EXPECT_EQ(Stats()["sensors"], 0);
}

// The statistics used to fail on the JSON dump (invalid UTF-8) after the
// meshes were written, leaving them behind with exit 1.
TEST_F(Recoverable, SceneNameThatIsNotUtf8Solves) {
  const fs::path scene = dir_ / "b\xff.obj";
  fs::copy_file(kCorpus / "box.obj", scene);
  fs::copy_file(kCorpus / "box.mtl", dir_ / "box.mtl");
  EXPECT_TRUE(Solve(scene).empty());
  EXPECT_EQ(Stats()["surfaces"], 7);
}

}  // namespace
