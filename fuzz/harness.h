// fuzz/harness.h — what the fuzz targets do with one input, shared by the
// libFuzzer entry points (fuzz/*_fuzzer.cpp) and the regression test that
// replays fuzz/regressions/ and fuzz/corpus/ (tests/io/fuzz_regress_test.cpp).
//
// The readers take paths (they need the file name for their messages and its
// folder for `mtllib` and MGF includes), so each target writes the input to a
// file in a per-process scratch folder, /tmp/beamrad-fuzz-<target>-<pid>/,
// rewritten in place for every input and removed at exit, and loads it the
// way `beamrad solve` does. InputError is the expected outcome of bad input
// and is caught here; anything else (a crash, a sanitizer report, another
// exception, a hang past -timeout, memory past -rss_limit_mb) is a bug.
#pragma once

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "io/mgf/mgf_reader.h"
#include "io/scene_io.h"
#include "measure/sensors.h"
#include "photometry/photometry.h"
#include "scene/polygon.h"
#include "util/error.h"

namespace beamrad::fuzz {

class ScratchDir {
 public:
  explicit ScratchDir(const std::string& target)
      : dir_(std::filesystem::temp_directory_path() /
             ("beamrad-fuzz-" + target + "-" + std::to_string(getpid()))) {
    std::filesystem::create_directories(dir_);
    static std::vector<std::filesystem::path>* dirs = [] {
      static std::vector<std::filesystem::path> list;
      std::atexit([] {
        std::error_code ec;
        for (const auto& d : list) std::filesystem::remove_all(d, ec);
      });
      return &list;
    }();
    dirs->push_back(dir_);
  }

  /// Writes the bytes to <dir>/<file>, truncating, and returns its path.
  std::string Write(const std::string& file, const uint8_t* data, size_t size) const {
    const std::string path = (dir_ / file).string();
    FILE* f = std::fopen(path.c_str(), "wb");
    if (!f) std::abort();  // the harness itself is broken: stop loudly
    if (size > 0 && std::fwrite(data, 1, size, f) != size) std::abort();
    std::fclose(f);
    return path;
  }
  std::string Write(const std::string& file, const std::string& text) const {
    return Write(file, reinterpret_cast<const uint8_t*>(text.data()), text.size());
  }

  /// Copies the files of folder `from` whose names end in `suffix`.
  void CopyFrom(const std::filesystem::path& from, const std::string& suffix) const {
    std::error_code ec;
    for (const auto& e : std::filesystem::directory_iterator(from, ec)) {
      const std::string name = e.path().filename().string();
      if (name.size() >= suffix.size() &&
          name.compare(name.size() - suffix.size(), suffix.size(), suffix) == 0)
        std::filesystem::copy_file(e.path(), dir_ / name,
                                   std::filesystem::copy_options::overwrite_existing, ec);
    }
  }

 private:
  std::filesystem::path dir_;
};

/// LoadScene as `beamrad solve` calls it: the reader, then FinishPolygon on
/// every face (degenerate ones dropped and counted); warnings are collected,
/// not printed.
inline void LoadSceneOrInputError(const std::string& path, const LoadOptions& options) {
  try {
    std::vector<std::string> warnings;
    LoadScene(path, options, &warnings);
  } catch (const InputError&) {
  }
}

/// OBJ (radiosity/obj_reader.cpp): the input is scene.obj, next to the
/// repository's MTL files (office.mtl, cornell-box.mtl, box.mtl, the badinput
/// cases', scenes/cornell's CornellBox-Original.mtl), so the seed scenes' `mtllib`
/// and `usemtl` lines resolve and the material code is reached.
inline void FuzzObj(const uint8_t* data, size_t size) {
  static const ScratchDir dir = [] {
    ScratchDir d("obj");
    d.CopyFrom(std::string(BEAMRAD_SOURCE_DIR) + "/scenes", ".mtl");
    d.CopyFrom(std::string(BEAMRAD_SOURCE_DIR) + "/tests/io/badinput/corpus", ".mtl");
    d.CopyFrom(std::string(BEAMRAD_SOURCE_DIR) + "/scenes/cornell", ".mtl");
    return d;
  }();
  LoadSceneOrInputError(dir.Write("scene.obj", data, size), LoadOptions());
}

/// MTL (obj_reader.cpp's ScanMtl, then tinyobjloader's material parser): the
/// input is lib.mtl, named by a fixed scene.obj, a quad that uses material `m`
/// (the dictionary's name). Input without an `m` fails at the usemtl line,
/// after both MTL parsers have run over it.
inline void FuzzMtl(const uint8_t* data, size_t size) {
  static const ScratchDir dir("mtl");
  static const std::string scene = dir.Write("scene.obj",
                                             "mtllib lib.mtl\n"
                                             "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n"
                                             "usemtl m\n"
                                             "f 1 2 3 4\n");
  dir.Write("lib.mtl", data, size);
  LoadSceneOrInputError(scene, LoadOptions());
}

/// PLY and OFF (radiosity/ply_reader.cpp: PLY's pre-pass and OpenMesh's
/// reader, ASCII OFF's own line reader, binary OFF's checks and OpenMesh),
/// with a colour and a coordinate --emit rule so that the colour and emitter
/// code runs too.
inline const LoadOptions& PlyOffOptions() {
  static const LoadOptions options = [] {
    LoadOptions o;
    o.emitters.push_back(ParseEmitterRule("#ffffff=17,12,4"));
    o.emitters.push_back(ParseEmitterRule("z>2.5=10"));
    return o;
  }();
  return options;
}
inline void FuzzPly(const uint8_t* data, size_t size) {
  static const ScratchDir dir("ply");
  LoadSceneOrInputError(dir.Write("scene.ply", data, size), PlyOffOptions());
}
inline void FuzzOff(const uint8_t* data, size_t size) {
  static const ScratchDir dir("off");
  LoadSceneOrInputError(dir.Write("scene.off", data, size), PlyOffOptions());
}

/// MGF (radiosity/mgf_reader.cpp): the input is scene.mgf, next to a fixed,
/// valid inc.mgf (a material and a face), so `i inc.mgf [xform]` reaches the
/// include code; `i scene.mgf` is the cycle error. ReadMgf runs with bounds on
/// the expansion far below the defaults (a few bytes of `xf -a` may
/// legitimately ask for millions of faces, which would take the sanitized
/// build past -timeout without being a bug); then every surface is finished
/// as LoadScene does.
inline void FuzzMgf(const uint8_t* data, size_t size) {
  static const ScratchDir dir = [] {
    ScratchDir d("mgf");
    d.Write("inc.mgf",
            "m white =\n\tc\n\trd 0.7\n"
            "v a =\n\tp 0 0 0\nv b =\n\tp 1 0 0\nv c =\n\tp 1 1 0\nv d =\n\tp 0 1 0\n"
            "m white\nf a b c d\n");
    return d;
  }();
  MgfOptions mgf;
  mgf.max_statements = 200'000;
  mgf.max_surfaces = 20'000;
  try {
    Scene scene;
    LoadWarnings warnings;
    ReadMgf(dir.Write("scene.mgf", data, size), LoadOptions(), &scene, &warnings, mgf);
    AABB box;  // LoadScene's checks and scene epsilon, from the finite vertices
    for (const Surface& s : scene.surfaces)
      for (const Vec3& p : s.polygon)
        if (std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z)) {
          if (std::max({std::fabs(p.x), std::fabs(p.y), std::fabs(p.z)}) > kMaxCoordinate)
            return;  // LoadScene's InputError "lies beyond ±1e9 m"
          box.Extend(p);
        }
    const double eps = std::max(1e-6 * box.Diagonal(), 1e-9);
    for (Surface& s : scene.surfaces) FinishPolygon(&s, eps);
  } catch (const InputError&) {
  }
}

/// Sensors CSV (radiosity/sensors.cpp: ReadSensors, what --sensors reads).
inline void FuzzSensors(const uint8_t* data, size_t size) {
  static const ScratchDir dir("sensors");
  try {
    ReadSensors(dir.Write("sensors.csv", data, size));
  } catch (const InputError&) {
  }
}

/// Photometric files (radiosity/ies_reader.cpp as lum.ies, eulumdat_reader.cpp as lum.ldt):
/// ReadPhotometry, then what the solver asks of a good file — I(ω) in a few directions and
/// the flux — so the lookup and the symmetry expansion run on whatever the reader accepted.
/// The IES input sits next to a fixed valid TILT file `tilt.dat`, so `TILT=tilt.dat` reads it.
inline void FuzzPhotometry(const char* name, const uint8_t* data, size_t size) {
  static const ScratchDir dir = [] {
    ScratchDir d("photometry");
    d.Write("tilt.dat", "1\n3\n0 45 90\n1 0.9 0.8\n");
    return d;
  }();
  try {
    const Photometry p = ReadPhotometry(dir.Write(name, data, size));
    double sum = p.Flux();
    for (const Vec3& w : {Vec3(0, 0, -1), Vec3(0, 0, 1), Vec3(1, 0, 0), Vec3(0.6, -0.48, -0.64)})
      sum += p.Intensity(w);
    if (!(sum >= 0)) std::abort();  // a NaN or negative intensity from an accepted file is a bug
  } catch (const InputError&) {
  }
}
inline void FuzzIes(const uint8_t* data, size_t size) {
  FuzzPhotometry("lum.ies", data, size);
}
inline void FuzzLdt(const uint8_t* data, size_t size) {
  FuzzPhotometry("lum.ldt", data, size);
}

}  // namespace beamrad::fuzz
