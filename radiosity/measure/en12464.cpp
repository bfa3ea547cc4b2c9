// radiosity/measure/en12464.cpp — the shipped EN 12464-1 table (en12464.h).
#include "measure/en12464.h"

#include <cstdio>

#include "util/error.h"
#include "util/parse.h"

namespace beamrad {

const std::vector<LightingTask>& En12464Tasks() {
  static const std::string kRef = "EN 12464-1:2011, Table 5";
  static const std::vector<LightingTask> kTasks = {
      {"office-filing", "Offices: filing, copying", 300, 0.40, kRef + ".26"},
      {"office-writing", "Offices: writing, typing, reading, data processing", 500, 0.60,
       kRef + ".26"},
      {"office-drawing", "Offices: technical drawing", 750, 0.70, kRef + ".26"},
      {"office-cad", "Offices: CAD work stations", 500, 0.60, kRef + ".26"},
      {"office-meeting", "Offices: conference and meeting rooms", 500, 0.60, kRef + ".26"},
      {"office-reception", "Offices: reception desk", 300, 0.60, kRef + ".26"},
      {"office-archives", "Offices: archives", 200, 0.40, kRef + ".26"},
      {"corridor", "Traffic zones: corridors and circulation areas", 100, 0.40, kRef + ".1"},
      {"stairs", "Traffic zones: stairs, escalators, travelators", 150, 0.40, kRef + ".1"},
      {"canteen", "Rest rooms: canteens, pantries", 200, 0.40, kRef + ".2"},
      {"rest-room", "Rest rooms: rest rooms", 100, 0.40, kRef + ".2"},
      {"toilets", "Rest rooms: cloakrooms, washrooms, bathrooms, toilets", 200, 0.40, kRef + ".2"},
      {"storage", "Storage rooms", 100, 0.40, kRef + ".4"},
      {"classroom", "Education: classrooms, tutorial rooms", 300, 0.60, kRef + ".36"},
      {"classroom-evening", "Education: classrooms for evening classes and adults' education", 500,
       0.60, kRef + ".36"},
      {"lecture-hall", "Education: lecture halls", 500, 0.60, kRef + ".36"},
      {"library-reading", "Education: libraries, reading areas", 500, 0.60, kRef + ".36"},
      {"sports-hall", "Education: sports halls, gymnasiums, swimming pools", 300, 0.60,
       kRef + ".36"},
  };
  return kTasks;
}

LightingTask SelectLightingTask(const std::string& task_id, const std::string& target) {
  if (!target.empty()) {
    LightingTask task;
    task.id = task_id.empty() ? "target" : task_id;
    task.description = "user's target";
    task.reference = "--target " + target;
    const size_t comma = target.find(',');
    double u0 = 0;
    if (!ParseDecimal(target.substr(0, comma), &task.em_lux) || !(task.em_lux > 0) ||
        (comma != std::string::npos &&
         (!ParseDecimal(target.substr(comma + 1), &u0) || !(u0 >= 0 && u0 <= 1))))
      throw UsageError("--target: expected EM[,U0] with EM > 0 lux and 0 ≤ U0 ≤ 1, got '" + target +
                       "'");
    task.u0 = u0;
    return task;
  }
  for (const LightingTask& task : En12464Tasks())
    if (task.id == task_id) return task;
  std::string ids;
  for (const LightingTask& task : En12464Tasks()) ids += (ids.empty() ? "" : ", ") + task.id;
  throw UsageError("--task '" + task_id + "' is not in the table; known tasks: " + ids +
                   " (or give --target EM[,U0])");
}

std::string LightingTaskTable() {
  std::string out = "task                Em (lx)  U0    description\n";
  char line[256];
  for (const LightingTask& t : En12464Tasks()) {
    std::snprintf(line, sizeof line, "%-19s %7.0f  %.2f  %s (%s)\n", t.id.c_str(), t.em_lux, t.u0,
                  t.description.c_str(), t.reference.c_str());
    out += line;
  }
  return out;
}

}  // namespace beamrad
