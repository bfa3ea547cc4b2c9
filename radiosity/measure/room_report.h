// radiosity/measure/room_report.h — the per-room lighting report (`solve --report`).
//
// `beamrad solve MODEL --report out/report.html` finds the rooms (rooms.h), lays a work plane
// on each room's floor (0.8 m high, 0.5 m border band, EN 12464-1 grid spacing unless
// --workplane/--workplane-border say otherwise), solves, and writes three files with the same
// numbers:
//   report.json  the data (units in the keys: _lux, _lm, _w, _m2, _w_m2);
//   report.csv   one row per room: id,name,area_m2,points,E_avg_lux,E_min_lux,E_max_lux,U0,
//                luminaires,lumens_lm,watts_w,lpd_w_m2,target_E_m_lux,target_U0,passes
//                (an empty lpd_w_m2 when no file gives watts);
//   report.html  a static page, no network needed: the summary, the table of every room, and
//                per room the false-colour plan of its work plane (lux legend, isolux lines at
//                every legend step, walls, metre scale) and, when one was rendered, the view.
//                Images are embedded as data: URIs. Every number of the table is the JSON's,
//                printed with the digits the column states; each table cell carries the JSON
//                key it shows (data-key) and its room (data-room) so a test can check them.
//
// Per room (rooms.h for the rooms and their grids):
//   E_avg, E_min, E_max   arithmetic mean, minimum, maximum of the work-plane readings (lux,
//                         including the unshot estimate as every reading does, sensors.h);
//   U0                    E_min / E_avg;
//   error_estimate_lux_max the largest error estimate of its points (sensors.h);
//   luminaires            the photometric luminaires whose photometric centre lies over the
//                         room (xy in its cells, z from its floor up to 0.5 m above its ceiling)
//                         and the diffuse emitters whose centroid does, grouped by file or by
//                         material: count, lumens (photometric: the file's distribution
//                         integrated, × multipliers; diffuse: 179 lm/W × the luminous weights of
//                         π·Ke × area), watts (photometric: the files' input watts; a diffuse
//                         emitter has none);
//   lpd_w_m2              lighting power density Σ watts / floor area, when every luminaire of
//                         the room states its watts (else null);
//   passes                E_avg ≥ Ēm and U0 ≥ U0 required of the target (en12464.h).
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "io/image_io.h"
#include "measure/en12464.h"
#include "measure/rooms.h"
#include "measure/workplane.h"
#include "photometry/photometry.h"
#include "scene/scene.h"

namespace beamrad {

struct RoomReportInputs {
  const Scene* scene = nullptr;
  std::string scene_path;
  const RoomModel* rooms = nullptr;
  const std::vector<WorkplaneGrid>* grids = nullptr;         ///< measured (readings filled)
  const std::vector<PlacedLuminaire>* luminaires = nullptr;  ///< may be null
  LightingTask target;
  const ImageRGB* view = nullptr;  ///< a rendered view (may be null)
  double view_exposure = 1;
  std::string view_caption;
};

/// The report's data (rule above).
nlohmann::json RoomReportJson(const RoomReportInputs& inputs);

/// The CSV text of the JSON's rooms.
std::string RoomReportCsv(const nlohmann::json& report);

/// The HTML page: the JSON's numbers, the plans drawn from the inputs (room_report_html.cpp).
std::string RoomReportHtml(const nlohmann::json& report, const RoomReportInputs& inputs);

/// The false-colour plan of one room's work plane: fill, isolux lines, the walls of its level
/// within its bounds, its name and E_avg/E_min/U0 in the subtitle.
PlanDrawing RoomPlanDrawing(const RoomReportInputs& inputs, size_t grid);

/// The plan of every grid together with room names and E_avg at the rooms' centres and the
/// walls of every level: `solve --falsecolor` when there are rooms.
PlanDrawing RoomsPlanDrawing(const RoomModel& rooms, const std::vector<WorkplaneGrid>& grids,
                             const std::string& title);

/// Writes report.html, and beside it (same stem) .json and .csv, each atomically.
/// The path must end in .html. Returns the three paths.
std::vector<std::string> WriteRoomReport(const std::string& html_path,
                                         const RoomReportInputs& inputs,
                                         nlohmann::json* report_out = nullptr);

}  // namespace beamrad
