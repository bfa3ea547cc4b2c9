// radiosity/measure/room_report_html.cpp — the report's static HTML page (room_report.h).
#include <cstdio>
#include <string>

#include "measure/room_report.h"
#include "util/version.h"

namespace beamrad {
namespace {

std::string Escape(const std::string& text) {
  std::string out;
  for (char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

std::string Base64(const std::string& bytes) {
  static const char* kDigits = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  for (size_t i = 0; i < bytes.size(); i += 3) {
    uint32_t n = uint32_t(uint8_t(bytes[i])) << 16;
    if (i + 1 < bytes.size()) n |= uint32_t(uint8_t(bytes[i + 1])) << 8;
    if (i + 2 < bytes.size()) n |= uint32_t(uint8_t(bytes[i + 2]));
    out += kDigits[(n >> 18) & 63];
    out += kDigits[(n >> 12) & 63];
    out += i + 1 < bytes.size() ? kDigits[(n >> 6) & 63] : '=';
    out += i + 2 < bytes.size() ? kDigits[n & 63] : '=';
  }
  return out;
}

std::string PngDataUri(const ImageRGB& image, double exposure) {
  return "data:image/png;base64," + Base64(EncodePng(image, exposure));
}

// A number cell: the JSON value printed with `format`, tagged with its key and room.
std::string NumberCell(const nlohmann::json& room, const std::string& key, const char* format) {
  const nlohmann::json& v = room.contains(key) ? room[key] : nlohmann::json();
  std::string text = "&ndash;";
  if (v.is_number()) {
    char buffer[64];
    std::snprintf(buffer, sizeof buffer, format, v.get<double>());
    text = buffer;
  }
  return "<td class=\"num\" data-room=\"" + std::to_string(room["id"].get<int>()) +
         "\" data-key=\"" + key + "\">" + text + "</td>";
}

const char* kStyle = R"(
body { font-family: sans-serif; margin: 2em; color: #222; }
table { border-collapse: collapse; margin: 1em 0; }
th, td { border: 1px solid #aaa; padding: 0.3em 0.6em; }
th { background: #eee; }
td.num { text-align: right; font-variant-numeric: tabular-nums; }
.pass { color: #060; font-weight: bold; }
.fail { color: #a00; font-weight: bold; }
.room { margin-top: 2em; page-break-inside: avoid; }
img { border: 1px solid #ccc; max-width: 100%; }
.small { font-size: 0.9em; color: #555; }
)";

std::string RoomTable(const nlohmann::json& report) {
  const nlohmann::json& target = report["target"];
  char target_text[128];
  std::snprintf(target_text, sizeof target_text, "%.0f lx, U0 %.2f",
                target["E_m_lux"].get<double>(), target["U0"].get<double>());
  std::string out =
      "<table id=\"rooms\">\n<tr><th>Room</th><th>Name</th><th>Area (m&sup2;)</th>"
      "<th>Points</th><th>E<sub>avg</sub> (lx)</th><th>E<sub>min</sub> (lx)</th>"
      "<th>E<sub>max</sub> (lx)</th><th>U<sub>0</sub></th><th>Luminaires</th>"
      "<th>Flux (lm)</th><th>LPD (W/m&sup2;)</th><th>Target</th><th>Result</th></tr>\n";
  for (const nlohmann::json& room : report["rooms"]) {
    const bool passes = room["passes"].get<bool>();
    out += "<tr><td class=\"num\" data-room=\"" + std::to_string(room["id"].get<int>()) +
           "\" data-key=\"id\">" + std::to_string(room["id"].get<int>()) + "</td><td>" +
           Escape(room["name"].get<std::string>()) + "</td>" + NumberCell(room, "area_m2", "%.1f") +
           NumberCell(room, "points", "%.0f") + NumberCell(room, "E_avg_lux", "%.0f") +
           NumberCell(room, "E_min_lux", "%.0f") + NumberCell(room, "E_max_lux", "%.0f") +
           NumberCell(room, "U0", "%.2f") + NumberCell(room, "luminaire_count", "%.0f") +
           NumberCell(room, "lumens_lm", "%.0f") + NumberCell(room, "lpd_w_m2", "%.2f") + "<td>" +
           target_text + "</td><td class=\"" + (passes ? "pass\">PASS" : "fail\">FAIL") +
           "</td></tr>\n";
  }
  return out + "</table>\n";
}

std::string LuminaireList(const nlohmann::json& room) {
  if (room["luminaires"].empty()) return "<p class=\"small\">No luminaire over this room.</p>\n";
  std::string out = "<ul class=\"small\">\n";
  for (const nlohmann::json& l : room["luminaires"]) {
    char text[256];
    std::snprintf(text, sizeof text, "%d &times; %s (%s), %.0f lm", l["count"].get<int>(),
                  Escape(l["name"].get<std::string>()).c_str(),
                  l["kind"].get<std::string>().c_str(), l["lumens_lm"].get<double>());
    out += std::string("<li>") + text;
    if (l["watts_w"].is_number()) {
      std::snprintf(text, sizeof text, ", %.1f W", l["watts_w"].get<double>());
      out += text;
    }
    out += "</li>\n";
  }
  return out + "</ul>\n";
}

}  // namespace

std::string RoomReportHtml(const nlohmann::json& report, const RoomReportInputs& inputs) {
  const nlohmann::json& target = report["target"];
  const nlohmann::json& workplane = report["workplane"];
  char line[512];
  std::string page =
      "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
      "<title>beamrad lighting report: " +
      Escape(report["scene"].get<std::string>()) + "</title>\n<style>" + kStyle +
      "</style>\n</head>\n<body>\n<h1>Lighting report</h1>\n";
  std::snprintf(line, sizeof line,
                "<p>Scene <code>%s</code>, computed by beamrad %s. Work plane %.2f m above each "
                "room's floor, %.2f m border band along the walls left out (EN 12464-1). "
                "Target: %s &mdash; %s: E<sub>m</sub> &ge; %.0f lx, U<sub>0</sub> &ge; %.2f "
                "(%s).</p>\n",
                Escape(report["scene"].get<std::string>()).c_str(), Version(),
                workplane["height_m"].get<double>(), workplane["border_m"].get<double>(),
                Escape(target["task"].get<std::string>()).c_str(),
                Escape(target["description"].get<std::string>()).c_str(),
                target["E_m_lux"].get<double>(), target["U0"].get<double>(),
                Escape(target["reference"].get<std::string>()).c_str());
  page += line;
  std::snprintf(line, sizeof line, "<p id=\"summary\">%d of %zu rooms meet the target.</p>\n",
                report["rooms_passing"].get<int>(), report["rooms"].size());
  page += line;
  page += RoomTable(report);
  if (inputs.view) {
    page += "<h2>View</h2>\n<figure><img id=\"view\" alt=\"rendered view\" src=\"" +
            PngDataUri(*inputs.view, inputs.view_exposure) + "\"><figcaption class=\"small\">" +
            Escape(inputs.view_caption) + "</figcaption></figure>\n";
  }
  for (size_t g = 0; g < inputs.grids->size(); ++g) {
    const WorkplaneGrid& grid = (*inputs.grids)[g];
    if (grid.room < 0) continue;
    const nlohmann::json& room = report["rooms"][size_t(grid.room)];
    const int id = room["id"].get<int>();
    page += "<div class=\"room\" id=\"room-" + std::to_string(id) + "\">\n<h2>Room " +
            std::to_string(id) + ": " + Escape(room["name"].get<std::string>()) + "</h2>\n";
    std::snprintf(line, sizeof line,
                  "<p class=\"small\">%d &times; %d grid, spacing %.2f &times; %.2f m, %zu "
                  "points (%zu inside furniture left out).</p>\n",
                  grid.nu, grid.nv, grid.spacing_u, grid.spacing_v, grid.points.size(),
                  grid.dropped_in_furniture);
    page += line;
    page += LuminaireList(room);
    page += "<img class=\"plan\" alt=\"false-colour plan of room " + std::to_string(id) +
            "\" src=\"" + PngDataUri(RenderFalsecolorPlan(RoomPlanDrawing(inputs, g)), 1.0) +
            "\">\n</div>\n";
  }
  page +=
      "<p class=\"small\">Illuminance in lux (lm/m&sup2;), flux in lumens, power in watts. "
      "Isolux lines at every legend step. The same numbers are in the report's .json and "
      ".csv.</p>\n</body>\n</html>\n";
  return page;
}

}  // namespace beamrad
