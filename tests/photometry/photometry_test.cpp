// tests/photometry/photometry_test.cpp — photometric luminaires (issue 17, points 1 and 4).
//
// The bundled files of scenes/luminaires/ (scenes/README.md): examp1.ies (LM-63-1995,
// quadrant symmetric, feet, rectangular opening), wallwasher.ies (LM-63-2002, bilateral
// 0–180, TILT=INCLUDE, round opening), asymmetric.ldt (EULUMDAT, Isym 0, rectangular
// area), flood_typeb.ies (type B) and signal_typea.ies (type A). What holds:
//   - the readers give the file's own numbers at the table's nodes, their symmetric images,
//     and the mean of the four corners at a cell's centre (bilinear);
//   - the flux the solver delivers into a closed black box, integrated here over the mesh
//     (not by the code under test), equals the file's photometric lumens to 1 %: the stated
//     lamp lumens × LORL for EULUMDAT, the zonal lumens of the raw table (this file's own
//     parse and zonal-constant sum) for IES;
//   - direct illuminance on a black floor equals I(C, γ) cosθ / d² to 0.5 % wherever
//     d ≥ 5 × the opening size, with (C, γ) computed here from the geometry and this file's
//     own aiming rotation, for straight-down and aimed luminaires;
//   - near the opening the illuminance stays finite and matches a brute-force integral over
//     the opening;
//   - type A is the type B web turned by Rz(+90°), and one analytic law written as a type A
//     and as a type C file gives the same intensity and floor illuminance to 1e-6;
//   - bad files fail with file:line; placement files, grids and MGF `ies` place what they say.
#include "photometry/photometry.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "io/scene_io.h"
#include "mesh/mesh.h"
#include "pipeline/solve_job.h"
#include "tests/common/test_scenes.h"
#include "transport/luminaires.h"
#include "transport/solver.h"
#include "util/error.h"
#include "visibility/visibility.h"

namespace beamrad {
namespace {

namespace fs = std::filesystem;
const fs::path kLuminaires = fs::path(BEAMRAD_SOURCE_DIR) / "scenes" / "luminaires";
const fs::path kCorpus = fs::path(BEAMRAD_SOURCE_DIR) / "tests" / "io" / "badinput" / "corpus";
constexpr double kDeg = M_PI / 180;

std::string Path(const char* name) {
  return (kLuminaires / name).string();
}

// --- this test's own reading of an IES table (type C, TILT NONE or INCLUDE) -------------

struct RawTable {
  std::vector<double> v, h;
  std::vector<std::vector<double>> cd;  ///< [h][v], × multiplier × ballast factor
  double lamp_lumens = 0;
  int type = 1;  ///< 1 = C, 2 = B, 3 = A
};

RawTable RawIes(const std::string& path) {
  std::ifstream in(path);
  std::string line, tilt;
  while (std::getline(in, line))
    if (line.rfind("TILT=", 0) == 0) {
      tilt = line.substr(5);
      break;
    }
  while (!tilt.empty() && (tilt.back() == '\r' || tilt.back() == ' ')) tilt.pop_back();
  std::vector<double> n;
  std::string word;
  while (in >> word) n.push_back(std::stod(word));
  size_t k = 0;
  if (tilt == "INCLUDE") k = 2 + 2 * size_t(n[1]);
  RawTable t;
  const double lamps = n[k], lumens = n[k + 1], mult = n[k + 2];
  const size_t nv = size_t(n[k + 3]), nh = size_t(n[k + 4]);
  const double ballast = n[k + 10];
  t.type = int(n[k + 5]);
  t.lamp_lumens = lamps * lumens;
  k += 13;
  t.v.assign(n.begin() + long(k), n.begin() + long(k + nv));
  k += nv;
  t.h.assign(n.begin() + long(k), n.begin() + long(k + nh));
  k += nh;
  for (size_t i = 0; i < nh; ++i) {
    t.cd.emplace_back();
    for (size_t j = 0; j < nv; ++j) t.cd.back().push_back(n[k++] * mult * ballast);
  }
  EXPECT_EQ(k, n.size()) << path;
  return t;
}

/// Zonal lumens (the IES zonal-constant method): each vertical sample owns the zone halfway
/// to its neighbours, each horizontal plane the sector halfway to its neighbours (type C:
/// a table over 0–90 or 0–180 stands for the whole circle by symmetry).
double ZonalLumens(const RawTable& t) {
  if (t.type != 1) {
    // Types A and B: dΩ = cos H dH dV; a horizontal range from 0 stands for ±H.
    const double mirror = t.h.front() == 0 ? 2 : 1;
    double flux = 0;
    for (size_t i = 0; i < t.h.size(); ++i) {
      const double lo = i == 0 ? t.h[0] : 0.5 * (t.h[i - 1] + t.h[i]);
      const double hi = i + 1 == t.h.size() ? t.h[i] : 0.5 * (t.h[i] + t.h[i + 1]);
      for (size_t j = 0; j < t.v.size(); ++j) {
        const double vlo = j == 0 ? t.v[0] : 0.5 * (t.v[j - 1] + t.v[j]);
        const double vhi = j + 1 == t.v.size() ? t.v[j] : 0.5 * (t.v[j] + t.v[j + 1]);
        flux +=
            mirror * t.cd[i][j] * (vhi - vlo) * kDeg * (std::sin(hi * kDeg) - std::sin(lo * kDeg));
      }
    }
    return flux;
  }
  const double span = t.h.back() - t.h.front();
  const double circle_factor = span > 0 ? 360.0 / span : 0;
  double flux = 0;
  for (size_t i = 0; i < t.h.size(); ++i) {
    double sector = 2 * M_PI;  // a single plane: axial symmetry
    if (t.h.size() > 1) {
      const double lo = i == 0 ? t.h[0] : 0.5 * (t.h[i - 1] + t.h[i]);
      const double hi = i + 1 == t.h.size() ? t.h[i] : 0.5 * (t.h[i] + t.h[i + 1]);
      sector = (hi - lo) * kDeg * circle_factor;
    }
    for (size_t j = 0; j < t.v.size(); ++j) {
      const double lo = j == 0 ? t.v[0] : 0.5 * (t.v[j - 1] + t.v[j]);
      const double hi = j + 1 == t.v.size() ? t.v[j] : 0.5 * (t.v[j] + t.v[j + 1]);
      flux += t.cd[i][j] * sector * (std::cos(lo * kDeg) - std::cos(hi * kDeg));
    }
  }
  return flux;
}

/// The file's photometric lumens, read or integrated here.
double FilePhotometricLumens(const std::string& name) {
  const std::string path = Path(name.c_str());
  if (name.size() > 4 && name.substr(name.size() - 4) == ".ldt") {
    std::ifstream in(path);
    std::vector<std::string> lines;
    std::string line;
    while (std::getline(in, line)) lines.push_back(line);
    const double lorl = std::stod(lines[22]);           // line 23
    const double lamp_flux = std::stod(lines[26 + 2]);  // line 29 (one lamp set)
    return lamp_flux * lorl / 100;
  }
  return ZonalLumens(RawIes(path));
}

// --- readers ---------------------------------------------------------------------------------

TEST(Photometry, ReadsExamp1) {
  const Photometry p = ReadPhotometry(Path("examp1.ies"));
  EXPECT_EQ(p.format, "IES IESNA95");
  EXPECT_EQ(p.type, PhotometricType::kC);
  EXPECT_EQ(p.symmetry, "quadrant");
  EXPECT_EQ(p.lamps, 2);
  EXPECT_DOUBLE_EQ(p.lamp_lumens, 5800);
  EXPECT_DOUBLE_EQ(p.input_watts, 63.7);
  EXPECT_EQ(p.vertical.size(), 73u);
  EXPECT_EQ(p.horizontal.front(), 0);
  EXPECT_EQ(p.horizontal.back(), 360);
  EXPECT_EQ(p.horizontal.size(), 17u);  // 0, 22.5, …, 360
  EXPECT_EQ(p.opening.shape, LuminousOpening::Shape::kRectangle);
  EXPECT_NEAR(p.opening.width, 0.85 * 0.3048, 1e-12);
  EXPECT_NEAR(p.opening.length, 4.04 * 0.3048, 1e-12);
  EXPECT_NEAR(p.opening.height, 0.292 * 0.3048, 1e-12);
}

TEST(Photometry, NodesAreTheFileValuesAndCellCentresTheirMean) {
  for (const char* name : {"examp1.ies", "wallwasher.ies"}) {
    SCOPED_TRACE(name);
    const RawTable t = RawIes(Path(name));
    const Photometry p = ReadPhotometry(Path(name));
    const bool quadrant = t.h.back() == 90;
    for (size_t i = 0; i < t.h.size(); ++i)
      for (size_t j = 0; j < t.v.size(); ++j) {
        const double c = t.h[i], g = t.v[j], expect = t.cd[i][j];
        EXPECT_NEAR(p.IntensityAt(c, g), expect, 1e-9);
        EXPECT_NEAR(p.IntensityAt(360 - c, g), expect, 1e-9);  // both: mirror in 0–180
        if (quadrant) {
          EXPECT_NEAR(p.IntensityAt(180 - c, g), expect, 1e-9);
          EXPECT_NEAR(p.IntensityAt(180 + c, g), expect, 1e-9);
        }
        if (i + 1 < t.h.size() && j + 1 < t.v.size()) {
          const double mean =
              0.25 * (t.cd[i][j] + t.cd[i + 1][j] + t.cd[i][j + 1] + t.cd[i + 1][j + 1]);
          EXPECT_NEAR(p.IntensityAt(0.5 * (c + t.h[i + 1]), 0.5 * (g + t.v[j + 1])), mean, 1e-9);
        }
      }
    // Beyond the measured vertical range (wallwasher: 0–90) there is no light.
    if (t.v.back() < 180) {
      EXPECT_EQ(p.IntensityAt(0, t.v.back() + 1), 0);
    }
  }
}

TEST(Photometry, TypeBNodesAndTheirLateralMirror) {
  const RawTable t = RawIes(Path("flood_typeb.ies"));
  const Photometry p = ReadPhotometry(Path("flood_typeb.ies"));
  EXPECT_EQ(p.type, PhotometricType::kB);
  EXPECT_EQ(p.horizontal.front(), -90);  // H 0..90 mirrored
  EXPECT_NEAR(p.opening.length, 0.4, 1e-12);
  EXPECT_NEAR(p.opening.width, 0.3, 1e-12);
  for (size_t i = 0; i < t.h.size(); ++i)
    for (size_t j = 0; j < t.v.size(); ++j) {
      EXPECT_NEAR(p.IntensityAt(t.h[i], t.v[j]), t.cd[i][j], 1e-9);
      EXPECT_NEAR(p.IntensityAt(-t.h[i], t.v[j]), t.cd[i][j], 1e-9);
    }
}

TEST(Photometry, EulumdatNodesAreCdPerKlmTimesLampFlux) {
  const Photometry p = ReadPhotometry(Path("asymmetric.ldt"));
  EXPECT_EQ(p.format, "EULUMDAT");
  EXPECT_EQ(p.symmetry, "none");
  EXPECT_DOUBLE_EQ(p.lamp_lumens, 4000);
  EXPECT_EQ(p.horizontal.size(), 25u);  // 0, 15, …, 345 and 360 = 0
  EXPECT_EQ(p.vertical.size(), 37u);
  EXPECT_NEAR(p.opening.length, 0.6, 1e-12);
  EXPECT_NEAR(p.opening.width, 0.3, 1e-12);
  // The generator's function (make_luminaires.py) at nodes, 4 decimals in the file.
  for (double c = 0; c < 360; c += 15)
    for (double g = 0; g <= 180; g += 5) {
      const double cr = c * kDeg, gr = g * kDeg;
      const double klm = g <= 90 ? 250 * std::pow(std::cos(gr), 2) *
                                       (1 + 0.3 * std::cos(cr) + 0.2 * std::sin(cr) * std::sin(gr))
                                 : -20 * std::cos(gr);
      EXPECT_NEAR(p.IntensityAt(c, g), 4 * klm, 4 * 6e-5) << c << " " << g;
    }
  EXPECT_NEAR(p.IntensityAt(360, 30), p.IntensityAt(0, 30), 1e-12);
}

TEST(Photometry, FluxIsTheFilesPhotometricLumens) {
  for (const char* name :
       {"examp1.ies", "wallwasher.ies", "asymmetric.ldt", "flood_typeb.ies", "signal_typea.ies"}) {
    const Photometry p = ReadPhotometry(Path(name));
    const double file = FilePhotometricLumens(name);
    EXPECT_NEAR(p.Flux() / file, 1, 0.01) << name << ": " << p.Flux() << " lm vs " << file;
    std::printf("  %s: Flux() %.2f lm, file %.2f lm (%+.3f %%)\n", name, p.Flux(), file,
                100 * (p.Flux() / file - 1));
  }
  // The examp1 luminaire's LOR is plausible for a direct/indirect pendant.
  const Photometry e = ReadPhotometry(Path("examp1.ies"));
  const double lor = e.Flux() / e.lamp_lumens;
  EXPECT_GT(lor, 0.5);
  EXPECT_LT(lor, 1.0);
}

TEST(Photometry, TypeBFluxAndAxes) {
  // A uniform 100 cd type B table over H, V ∈ [−90, 90] covers the front hemisphere: 200π lm.
  const fs::path dir = fs::path(::testing::TempDir()) / "beamrad-photometry-typeb";
  fs::create_directories(dir);
  std::ofstream(dir / "b.ies") << "IESNA:LM-63-2002\nTILT=NONE\n1 -1 1 3 3 2 2 0 0 0\n1 1 0\n"
                                  "-90 0 90\n0 45 90\n100 100 100\n100 100 100\n100 50 100\n";
  const Photometry p = ReadPhotometry((dir / "b.ies").string());
  EXPECT_EQ(p.type, PhotometricType::kB);
  EXPECT_EQ(p.lamp_lumens, 0);                          // absolute
  EXPECT_EQ(p.horizontal.size(), 5u);                   // mirrored: −90, −45, 0, 45, 90
  EXPECT_NEAR(p.Intensity(Vec3(0, 0, -1)), 100, 1e-9);  // the photometric axis is −Z
  // The row of H = 90 (towards +Y) reads 50 at V = 0; H = −90 is its mirror image.
  EXPECT_NEAR(p.IntensityAt(90, 0), 50, 1e-9);
  EXPECT_NEAR(p.IntensityAt(-90, 0), 50, 1e-9);
  EXPECT_NEAR(p.IntensityAt(67.5, 0), 75, 1e-9);
  EXPECT_NEAR(p.Intensity(Vec3(0, 1, 0)), 50, 1e-9);
  EXPECT_NEAR(p.Intensity(Vec3(0, -1, 0)), 50, 1e-9);
  // H = 67.5, V = 0: cosH·(−Z) + sinH·Y.
  EXPECT_NEAR(p.Intensity(Vec3(0, std::sin(67.5 * kDeg), -std::cos(67.5 * kDeg))), 75, 1e-9);
  EXPECT_NEAR(p.Intensity(Vec3(1, 0, 0)), 100, 1e-9);  // H 0, V 90: +X
  EXPECT_EQ(p.Intensity(Vec3(0, 0, 1)), 0);            // behind the floodlight
  fs::remove_all(dir);
  // Flux of a constant table over the hemisphere, closed form.
  std::ofstream(dir.string() + ".ies") << "IESNA:LM-63-2002\nTILT=NONE\n1 -1 1 2 2 2 2 0 0 0\n"
                                          "1 1 0\n-90 90\n-90 90\n100 100\n100 100\n";
  EXPECT_NEAR(ReadPhotometry(dir.string() + ".ies").Flux(), 200 * M_PI, 1e-9);
  fs::remove(dir.string() + ".ies");
}

TEST(Photometry, TypeANodesAndTheirLateralMirror) {
  const RawTable t = RawIes(Path("signal_typea.ies"));
  const Photometry p = ReadPhotometry(Path("signal_typea.ies"));
  EXPECT_EQ(t.type, 3);
  EXPECT_EQ(p.type, PhotometricType::kA);
  EXPECT_EQ(p.horizontal.front(), -90);  // H 0..90 mirrored
  EXPECT_EQ(p.symmetry, "lateral");
  EXPECT_NEAR(p.opening.length, 0.15, 1e-12);
  EXPECT_NEAR(p.opening.width, 0.1, 1e-12);
  for (size_t i = 0; i < t.h.size(); ++i)
    for (size_t j = 0; j < t.v.size(); ++j) {
      EXPECT_NEAR(p.IntensityAt(t.h[i], t.v[j]), t.cd[i][j], 1e-9);
      EXPECT_NEAR(p.IntensityAt(-t.h[i], t.v[j]), t.cd[i][j], 1e-9);
    }
}

TEST(Photometry, TypeAAxesAndTheTypeBWebTurnedAboutZ) {
  // photometry.h: ω = cosH (cosV·(−Z) + sinV·Y) − sinH·X, the type B web turned by Rz(+90°).
  const fs::path dir = fs::path(::testing::TempDir()) / "beamrad-photometry-typea";
  fs::create_directories(dir);
  const std::string table =
      "1 -1 1 3 3 %d 2 0 0 0\n1 1 0\n-90 0 90\n0 45 90\n"
      "20 100 60\n30 90 70\n50 50 50\n";
  for (int type : {2, 3}) {
    char text[256];
    std::snprintf(text, sizeof text, table.c_str(), type);
    std::ofstream(dir / (type == 2 ? "b.ies" : "a.ies"))
        << "IESNA:LM-63-2002\n[LUMINAIRE] axes\nTILT=NONE\n"
        << text;
  }
  const Photometry a = ReadPhotometry((dir / "a.ies").string());
  const Photometry b = ReadPhotometry((dir / "b.ies").string());
  EXPECT_EQ(a.type, PhotometricType::kA);
  EXPECT_NEAR(a.Intensity(Vec3(0, 0, -1)), 100, 1e-9);  // the photometric axis is −Z
  EXPECT_NEAR(a.Intensity(Vec3(0, 1, 0)), 60, 1e-9);    // H 0, V 90: +Y
  EXPECT_NEAR(a.Intensity(Vec3(0, -1, 0)), 20, 1e-9);   // H 0, V −90: −Y
  EXPECT_NEAR(a.Intensity(Vec3(-1, 0, 0)), 50, 1e-9);   // H 90: the pole, −X
  EXPECT_NEAR(a.Intensity(Vec3(1, 0, 0)), 50, 1e-9);    // H −90, the mirror image
  const double s = std::sqrt(0.5);
  EXPECT_NEAR(a.Intensity(Vec3(-s, 0, -s)), 90, 1e-9);  // H 45, V 0
  EXPECT_NEAR(a.Intensity(Vec3(0, s, -s)), 80, 1e-9);   // H 0, V 45: halfway 100 → 60
  EXPECT_EQ(a.Intensity(Vec3(0, 0, 1)), 0);             // behind the lamp
  EXPECT_NEAR(a.Flux(), b.Flux(), 1e-12 * b.Flux());
  // The same table read as type A and as type B: I_A(Rz(90°) ω) = I_B(ω) in every direction.
  uint64_t state = 12345;
  const auto unit = [&state] {
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    return double(state >> 11) / double(1ull << 53);
  };
  for (int k = 0; k < 2000; ++k) {
    const double z = 2 * unit() - 1, phi = 2 * M_PI * unit(), r = std::sqrt(1 - z * z);
    const Vec3 w(r * std::cos(phi), r * std::sin(phi), z);
    EXPECT_NEAR(a.Intensity(Vec3(-w.y, w.x, w.z)), b.Intensity(w), 1e-9) << w.x << " " << w.y;
  }
  fs::remove_all(dir);
}

// One analytic distribution over the lower hemisphere, tabulated by 0.4° as a type A and as a
// type C file. Bilinear interpolation errs by at most h²/8 (|f_aa| + |f_bb|) in each table's own
// angles: with f = 1000 + 8 ω_x + 4 ω_y + 12 ω_z² that is below 4e-7 of f in either, so the two
// agree to 1e-6 wherever the frames are the same, and a wrong axis, sign or angle role in either
// shows as about 1 % (8/1000 and 4/1000 flipped).
double HemisphereLaw(const Vec3& w) {
  return 1000 + 8 * w.x + 4 * w.y + 12 * w.z * w.z;
}

void WriteTypeAAndTypeC(const fs::path& dir) {
  const double step = 0.4;
  const int n90 = 225;  // 90 / 0.4
  std::ofstream a(dir / "law_a.ies"), c(dir / "law_c.ies");
  a << "IESNA:LM-63-2002\n[LUMINAIRE] analytic, type A\nTILT=NONE\n1 -1 1 " << 2 * n90 + 1 << " "
    << 2 * n90 + 1 << " 3 2 0.1 0.2 0\n1 1 0\n";
  c << "IESNA:LM-63-2002\n[LUMINAIRE] analytic, type C\nTILT=NONE\n1 -1 1 " << n90 + 1 << " "
    << 4 * n90 + 1 << " 1 2 0.1 0.2 0\n1 1 0\n";
  char buf[32];
  for (int i = -n90; i <= n90; ++i) a << (i * step) << (i == n90 ? "\n" : " ");  // V
  for (int i = -n90; i <= n90; ++i) a << (i * step) << (i == n90 ? "\n" : " ");  // H
  for (int i = -n90; i <= n90; ++i) {
    const double h = i * step * kDeg;
    for (int j = -n90; j <= n90; ++j) {
      const double v = j * step * kDeg;
      const Vec3 w = std::cos(h) * (std::cos(v) * Vec3(0, 0, -1) + std::sin(v) * Vec3(0, 1, 0)) -
                     std::sin(h) * Vec3(1, 0, 0);
      std::snprintf(buf, sizeof buf, "%.12g", HemisphereLaw(w));
      a << buf << (j == n90 ? "\n" : " ");
    }
  }
  for (int j = 0; j <= n90; ++j) c << (j * step) << (j == n90 ? "\n" : " ");          // γ
  for (int i = 0; i <= 4 * n90; ++i) c << (i * step) << (i == 4 * n90 ? "\n" : " ");  // C
  for (int i = 0; i <= 4 * n90; ++i) {
    const double cc = i * step * kDeg;
    for (int j = 0; j <= n90; ++j) {
      const double g = j * step * kDeg;
      const Vec3 w(std::sin(g) * std::cos(cc), std::sin(g) * std::sin(cc), -std::cos(g));
      std::snprintf(buf, sizeof buf, "%.12g", HemisphereLaw(w));
      c << buf << (j == n90 ? "\n" : " ");
    }
  }
}

TEST(Photometry, TypeAAndTypeCOfOneDistributionGiveTheSameIntensity) {
  const fs::path dir = fs::path(::testing::TempDir()) / "beamrad-photometry-a-vs-c";
  fs::create_directories(dir);
  WriteTypeAAndTypeC(dir);
  const Photometry a = ReadPhotometry((dir / "law_a.ies").string());
  const Photometry c = ReadPhotometry((dir / "law_c.ies").string());
  ASSERT_EQ(a.type, PhotometricType::kA);
  ASSERT_EQ(c.type, PhotometricType::kC);
  uint64_t state = 777;
  const auto unit = [&state] {
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    return double(state >> 11) / double(1ull << 53);
  };
  double worst = 0;
  for (int k = 0; k < 20000; ++k) {
    const double z = -unit(), phi = 2 * M_PI * unit(), r = std::sqrt(1 - z * z);
    const Vec3 w(r * std::cos(phi), r * std::sin(phi), z);  // the lower hemisphere
    const double ia = a.Intensity(w), ic = c.Intensity(w);
    worst = std::max(worst, std::fabs(ia / ic - 1));
    EXPECT_NEAR(ia / ic, 1, 1e-6) << w.x << " " << w.y << " " << w.z;
  }
  EXPECT_NEAR(a.Flux() / c.Flux(), 1, 1e-6);
  EXPECT_EQ(a.Intensity(Vec3(0.3, 0.2, 0.9)), 0);  // neither emits upwards
  EXPECT_EQ(c.Intensity(Vec3(0.3, 0.2, 0.9)), 0);
  std::printf("  type A vs type C of one law: worst |I_A/I_C - 1| = %.2e over 20000 directions\n",
              worst);
  fs::remove_all(dir);
}

// --- aiming ------------------------------------------------------------------------------------

/// This test's own rotation: Rz(yaw) · Ry(−pitch) · Rz(roll) as matrices.
std::array<Vec3, 3> TestAxes(double yaw, double pitch, double roll) {
  const auto rz = [](double a) {
    return glm::dmat3(std::cos(a), std::sin(a), 0, -std::sin(a), std::cos(a), 0, 0, 0, 1);
  };
  const double p = -pitch * kDeg;
  const glm::dmat3 ry(std::cos(p), 0, -std::sin(p), 0, 1, 0, std::sin(p), 0, std::cos(p));
  const glm::dmat3 m = rz(yaw * kDeg) * ry * rz(roll * kDeg);
  return {m[0], m[1], m[2]};
}

TEST(Photometry, AimByAnglesAndTarget) {
  const auto a = AimByAngles(30, 20, 10);
  const auto b = TestAxes(30, 20, 10);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(Length(a[size_t(k)] - b[size_t(k)]), 0, 1e-12) << k;
  // Pitch 90 turns the nadir towards +X.
  EXPECT_NEAR(Length(-AimByAngles(0, 90, 0)[2] - Vec3(1, 0, 0)), 0, 1e-12);
  const Vec3 pos(1, 2, 3), target(4, -1, 0);
  const auto t = AimAtTarget(pos, target, 0);
  EXPECT_NEAR(Length(-t[2] - Normalize(target - pos)), 0, 1e-12);
}

// --- the solver ----------------------------------------------------------------------------

struct Setup {
  Scene scene;
  Mesh mesh;
  std::unique_ptr<Visibility> visibility;
  LuminaireSet luminaires;
  std::unique_ptr<ProgressiveSolver> solver;
};

std::unique_ptr<Setup> ShootOnce(Scene scene, double mesh_size,
                                 const std::vector<LuminairePlacement>& placements) {
  auto s = std::make_unique<Setup>();
  s->scene = std::move(scene);
  MeshOptions mo;
  mo.mesh_size = mesh_size;
  mo.patch_size = std::max(1.0, mesh_size);
  const double eps = RayEpsilon(s->scene);
  s->mesh = BuildMesh(s->scene, mo, eps);
  s->visibility = MakeEmbreeVisibility(s->scene, eps);
  s->luminaires.Add(placements);
  SolverOptions so;
  so.converge = 1e-9;
  s->solver = std::make_unique<ProgressiveSolver>(s->scene, s->mesh, *s->visibility, so);
  s->solver->SetLuminaires(&s->luminaires.Luminaires());
  for (size_t k = 0; k < placements.size(); ++k) EXPECT_TRUE(s->solver->Shoot());
  return s;
}

LuminairePlacement At(const char* file, const Vec3& p, double yaw = 0, double pitch = 0,
                      double roll = 0) {
  LuminairePlacement l;
  l.file = Path(file);
  l.position = p;
  l.axes = AimByAngles(yaw, pitch, roll);
  l.source = "test";
  return l;
}

/// Lumens landing on the mesh: Σ_elements area × mean of its vertices' direct lux.
double MeshLumens(const Setup& s) {
  double lumens = 0;
  for (const Element& e : s.mesh.elements) {
    const Vec3 a = s.mesh.vertices[e.v[0]].position, b = s.mesh.vertices[e.v[1]].position,
               c = s.mesh.vertices[e.v[2]].position;
    const double area = (e.count == 4 ? 1.0 : 0.5) * Length(Cross(b - a, c - a));
    double lux = 0;
    for (int k = 0; k < e.count; ++k)
      lux += IlluminanceLux(s.solver->DirectIrradiance()[e.v[size_t(k)]]);
    lumens += area * lux / e.count;
  }
  return lumens;
}

TEST(PhotometrySolver, ClosedBlackBoxReceivesThePhotometricLumens) {
  for (const char* name :
       {"examp1.ies", "wallwasher.ies", "asymmetric.ldt", "flood_typeb.ies", "signal_typea.ies"}) {
    SCOPED_TRACE(name);
    testing::SceneBuilder b;
    const uint32_t black = b.AddMaterial("black", Rgb(0.0));
    b.AddBox(Vec3(-4, -4, -3), Vec3(4, 4, 5), /*inward=*/true, black);
    auto s = ShootOnce(b.scene(), 0.2, {At(name, Vec3(0.2, -0.1, 0.3), 0, 0, 0)});
    const double file = FilePhotometricLumens(name);
    const double received = MeshLumens(*s);
    EXPECT_NEAR(received / file, 1, 0.01) << received << " lm received, file " << file;
    std::printf("  %s: %.2f lm received by the box, file's photometric lumens %.2f (%+.3f %%)\n",
                name, received, file, 100 * (received / file - 1));
    // Bookkeeping: emitted = absorbed + unshot + escaped, and emitted = ∮ I dΩ / 179.
    const EnergyBalance e = s->solver->Energy();
    EXPECT_NEAR(e.emitted.g * kLumensPerWatt, s->luminaires.TotalFlux(), 1e-9 * file);
    EXPECT_NEAR(e.absorbed.g + e.unshot.g + e.escaped.g, e.emitted.g, 1e-9 * e.emitted.g);
    EXPECT_LT(std::fabs(e.escaped.g) / e.emitted.g, 0.01);
  }
}

TEST(PhotometrySolver, UnshotUntilShotThenBookedAsEmitted) {
  testing::SceneBuilder b;
  const uint32_t grey = b.AddMaterial("grey", Rgb(0.5));
  b.AddBox(Vec3(-2, -2, 0), Vec3(2, 2, 3), true, grey);
  Scene scene = b.scene();
  const double eps = RayEpsilon(scene);
  MeshOptions mo;
  mo.mesh_size = 0.5;
  const Mesh mesh = BuildMesh(scene, mo, eps);
  auto vis = MakeEmbreeVisibility(scene, eps);
  LuminaireSet set;
  set.Add({At("examp1.ies", Vec3(0, 0, 2.5)), At("asymmetric.ldt", Vec3(1, 0, 2.9))});
  SolverOptions so;
  so.converge = 1e-3;
  ProgressiveSolver solver(scene, mesh, *vis, so);
  solver.SetLuminaires(&set.Luminaires());
  EXPECT_NEAR(solver.UnshotFraction(), 1, 1e-12);
  EXPECT_NEAR(solver.Energy().unshot.g, set.TotalFlux() / kLumensPerWatt, 1e-9);
  solver.Run([](const ProgressiveSolver&) {});
  EXPECT_TRUE(solver.Converged());
  const EnergyBalance e = solver.Energy();
  EXPECT_NEAR(e.absorbed.g + e.unshot.g + e.escaped.g, e.emitted.g, 1e-9 * e.emitted.g);
  EXPECT_LT(std::fabs(e.escaped.g), 0.01 * e.emitted.g);  // closed box
}

TEST(PhotometrySolver, FarFieldIlluminanceIsTheInverseSquareLaw) {
  struct Case {
    const char* file;
    double yaw, pitch, roll;
  };
  for (const Case& c : {Case{"examp1.ies", 0, 0, 0}, Case{"examp1.ies", 25, 30, 10},
                        Case{"wallwasher.ies", 0, 0, 0}, Case{"wallwasher.ies", -40, 35, 0},
                        Case{"asymmetric.ldt", 0, 0, 0}, Case{"asymmetric.ldt", 60, 20, -15},
                        Case{"flood_typeb.ies", 0, 0, 0}, Case{"flood_typeb.ies", 30, 55, 20},
                        Case{"signal_typea.ies", 0, 0, 0}, Case{"signal_typea.ies", -20, 50, 30}}) {
    SCOPED_TRACE(std::string(c.file) + " yaw " + std::to_string(c.yaw) + " pitch " +
                 std::to_string(c.pitch) + " roll " + std::to_string(c.roll));
    testing::SceneBuilder b;
    const uint32_t black = b.AddMaterial("black", Rgb(0.0));
    b.AddRect(2, 0, Vec3(-15, -15, 0), Vec3(15, 15, 0), +1, black, "floor");
    // High enough that most of the lit floor lies at d ≥ 5 × the opening (examp1: 1.23 m).
    const double size = ReadPhotometry(Path(c.file)).opening.Size();
    const Vec3 lum(0.3, -0.2, std::max(3.0, 5.5 * size));
    auto s = ShootOnce(b.scene(), 0.5, {At(c.file, lum, c.yaw, c.pitch, c.roll)});
    const Photometry& p = *s->luminaires.Luminaires()[0].photometry;
    const auto axes = TestAxes(c.yaw, c.pitch, c.roll);
    int checked = 0;
    double worst = 0;
    for (uint32_t v = 0; v < s->mesh.vertices.size(); ++v) {
      // The solver evaluates a vertex at its ray origin (mesh.h), 2e-5 × the scene's size off.
      const Vec3 x = s->mesh.vertices[v].ray_origin;
      const Vec3 d = x - lum;
      const double dist = Length(d);
      if (dist < 5 * size) continue;
      const Vec3 w = d / dist;
      const Vec3 local(Dot(w, axes[0]), Dot(w, axes[1]), Dot(w, axes[2]));
      double horizontal = 0, vertical = 0;  // photometry.h: type C (C, γ), types B, A (H, V)
      if (p.type == PhotometricType::kC) {
        vertical = std::acos(-local.z) / kDeg;
        horizontal = std::atan2(local.y, local.x) / kDeg;
      } else if (p.type == PhotometricType::kA) {
        // ω = cosH (cosV·(−Z) + sinV·Y) − sinH·X.
        horizontal = std::asin(-local.x) / kDeg;
        vertical = std::atan2(local.y, -local.z) / kDeg;
      } else {
        horizontal = std::asin(local.y) / kDeg;
        vertical = std::atan2(local.x, -local.z) / kDeg;
      }
      const double tilt = s->luminaires.Luminaires()[0].multiplier;  // TILT=INCLUDE factor
      const double expect = tilt * p.IntensityAt(horizontal, vertical) * (-w.z) / (dist * dist);
      const double got = IlluminanceLux(s->solver->DirectIrradiance()[v]);
      if (expect < 1e-3) {
        EXPECT_LT(got, 2e-3);
        continue;
      }
      worst = std::max(worst, std::fabs(got / expect - 1));
      ++checked;
    }
    EXPECT_GT(checked, 500);
    EXPECT_LT(worst, 0.005);
    std::printf(
        "  %s yaw %g pitch %g roll %g: %d floor points at d >= 5 x %.3f m, worst |E/law - 1| "
        "= %.2e\n",
        c.file, c.yaw, c.pitch, c.roll, checked, size, worst);
  }
}

TEST(PhotometrySolver, TypeAAndTypeCOfOneDistributionLightTheFloorAlike) {
  // The two files of TypeAAndTypeCOfOneDistributionGiveTheSameIntensity, aimed alike over a
  // black floor: the direct illuminance of every vertex agrees to 1e-6.
  const fs::path dir = fs::path(::testing::TempDir()) / "beamrad-photometry-a-vs-c-floor";
  fs::create_directories(dir);
  WriteTypeAAndTypeC(dir);
  std::vector<std::vector<Rgb>> direct;
  for (const char* file : {"law_a.ies", "law_c.ies"}) {
    testing::SceneBuilder b;
    const uint32_t black = b.AddMaterial("black", Rgb(0.0));
    b.AddRect(2, 0, Vec3(-10, -10, 0), Vec3(10, 10, 0), +1, black, "floor");
    LuminairePlacement l = At("unused", Vec3(0.3, -0.2, 2.5), 30, 40, 15);
    l.file = (dir / file).string();
    auto s = ShootOnce(b.scene(), 0.5, {l});
    direct.push_back(s->solver->DirectIrradiance());
  }
  ASSERT_EQ(direct[0].size(), direct[1].size());
  int lit = 0;
  double worst = 0;
  for (size_t v = 0; v < direct[0].size(); ++v) {
    const double ea = IlluminanceLux(direct[0][v]), ec = IlluminanceLux(direct[1][v]);
    if (ec == 0) {
      EXPECT_EQ(ea, 0) << v;
      continue;
    }
    ++lit;
    worst = std::max(worst, std::fabs(ea / ec - 1));
    EXPECT_NEAR(ea / ec, 1, 1e-6) << v;
  }
  EXPECT_GT(lit, 1000);
  std::printf("  type A vs type C over the floor: %d lit vertices, worst |E_A/E_C - 1| = %.2e\n",
              lit, worst);
  fs::remove_all(dir);
}

TEST(PhotometrySolver, TiltFactorFollowsTheLuminairesTilt) {
  LuminaireSet set;
  set.Add({At("wallwasher.ies", Vec3(0.0), 0, 0, 0), At("wallwasher.ies", Vec3(0.0), 80, 45, 0)});
  EXPECT_NEAR(set.Luminaires()[0].multiplier, 1.0, 1e-12);
  EXPECT_NEAR(set.Luminaires()[1].multiplier, 0.5 * (0.98 + 0.95), 1e-12);  // 45° in 30–60
}

TEST(PhotometrySolver, NearFieldStaysFiniteAndMatchesTheOpeningIntegral) {
  // A ceiling vertex 0.1 m above the centre of examp1's 1.23 m × 0.26 m opening (uplight
  // about 800 cd): the point law would say 80 000 lx; the opening's cells give the integral.
  LuminaireSet set;
  set.Add({At("examp1.ies", Vec3(0.0))});
  const PlacedLuminaire& l = set.Luminaires()[0];
  const LuminousOpening& o = l.photometry->opening;
  const Vec3 x(0.05, 0.02, 0.1 + 0.5 * o.height), n(0, 0, -1);
  uint64_t rays = 0;
  const double got = LuminaireIlluminance(l, x, x, n, 0.25, nullptr, &rays);
  // Brute force: 600 × 150 × 4 cells of the box-shaped opening.
  double brute = 0;
  const int nx = 600, ny = 150, nz = 4;
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        const Vec3 y(((i + 0.5) / nx - 0.5) * o.length, ((j + 0.5) / ny - 0.5) * o.width,
                     ((k + 0.5) / nz - 0.5) * o.height);
        const Vec3 d = x - y;
        const double r = Length(d);
        const double cosr = -Dot(n, d / r);
        if (cosr > 0) brute += l.Intensity(d / r) * cosr / (r * r) / (nx * ny * nz);
      }
  EXPECT_TRUE(std::isfinite(got));
  EXPECT_LT(got, 0.5 * l.Intensity(Vec3(0, 0, 1)) / (0.1 * 0.1));
  EXPECT_NEAR(got / brute, 1, 0.03) << got << " lx vs " << brute;
  std::vector<Vec3> cells;
  LuminaireSamples(l, Length(x - l.position), 0.25, &cells);
  std::printf(
      "  0.1 m above the opening: %.1f lx (%zu cells), brute force %.1f lx, point law %.0f lx\n",
      got, cells.size(), brute, l.Intensity(Vec3(0, 0, 1)) / 0.01);
}

// --- placement -------------------------------------------------------------------------------

TEST(LuminairePlacement, FileWithGridAndAim) {
  const fs::path dir = fs::path(::testing::TempDir()) / "beamrad-placement-test";
  fs::create_directories(dir);
  std::ofstream(dir / "plan.txt")
      << "# office\n"
         "grid "
      << Path("examp1.ies")
      << " 3x4 over 0 0 6 8 at 2.7\n"
         "\n"
         "luminaire lamp.ies at 1 2 3 target 1 5 0 roll 5 multiplier 0.8\n";
  std::vector<LuminairePlacement> p;
  ReadLuminairePlacements((dir / "plan.txt").string(), &p);
  ASSERT_EQ(p.size(), 13u);
  EXPECT_NEAR(Length(p[0].position - Vec3(1, 1, 2.7)), 0, 1e-12);
  EXPECT_NEAR(Length(p[2].position - Vec3(5, 1, 2.7)), 0, 1e-12);
  EXPECT_NEAR(Length(p[11].position - Vec3(5, 7, 2.7)), 0, 1e-12);
  EXPECT_EQ(p[0].source, (dir / "plan.txt").string() + ":2");
  EXPECT_EQ(p[12].file, (dir / "lamp.ies").string());  // relative to the placement file
  EXPECT_NEAR(Length(-p[12].axes[2] - Normalize(Vec3(0, 3, -3))), 0, 1e-12);
  EXPECT_DOUBLE_EQ(p[12].multiplier, 0.8);
  for (const auto& [text, what] : std::vector<std::pair<std::string, std::string>>{
           {"grid a.ies 0x4 over 0 0 1 1 at 2", "grid size \"0x4\""},
           {"luminaire a.ies at 1 2", "missing z"},
           {"luminaire a.ies at 1 2 x", "expected z, found \"x\""},
           {"luminaire a.ies at 1 2 3 target 1 2 3", "the target is the luminaire's position"},
           {"luminaire a.ies at 1 2 3 spin 4", "unknown option \"spin\""},
           {"lamp a.ies", "expected 'at'"}}) {
    std::ofstream(dir / "bad.txt") << "\n" << text << "\n";
    std::vector<LuminairePlacement> q;
    try {
      ReadLuminairePlacements((dir / "bad.txt").string(), &q);
      ADD_FAILURE() << text << ": no error";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find((dir / "bad.txt").string() + ":2: "), std::string::npos)
          << e.what();
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    }
  }
  fs::remove_all(dir);
}

TEST(LuminairePlacement, MgfIesEntityWithMultiplierAndTransforms) {
  const fs::path dir = fs::path(::testing::TempDir()) / "beamrad-mgf-ies-test";
  fs::create_directories(dir);
  fs::copy_file(Path("examp1.ies"), dir / "examp1.ies", fs::copy_options::overwrite_existing);
  std::ofstream(dir / "room.mgf") << "m white =\n  c\n  rd 0.5\n"
                                     "v a =\n  p 0 0 0\nv b =\n  p 4 0 0\nv c =\n  p 4 4 0\n"
                                     "v d =\n  p 0 4 0\n"
                                     "m white\nf a b c d\n"
                                     "ies examp1.ies -m 2 -rz 90 -t 1 2 3\n"
                                     "xf -a 3 -t 1 0 0\n"
                                     "ies examp1.ies\n"
                                     "xf\n";
  std::vector<std::string> warnings;
  const Scene scene = LoadScene((dir / "room.mgf").string(), LoadOptions(), &warnings);
  ASSERT_EQ(scene.luminaires.size(), 4u);
  const LuminairePlacement& l = scene.luminaires[0];
  EXPECT_EQ(l.file, (dir / "examp1.ies").string());
  EXPECT_DOUBLE_EQ(l.multiplier, 2);
  EXPECT_NEAR(Length(l.position - Vec3(1, 2, 3)), 0, 1e-12);
  EXPECT_NEAR(Length(l.axes[0] - Vec3(0, 1, 0)), 0, 1e-12);  // the 0° plane turned to +Y
  EXPECT_NEAR(Length(l.axes[2] - Vec3(0, 0, 1)), 0, 1e-12);
  EXPECT_EQ(l.source, (dir / "room.mgf").string() + ":14");
  for (int k = 0; k < 3; ++k)
    EXPECT_NEAR(Length(scene.luminaires[size_t(1 + k)].position - Vec3(k, 0, 0)), 0, 1e-12);
  for (const std::string& w : warnings) EXPECT_EQ(w.find("IES"), std::string::npos) << w;
  fs::remove_all(dir);
}

// --- the job: every culling mode, a checkpoint, sensors ---------------------------------

std::string Slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

TEST(PhotometryJob, SameAnswerWithEveryCullModeThreadCountAndAfterResume) {
  // The office (its own ceiling emitter) plus a luminaire: shot first, then the patches.
  const fs::path dir = fs::path(::testing::TempDir()) / "beamrad-photometry-job";
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::ofstream(dir / "pts.csv") << "x,y,z,nx,ny,nz\n2,1.75,0.8,0,0,1\n0.5,0.5,0.8,0,0,1\n";
  SolveJobOptions job;
  job.scene_path = (fs::path(BEAMRAD_SOURCE_DIR) / "scenes" / "office.obj").string();
  job.luminaires.statements = {Path("examp1.ies") + " at 2 1.75 2.5"};
  job.mesh.mesh_size = 0.5;
  job.mesh.patch_size = 1.0;
  job.solver.max_shots = 25;
  job.quiet = true;
  job.progress = false;
  job.sensors_in = (dir / "pts.csv").string();
  std::string reference;
  for (CullMode mode : {CullMode::kNone, CullMode::kBeams, CullMode::kPyramids, CullMode::kAll}) {
    SolveJobOptions o = job;
    o.cull = mode;
    o.outputs = {(dir / "out.ply").string()};
    o.sensors_out = (dir / "lux.csv").string();
    const nlohmann::json stats = RunSolveJob(o);
    EXPECT_EQ(stats["luminaires"], 1);
    EXPECT_DOUBLE_EQ(stats["luminaire_input_watts"].get<double>(), 63.7);
    EXPECT_NEAR(stats["luminaire_flux_lm"].get<double>(), ReadPhotometry(Path("examp1.ies")).Flux(),
                1e-9);
    const std::string bytes = Slurp(dir / "out.ply") + Slurp(dir / "lux.csv");
    if (reference.empty())
      reference = bytes;
    else
      EXPECT_TRUE(bytes == reference) << "cull mode " << int(mode) << " changed the answer";
  }
  // One thread: the same bytes (every vertex writes its own slot, the gather runs in order).
  {
    SolveJobOptions o = job;
    o.threads = 1;
    o.outputs = {(dir / "one.ply").string()};
    o.sensors_out = (dir / "one.csv").string();
    RunSolveJob(o);
    EXPECT_TRUE(Slurp(dir / "one.ply") + Slurp(dir / "one.csv") == reference);
  }
  // Interrupted after the luminaire's shot and one more, resumed: the same bytes.
  SolveJobOptions first = job;
  first.outputs = {(dir / "resumed.ply").string()};
  first.sensors_out = (dir / "resumed.csv").string();
  first.checkpoint_path = (dir / "job.ckpt").string();
  first.stop_after_shots = 2;
  EXPECT_THROW(RunSolveJob(first), Interrupted);
  SolveJobOptions second = first;
  second.stop_after_shots = 0;
  second.resume_path = first.checkpoint_path;
  RunSolveJob(second);
  EXPECT_TRUE(Slurp(dir / "resumed.ply") + Slurp(dir / "resumed.csv") == reference);
  // Another luminaire position is another solve: the checkpoint is refused.
  SolveJobOptions moved = second;
  moved.luminaires.statements = {Path("examp1.ies") + " at 2 1.7 2.5"};
  EXPECT_THROW(RunSolveJob(moved), InputError);
  fs::remove_all(dir);
}

TEST(PhotometryJob, WorkedExampleOfTheReadme) {
  // README, Luminaires: the wall-washer 3 m above the black floor.
  const fs::path dir = fs::path(::testing::TempDir()) / "beamrad-photometry-readme";
  fs::create_directories(dir);
  std::ofstream(dir / "pts.csv") << "x,y,z,nx,ny,nz\n0,0,0,0,0,1\n2,0,0,0,0,1\n";
  SolveJobOptions job;
  job.scene_path = Path("black_floor.obj");
  job.luminaires.statements = {Path("wallwasher.ies") + " at 0 0 3"};
  job.quiet = true;
  job.progress = false;
  job.sensors_in = (dir / "pts.csv").string();
  job.sensors_out = (dir / "lux.csv").string();
  RunSolveJob(job);
  std::ifstream in(dir / "lux.csv");
  std::string line;
  std::getline(in, line);
  ASSERT_EQ(line.rfind("x,y,z,nx,ny,nz,E_r,E_g,E_b,illuminance_lux,", 0), 0u) << line;
  std::vector<double> lux;
  while (std::getline(in, line)) {  // the 10th column
    size_t at = 0;
    for (int k = 0; k < 9; ++k) at = line.find(',', at) + 1;
    lux.push_back(std::stod(line.substr(at, line.find(',', at) - at)));
  }
  ASSERT_EQ(lux.size(), 2u);
  // By hand: E = I cos θ / d² with the file's candela (README).
  EXPECT_NEAR(lux[0], 600.0 / 9, 1e-3);
  const double g = std::atan(2.0 / 3) / kDeg, t = (g - 30) / 5;
  const double i = 628.6234 + t * (597.9219 - 628.6234);
  EXPECT_NEAR(lux[1], i * (3 / std::sqrt(13.0)) / 13, 1e-3);
  fs::remove_all(dir);
}

TEST(PhotometryJob, CommandLineOptionsTakeOneValueEach) {
  // `--luminaire SPEC SCENE`: the scene after the option stays the scene.
  const fs::path dir = fs::path(::testing::TempDir()) / "beamrad-photometry-cli";
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::ofstream(dir / "plan.txt") << "grid " << Path("asymmetric.ldt")
                                  << " 2x1 over -1 -1 1 1 at 3\n";
  const std::string cmd = std::string("\"") + BEAMRAD_BINARY + "\" solve --luminaire '" +
                          Path("examp1.ies") + " at 0 0 3' --luminaires " +
                          (dir / "plan.txt").string() + " " + Path("black_floor.obj") +
                          " --max-shots 3 --quiet -o " + (dir / "out.ply").string() + " --stats " +
                          (dir / "stats.json").string();
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  std::ifstream in(dir / "stats.json");
  const nlohmann::json stats = nlohmann::json::parse(in);
  EXPECT_EQ(stats["luminaires"], 3);
  EXPECT_EQ(stats["shots"], 3);
  EXPECT_EQ(stats["scene"], Path("black_floor.obj"));
  fs::remove_all(dir);
}

// --- bad files -------------------------------------------------------------------------------

TEST(Photometry, BadFilesNameFileAndLine) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"ies_truncated.ies", "ies_truncated.ies:11: file ends where candela value 3 of 5"},
      {"ies_wrong_counts.ies", "ies_wrong_counts.ies:10: numbers after the candela table"},
      {"ies_negative_candela.ies", "ies_negative_candela.ies:10: negative candela value -3"},
      {"ies_unknown_type.ies", "ies_unknown_type.ies:5: unknown photometric type 4"},
      {"ies_type_a_bad_angle.ies", "ies_type_a_bad_angle.ies:8: horizontal angle 120 outside"},
      {"ies_no_tilt.ies", "ies_no_tilt.ies:10: no TILT= line"},
      {"ies_bad_horizontal.ies", "ies_bad_horizontal.ies:8: horizontal angles from 0 to 120"},
      {"ies_not_ascending.ies", "ies_not_ascending.ies:7: vertical angles not ascending"},
      {"ies_missing_tilt_file.ies", "ies_missing_tilt_file.ies:4: TILT file"},
      {"ies_negative_count.ies", "ies_negative_count.ies:5: -5 vertical angles"},
      {"ies_negative_lumens.ies", "ies_negative_lumens.ies:5: lumens per lamp -500"},
      {"ies_bad_units.ies", "ies_bad_units.ies:5: unknown units type 3"},
      {"ies_huge_multiplier.ies", "ies_huge_multiplier.ies:9: candela value 100 × the factors"},
      {"ldt_truncated.ldt", "ldt_truncated.ldt:48: file ends where intensity 3 of 3"},
      {"ldt_bad_ityp.ldt", "ldt_bad_ityp.ldt:2: type indicator Ityp 9"},
      {"ldt_bad_isym.ldt", "ldt_bad_isym.ldt:3: symmetry indicator Isym 7"},
      {"ldt_negative_intensity.ldt", "ldt_negative_intensity.ldt:49: negative intensity -5"},
      {"ldt_short_header.ldt", "ldt_short_header.ldt:12: file ends before line 16"},
      {"ldt_wrong_counts.ldt", "ldt_wrong_counts.ldt:47: γ-angle 300 outside [0, 180]"},
  };
  EXPECT_NO_THROW(ReadPhotometry((kCorpus / "ldt_ok.ldt").string()));  // the good one they break
  for (const auto& [file, expect] : cases) {
    try {
      ReadPhotometry((kCorpus / file).string());
      ADD_FAILURE() << file << ": no error";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(expect), std::string::npos)
          << file << ": " << e.what() << "\n  expected: " << expect;
    }
  }
}

}  // namespace
}  // namespace beamrad
