// radiosity/measure/en12464.h — lighting requirements for the room report (EN 12464-1).
//
// The table ships with beamrad: a selection of common indoor tasks of EN 12464-1:2011
// ("Light and lighting — Lighting of work places — Part 1: Indoor work places", Table 5),
// each with the maintained illuminance Ēm (lx) required on the task area and the minimum
// uniformity U0 = E_min / Ē. The 2021 edition raised some of them (and adds "modified"
// values for demanding conditions): check the edition your project must meet and give your
// own target with --target EM[,U0] when it differs. `beamrad solve --list-tasks` prints it.
//
// A room passes when its work-plane Ē ≥ Ēm and U0 ≥ the required U0.
#pragma once

#include <string>
#include <vector>

namespace beamrad {

struct LightingTask {
  std::string id;           ///< "office-writing"
  std::string description;  ///< "Offices: writing, typing, reading, data processing"
  double em_lux = 0;        ///< maintained illuminance Ēm required, lx
  double u0 = 0;            ///< minimum uniformity U0
  std::string reference;    ///< where the values come from
};

/// The shipped table, in the order --list-tasks prints it.
const std::vector<LightingTask>& En12464Tasks();

/// The task of `task_id` (UsageError listing the ids when unknown), or, when `target` is
/// given ("EM" or "EM,U0", lx), a user's target (task_id, if also given, names it).
LightingTask SelectLightingTask(const std::string& task_id, const std::string& target);

/// The table as text, one task a line: "id  Em lx  U0  description".
std::string LightingTaskTable();

}  // namespace beamrad
