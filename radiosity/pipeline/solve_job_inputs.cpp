// radiosity/pipeline/solve_job_inputs.cpp — sensors in the scene's frame; the checkpoint
// fingerprint of a job.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <memory>

#include "pipeline/solve_job_internal.h"
#include "util/version.h"
#include "visibility/visibility.h"

namespace beamrad {
namespace solve_job {
namespace {

// The shortest of %.15g / %.17g that reads back as d: "0.4", not "0.40000000000000002".
std::string Exact(double d) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.15g", d);
  if (std::strtod(buffer, nullptr) != d) std::snprintf(buffer, sizeof buffer, "%.17g", d);
  return buffer;
}

// Where a sensor sits against the surfaces (SensorsInSceneFrame).
struct Placement {
  enum Kind { kFine, kOnABack, kInsideASolid } kind = kFine;
  uint32_t surface = 0;  ///< the back met (the nearest one, inside a solid)
  int backs = 0, rays = 0;
};

// From the sensor's gather origin (sensors.cpp: ε along its normal): a surface within `contact`
// behind it (along −normal) that it meets from behind means its front looks out of that surface's
// back (a sensor on a wall with its normal into the wall; or the wall faces the other way). Then
// kRays directions over its front hemisphere, cosine-weighted like the reading (a fixed
// Fibonacci lattice): when 3/4 of them meet the back of a surface, most of what it would read
// is the inside of a closed solid (or the outside of a closed room). Only the front hemisphere:
// behind the sensor a solid's face lying on the floor (a box standing on it) is coplanar with
// the floor, and which of the two a ray meets there is a toss-up.
Placement CheckPlacement(const Scene& scene, const SurfaceIntersector& intersector,
                         const Sensor& sensor, double ray_epsilon, double contact) {
  constexpr int kRays = 64;
  Placement out;
  const Vec3 n = sensor.normal, origin = sensor.position + ray_epsilon * n;
  SurfaceIntersector::Hit hit;
  if (intersector.Intersect(origin, -n, contact, &hit) &&
      glm::dot(-n, scene.surfaces[hit.surface].normal) > 0) {
    out.kind = Placement::kOnABack;
    out.surface = hit.surface;
    return out;
  }
  const Vec3 u =
      glm::normalize(glm::cross(std::fabs(n.x) < 0.9 ? Vec3(1, 0, 0) : Vec3(0, 1, 0), n));
  const Vec3 v = glm::cross(n, u);
  double nearest = std::numeric_limits<double>::infinity();
  const double golden = M_PI * (3 - std::sqrt(5.0));
  for (int k = 0; k < kRays; ++k) {
    const double r = std::sqrt((k + 0.5) / kRays), z = std::sqrt(1 - r * r);  // cosine-weighted
    const Vec3 dir = r * std::cos(golden * k) * u + r * std::sin(golden * k) * v + z * n;
    ++out.rays;
    if (!intersector.Intersect(origin, dir, std::numeric_limits<double>::infinity(), &hit))
      continue;
    if (!(glm::dot(dir, scene.surfaces[hit.surface].normal) > 0)) continue;
    ++out.backs;
    if (hit.t < nearest) {
      nearest = hit.t;
      out.surface = hit.surface;
    }
  }
  if (4 * out.backs >= 3 * out.rays) out.kind = Placement::kInsideASolid;
  return out;
}

std::string SurfaceLabel(const Surface& s) {
  return "'" + (s.name.empty() ? std::string("unnamed") : s.name) + "' (" + s.source + ")";
}

}  // namespace

// --sensors go through --scale/--up like the geometry; a sensor outside the scene's box
// (a model-frame CSV with another scale, …) reads 0 lx: one warning names the first few. So do
// a warning for the sensors inside the box that touch a surface's back (CheckPlacement) and one
// for those inside a closed solid.
std::vector<Sensor> SensorsInSceneFrame(const std::vector<Sensor>& in, const LoadOptions& load,
                                        const Scene& scene, const std::string& path,
                                        std::vector<std::string>* warnings) {
  LoadOptions rotation = load;
  rotation.scale = 1;
  std::vector<Sensor> out = in;
  for (Sensor& s : out) {
    s.position = ToSceneFrame(load, s.position);
    s.normal = glm::normalize(ToSceneFrame(rotation, s.normal));
  }
  const AABB box = scene.Bounds();
  if (box.Empty() || out.empty()) return out;
  const double slack = 1e-3 + 1e-6 * glm::length(box.hi - box.lo);
  // The CSV line of each data row (sensors.cpp skips blank and '#' lines and the header).
  std::vector<int> lines;
  {
    std::ifstream file(path);
    std::string line;
    int number = 0;
    bool header = false;
    while (std::getline(file, line)) {
      ++number;
      const size_t first = line.find_first_not_of(" \t\r");
      if (first == std::string::npos || line[first] == '#') continue;
      if (!header) {
        header = true;
        continue;
      }
      lines.push_back(number);
    }
  }
  const auto row = [&](size_t i) {
    const Vec3& p = out[i].position;
    char buffer[160];
    std::snprintf(buffer, sizeof buffer, "%s:%d (%.4g, %.4g, %.4g m)", path.c_str(),
                  i < lines.size() ? lines[i] : int(i) + 2, p.x, p.y, p.z);
    return std::string(buffer);
  };
  std::string where, on_backs, in_solids;
  size_t outside = 0, on_back = 0, in_solid = 0;
  std::unique_ptr<SurfaceIntersector> intersector;
  const double ray_epsilon = RayEpsilon(scene), contact = std::max(0.01, 50 * ray_epsilon);
  for (size_t i = 0; i < out.size(); ++i) {
    const Vec3& p = out[i].position;
    if (p.x >= box.lo.x - slack && p.y >= box.lo.y - slack && p.z >= box.lo.z - slack &&
        p.x <= box.hi.x + slack && p.y <= box.hi.y + slack && p.z <= box.hi.z + slack) {
      if (!intersector) intersector = MakeEmbreeIntersector(scene);
      const Placement placement = CheckPlacement(scene, *intersector, out[i], ray_epsilon, contact);
      const Surface& surface = scene.surfaces[placement.surface];
      if (placement.kind == Placement::kOnABack && ++on_back <= 3)
        on_backs +=
            (on_backs.empty() ? "" : ", ") + row(i) + " on the back of " + SurfaceLabel(surface);
      if (placement.kind == Placement::kInsideASolid && ++in_solid <= 3)
        in_solids += (in_solids.empty() ? "" : ", ") + row(i) + ": " +
                     std::to_string(placement.backs) + " of " + std::to_string(placement.rays) +
                     " rays over its hemisphere meet a back, the nearest of " +
                     SurfaceLabel(surface);
      continue;
    }
    if (++outside <= 3) where += (where.empty() ? "" : ", ") + row(i);
  }
  const std::string of = " of " + std::to_string(out.size()) + " sensors ";
  if (on_back > 0)
    warnings->push_back("beamrad: warning: " + std::to_string(on_back) + of +
                        "face away from a surface they touch, seeing out of its back, and will "
                        "read too little: " +
                        on_backs + (on_back > 3 ? ", …" : "") +
                        " (does the sensor's normal point into the surface, or does the surface "
                        "face the other way?)");
  if (in_solid > 0)
    warnings->push_back("beamrad: warning: " + std::to_string(in_solid) + of +
                        "face mostly the backs of surfaces: inside a closed solid (or outside "
                        "the rooms), they will read about 0 lx: " +
                        in_solids + (in_solid > 3 ? ", …" : ""));
  if (outside > 0) {
    char box_text[160];
    std::snprintf(box_text, sizeof box_text, "(%.4g, %.4g, %.4g) to (%.4g, %.4g, %.4g) m", box.lo.x,
                  box.lo.y, box.lo.z, box.hi.x, box.hi.y, box.hi.z);
    warnings->push_back("beamrad: warning: " + std::to_string(outside) + of +
                        "lie outside the scene's bounding box " + box_text +
                        " and will read about 0 lx: " + where + (outside > 3 ? ", …" : "") +
                        " (sensor points and normals go through --scale/--up like the scene)");
  }
  return out;
}

// Everything that determines the solver's result. The scene path and --cull
// are recorded for messages only: a moved file, or another culling mode
// (culling.h: never changes the answer), resumes to the same result.
Fingerprint SettingsFingerprint(const SolveJobOptions& o, const std::string& scene_path) {
  std::error_code error;
  const uintmax_t file_bytes = std::filesystem::file_size(scene_path, error);
  std::string emit;
  for (const EmitterRule& rule : o.load.emitters) emit += (emit.empty() ? "" : " ") + rule.text;
  const SourceSamplingOptions& sampling = o.solver.sampling;
  return {
      {"scene", scene_path, false},
      {"mesh_size_m", Exact(o.mesh.mesh_size)},
      {"patch_size_m", Exact(o.mesh.patch_size)},
      {"seed", std::to_string(o.solver.seed)},
      // The stopping rule decides when the solve stops, not what a shot does: a resumed
      // solve may loosen or tighten it (and, when it is already met, stops at once).
      {"converge", Exact(o.solver.converge), false},
      {"tolerance", Exact(ToleranceOf(o)), false},
      {"max_shots", std::to_string(o.solver.max_shots), false},
      {"kappa", Exact(sampling.kappa)},
      {"min_depth", std::to_string(sampling.min_depth)},
      {"max_depth", std::to_string(sampling.max_depth)},
      {"scale", Exact(o.load.scale)},
      {"up", o.load.up},
      {"emit", emit},
      // Which surfaces are two-sided (scene_io.h "Sides"): checked before the scene is loaded.
      {"sides", o.load.one_sided   ? "one-sided"
                : o.load.two_sided ? "two-sided"
                                   : "file"},
      {"visibility", o.visibility},
      {"scene_file_bytes", error ? "?" : std::to_string(file_bytes)},
      {"scene_file_hash", HashFileHex(scene_path)},
      {"cull", CullModeName(o.cull), false},
      {"version", Version(), false},
  };
}

Fingerprint MakeFingerprint(const SolveJobOptions& o, const LoadedScene& loaded, const Mesh& mesh) {
  Fingerprint fingerprint = SettingsFingerprint(o, loaded.path);
  std::string lum;  // every placed luminaire: where, how aimed, how bright
  for (const PlacedLuminaire& l : loaded.luminaires->Luminaires()) {
    lum += (lum.empty() ? "" : "; ") + l.photometry->file + " flux " + Exact(l.Flux()) + " at";
    for (const Vec3& v : {l.position, l.axes[0], l.axes[1], l.axes[2]})
      lum += " " + Exact(v.x) + "," + Exact(v.y) + "," + Exact(v.z);
  }
  for (FingerprintField field : Fingerprint{
           {"luminaires", lum},
           {"scene_hash", HashSceneHex(loaded.scene)},
           {"patches", std::to_string(mesh.patches.size())},
           {"elements", std::to_string(mesh.elements.size())},
           {"vertices", std::to_string(mesh.vertices.size())},
           {"mesh_hash", HashMeshHex(mesh)},
       })
    fingerprint.push_back(field);
  return fingerprint;
}

}  // namespace solve_job
}  // namespace beamrad
