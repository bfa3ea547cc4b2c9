// tests/measure/room_report_test.cpp — `solve --report` (room_report.h): the HTML's, the CSV's
// and the JSON's numbers agree, they are the work-plane points' own statistics (recomputed here
// from --workplane-out), the luminaires are counted where they hang, and the page opens in
// headless Chromium with its table and plans on screen.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <regex>
#include <sstream>
#include <string>

#include "generators/scene_generators.h"
#include "io/scene_io.h"
#include "measure/falsecolor.h"
#include "tests/common/cli_util.h"
#include "tests/common/png_reader.h"

#if defined(__GNUC__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wunused-function"
#pragma GCC diagnostic ignored "-Wsign-compare"
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"
#endif
#include <stb/stb_easy_font.h>
#if defined(__GNUC__)
#pragma GCC diagnostic pop
#endif

namespace {

namespace fs = std::filesystem;
using beamrad::testing::RunCapturingStderr;
using beamrad::testing::ScratchDir;
using beamrad::testing::Slurp;

struct Report {
  nlohmann::json json;
  std::string html, csv;
};

class RoomReport : public ::testing::Test {
 protected:
  // A generated 3 × 2 office floor, solved once for the suite with the report and the
  // work-plane CSV.
  static void SetUpTestSuite() {
    dir_ = new ScratchDir("room-report");
    options_.rooms_x = 3;
    options_.rooms_y = 2;
    options_.seed = 5;
    beamrad::GenerateScene("office-floor", options_, dir_->File("floor.obj"));
    fs::create_directories(dir_->File("out"));  // an output's folder must exist (as for -o)
    const auto r = RunCapturingStderr(
        std::string("\"") + BEAMRAD_BINARY + "\" solve \"" + dir_->File("floor.obj") +
            "\" -q --max-shots 150 --report \"" + dir_->File("out/report.html") +
            "\" --workplane-out \"" + dir_->File("grid.csv") + "\" --stats \"" +
            dir_->File("stats.json") + "\" --target 150,0.3",
        dir_->File("err.txt"));
    solve_exit_ = r.exit_code;
    solve_err_ = r.err;
    if (r.exit_code != 0) return;
    report_.json = nlohmann::json::parse(Slurp(dir_->File("out/report.json")));
    report_.html = Slurp(dir_->File("out/report.html"));
    report_.csv = Slurp(dir_->File("out/report.csv"));
    stats_ = nlohmann::json::parse(Slurp(dir_->File("stats.json")));
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
  }
  void SetUp() override { ASSERT_EQ(solve_exit_, 0) << solve_err_; }

  static inline ScratchDir* dir_ = nullptr;
  static inline beamrad::GeneratorOptions options_;
  static inline Report report_;
  static inline nlohmann::json stats_;
  static inline int solve_exit_ = -1;
  static inline std::string solve_err_;
};

std::string Format(const char* format, double value) {
  char text[64];
  std::snprintf(text, sizeof text, format, value);
  return text;
}

const nlohmann::json& RoomById(const nlohmann::json& report, int id) {
  for (const nlohmann::json& room : report["rooms"])
    if (room["id"].get<int>() == id) return room;
  throw std::runtime_error("no room " + std::to_string(id));
}

// Every number cell of the HTML table is the JSON's value printed with its column's digits.
TEST_F(RoomReport, HtmlTableShowsTheJsonsNumbers) {
  const std::map<std::string, const char*> formats = {
      {"id", "%.0f"},        {"area_m2", "%.1f"},   {"points", "%.0f"}, {"E_avg_lux", "%.0f"},
      {"E_min_lux", "%.0f"}, {"E_max_lux", "%.0f"}, {"U0", "%.2f"},     {"luminaire_count", "%.0f"},
      {"lumens_lm", "%.0f"}, {"lpd_w_m2", "%.2f"}};
  const std::regex cell("<td class=\"num\" data-room=\"(\\d+)\" data-key=\"(\\w+)\">([^<]*)</td>");
  size_t cells = 0;
  for (auto it = std::sregex_iterator(report_.html.begin(), report_.html.end(), cell);
       it != std::sregex_iterator(); ++it, ++cells) {
    const nlohmann::json& room = RoomById(report_.json, std::stoi((*it)[1]));
    const std::string key = (*it)[2], text = (*it)[3];
    ASSERT_TRUE(formats.count(key)) << key;
    const nlohmann::json& value = room[key];
    EXPECT_EQ(text, value.is_number() ? Format(formats.at(key), value.get<double>()) : "&ndash;")
        << "room " << room["id"] << " " << key;
  }
  EXPECT_EQ(cells, formats.size() * report_.json["rooms"].size());
  // One PASS/FAIL per room, as the JSON says.
  for (const nlohmann::json& room : report_.json["rooms"]) {
    const bool passes = room["passes"].get<bool>();
    EXPECT_EQ(passes, room["E_avg_lux"].get<double>() >= 150 && room["U0"].get<double>() >= 0.3);
  }
  const std::regex result("class=\"(pass|fail)\">(PASS|FAIL)<");
  EXPECT_EQ(
      size_t(std::distance(std::sregex_iterator(report_.html.begin(), report_.html.end(), result),
                           std::sregex_iterator())),
      report_.json["rooms"].size());
}

// The JSON's per-room statistics are the work-plane points' own (recomputed from the CSV of
// the points), the CSV report has the same numbers, and the luminous flux over the rooms is
// the diffuse emitters' own (179 lm/W × the luminous weights of π·Ke × area, computed here).
TEST_F(RoomReport, NumbersAreThePointsOwnAndTheCsvAgrees) {
  std::map<int, std::vector<double>> lux_by_room;
  {
    std::ifstream in(dir_->File("grid.csv"));
    std::string line;
    std::getline(in, line);
    while (std::getline(in, line)) {
      std::vector<double> v;
      std::stringstream ss(line);
      std::string field;
      while (std::getline(ss, field, ',')) v.push_back(std::stod(field));
      ASSERT_GE(v.size(), 11u);
      const int room = stats_["workplanes"][size_t(v[0])]["room_id"].get<int>();
      lux_by_room[room].push_back(v[10]);
    }
  }
  ASSERT_EQ(report_.json["rooms"].size(), 6u);
  std::vector<std::string> csv_rows;
  {
    std::stringstream ss(report_.csv);
    std::string line;
    while (std::getline(ss, line)) csv_rows.push_back(line);
  }
  ASSERT_EQ(csv_rows.size(), 7u);
  for (size_t r = 0; r < 6; ++r) {
    const nlohmann::json& room = report_.json["rooms"][r];
    const std::vector<double>& lux = lux_by_room[room["id"].get<int>()];
    ASSERT_FALSE(lux.empty());
    double sum = 0, lo = 1e300, hi = -1e300;
    for (double e : lux) sum += e, lo = std::min(lo, e), hi = std::max(hi, e);
    const double avg = sum / lux.size();
    EXPECT_EQ(room["points"].get<size_t>(), lux.size());
    EXPECT_NEAR(room["E_avg_lux"].get<double>(), avg, 1e-7 * avg + 1e-9);
    EXPECT_NEAR(room["E_min_lux"].get<double>(), lo, 1e-7 * lo + 1e-9);
    EXPECT_NEAR(room["E_max_lux"].get<double>(), hi, 1e-7 * hi + 1e-9);
    EXPECT_NEAR(room["U0"].get<double>(), lo / avg, 1e-6);
    EXPECT_NEAR(room["area_m2"].get<double>(), 4.0 * 3.5, 1e-9);
    // CSV row: id,"name",area,points,E_avg,E_min,E_max,U0,...
    const std::string& row = csv_rows[r + 1];
    EXPECT_EQ(
        row.rfind(std::to_string(room["id"].get<int>()) + ",\"" + room["name"].get<std::string>() +
                      "\"," + Format("%.9g", room["area_m2"].get<double>()) + "," +
                      std::to_string(lux.size()) + "," +
                      Format("%.9g", room["E_avg_lux"].get<double>()),
                  0),
        0u)
        << row;
  }
  // The emitters' flux, room by room, against the generator's plan: lit rooms have two.
  const beamrad::OfficeFloorPlan plan = beamrad::PlanOfficeFloor(options_);
  const beamrad::Scene scene = beamrad::LoadScene(dir_->File("floor.obj"));
  double flux = 0;
  for (const beamrad::Surface& s : scene.surfaces) {
    const beamrad::Rgb ke = scene.materials[s.material].emission;
    flux += 179 * M_PI * (0.265 * ke.r + 0.670 * ke.g + 0.065 * ke.b) * s.area;
  }
  double reported = 0;
  for (const nlohmann::json& room : report_.json["rooms"]) {
    reported += room["lumens_lm"].get<double>();
    const std::string name = room["name"];
    for (const beamrad::OfficeRoom& r : plan.rooms) {
      if (name == "room" + std::to_string(r.ix) + "_" + std::to_string(r.iy)) {
        EXPECT_EQ(room["luminaire_count"].get<int>(), r.lit ? 2 : 0) << name;
      }
    }
    EXPECT_TRUE(room["lpd_w_m2"].is_null()) << "diffuse emitters state no watts";
  }
  EXPECT_GT(flux, 0);
  EXPECT_NEAR(reported, flux, 1e-9 * flux);
}

// A photometric luminaire over a black floor (no ceiling: an open model, one room): counted in
// the room with the input watts its file states (the last number of the line after TILT=NONE,
// read here), and the lighting power density is those watts over the floor's 400 m².
TEST(RoomReportLuminaires, PhotometricLuminaireGivesWattsAndPowerDensity) {
  ScratchDir dir("room-report-lpd");
  const std::string scenes = std::string(BEAMRAD_SOURCE_DIR) + "/scenes/luminaires/";
  const auto r = RunCapturingStderr(
      std::string("\"") + BEAMRAD_BINARY + "\" solve \"" + scenes + "black_floor.obj\" -q " +
          "--mesh-size 2 --luminaire '" + scenes + "examp1.ies at 0 0 2.5' --report \"" +
          dir.File("r.html") + "\" --stats \"" + dir.File("s.json") + "\"",
      dir.File("err.txt"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  double watts = 0;
  {
    std::ifstream ies(scenes + "examp1.ies");
    std::string line;
    while (std::getline(ies, line) && line.rfind("TILT=", 0) != 0) {
    }
    std::getline(ies, line);  // lamps, lumens, multiplier, angles, …
    std::getline(ies, line);  // ballast factor, future use, input watts
    std::stringstream(line) >> watts >> watts >> watts;
  }
  ASSERT_GT(watts, 0);
  const nlohmann::json report = nlohmann::json::parse(Slurp(dir.File("r.json")));
  ASSERT_EQ(report["rooms"].size(), 1u);
  const nlohmann::json& room = report["rooms"][0];
  EXPECT_NEAR(room["area_m2"].get<double>(), 400, 1e-9);
  ASSERT_EQ(room["luminaires"].size(), 1u);
  EXPECT_EQ(room["luminaires"][0]["kind"], "photometric");
  EXPECT_EQ(room["luminaires"][0]["name"], "examp1.ies");
  EXPECT_NEAR(room["watts_w"].get<double>(), watts, 1e-12);
  EXPECT_NEAR(room["lpd_w_m2"].get<double>(), watts / 400, 1e-12);
  EXPECT_GT(room["lumens_lm"].get<double>(), 0);
}

bool HaveChromium() {
  return fs::exists("/usr/bin/chromium");
}

std::string Chromium(const ScratchDir& dir, const std::string& args) {
  return "/usr/bin/chromium --headless --no-sandbox --disable-gpu --disable-quic --no-first-run "
         "--disable-background-networking --disable-component-update --disable-sync "
         "--user-data-dir=\"" +
         dir.File("chromium-profile") + "\" " + args;
}

// The page in a real browser: the DOM Chromium builds has the table (a row per room) and a plan
// image per room, and its screenshot shows the plans' false colours and the table's text.
TEST_F(RoomReport, OpensInHeadlessChromiumWithTableAndPlans) {
  if (!HaveChromium()) {
    if (std::getenv("BEAMRAD_REQUIRE_CHROMIUM"))
      FAIL() << "/usr/bin/chromium missing (scripts/install-deps.sh installs it)";
    GTEST_SKIP() << "no /usr/bin/chromium";
  }
  const std::string url = "file://" + fs::absolute(dir_->File("out/report.html")).string();
  const std::string dom_path = dir_->File("dom.html");
  ASSERT_EQ(std::system((Chromium(*dir_, "--dump-dom \"" + url + "\"") + " >\"" + dom_path +
                         "\" 2>/dev/null")
                            .c_str()),
            0);
  const std::string dom = Slurp(dom_path);
  ASSERT_NE(dom.find("<table id=\"rooms\">"), std::string::npos) << dom.substr(0, 500);
  const std::string table = dom.substr(dom.find("<table id=\"rooms\">"));
  const std::string rows = table.substr(0, table.find("</table>"));
  size_t tr = 0;
  for (size_t at = rows.find("<tr>"); at != std::string::npos; at = rows.find("<tr>", at + 1)) ++tr;
  EXPECT_EQ(tr, report_.json["rooms"].size() + 1);
  size_t plans = 0;
  for (size_t at = dom.find("class=\"plan\""); at != std::string::npos;
       at = dom.find("class=\"plan\"", at + 1))
    ++plans;
  EXPECT_EQ(plans, report_.json["rooms"].size());

  const std::string shot = dir_->File("shot.png");
  ASSERT_EQ(std::system((Chromium(*dir_, "--window-size=1000,2600 --screenshot=\"" + shot +
                                             "\" \"" + url + "\"") +
                         " >/dev/null 2>&1")
                            .c_str()),
            0);
  const beamrad::testing::Png png = beamrad::testing::ReadPng(shot);
  ASSERT_EQ(png.width, 1000);
  // Plans: pixels of the false-colour map (away from white, grey and black) in the lower part.
  // Table: dark text pixels in the top part.
  size_t colour = 0, dark_top = 0;
  for (int y = 0; y < png.height; ++y)
    for (int x = 0; x < png.width; ++x) {
      const auto p = png.At(x, y);
      const int hi = std::max({p[0], p[1], p[2]}), lo = std::min({p[0], p[1], p[2]});
      if (hi - lo > 100 && y > 400) ++colour;
      if (hi < 80 && y < 400) ++dark_top;
    }
  EXPECT_GT(colour, 20000u) << "no false-colour plan on screen";
  EXPECT_GT(dark_top, 2000u) << "no table text on screen";
}

// The plan's legend labels are drawn whole: the top label's ink is as wide as its glyphs
// (a too small glyph buffer used to cut the last glyph: "30(" for 300).
TEST(FalsecolorPlan, LegendLabelsAreWholeAndScaleBarIsDrawn) {
  beamrad::PlanDrawing d;
  d.fill.push_back(
      {{beamrad::Vec2(0, 0), beamrad::Vec2(4, 0), beamrad::Vec2(0, 3)}, {0, 500, 250}});
  d.title = "t";
  beamrad::FalsecolorScale scale;
  const beamrad::ImageRGB image = beamrad::RenderFalsecolorPlan(d, &scale);
  ASSERT_EQ(scale.max, 500);
  // Ink right of the colour bar's ticks (x ≥ 688) on the top label's rows (y = 70 ± 8).
  int x_lo = 1 << 30, x_hi = -1;
  for (int y = 62; y < 80; ++y)
    for (int x = 688; x < image.width; ++x)
      if (image.At(x, y).r < 0.05) x_lo = std::min(x_lo, x), x_hi = std::max(x_hi, x);
  ASSERT_GE(x_hi, 0);
  // stb_easy_font's advance of "500" at 2× includes one glyph gap (2 units) after the last
  // glyph: the ink spans the advance less that gap, to a pixel.
  char text[] = "500";
  const int advance = 2 * stb_easy_font_width(text);
  EXPECT_GE(x_hi - x_lo + 1, advance - 2 * 2 - 1) << "label cut: ink " << x_lo << "–" << x_hi;
  EXPECT_LT(x_hi, image.width - 2);
}

}  // namespace
