// radiosity/generators/obj_text.cpp — the generators' output text: numbers
// printed locale-independently, the OBJ (shared vertices, `g` / `usemtl`
// blocks) and the MTL.
#include <charconv>

#include "generators/generator_internal.h"

namespace beamrad::generator_internal {

std::string FormatNumber(double x) {
  char buffer[64];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, x, std::chars_format::fixed, 6);
  std::string s(buffer, result.ptr);
  if (s.find('.') != std::string::npos) {
    while (s.back() == '0') s.pop_back();
    if (s.back() == '.') s.pop_back();
  }
  if (s == "-0") s = "0";
  return s;
}

void ObjBuilder::Face(const Polygon& polygon) {
  if (group_ != written_group_ || material_ != written_material_) {
    body_ += "\ng " + group_ + "\nusemtl " + material_ + "\n";
    written_group_ = group_;
    written_material_ = material_;
  }
  body_ += "f";
  for (const Vec3& p : polygon) {
    const std::string key = FormatNumber(p.x) + " " + FormatNumber(p.y) + " " + FormatNumber(p.z);
    auto [it, added] = index_.emplace(key, int(vertices_.size()) + 1);
    if (added) vertices_.push_back(key);
    body_ += " " + std::to_string(it->second);
  }
  body_ += "\n";
  ++faces_;
}

std::string ObjBuilder::Text(const std::vector<std::string>& header,
                             const std::string& mtl_name) const {
  std::string out;
  for (const std::string& line : header) out += "# " + line + "\n";
  out += "# " + std::to_string(vertices_.size()) + " vertices, " + std::to_string(faces_) +
         " faces.\n\nmtllib " + mtl_name + "\n\n";
  for (const std::string& v : vertices_) out += "v " + v + "\n";
  return out + body_;
}

std::string MtlText(const std::string& title, const std::vector<MaterialSpec>& materials) {
  std::string out = "# " + title +
                    "\n# Kd: diffuse reflectance (linear RGB). Ke: emitted radiance, "
                    "W sr^-1 m^-2 per channel.\n\n";
  for (const MaterialSpec& m : materials) {
    out += "newmtl " + m.name + "\n";
    out += "Kd " + FormatNumber(m.kd.r) + " " + FormatNumber(m.kd.g) + " " + FormatNumber(m.kd.b) +
           "\n";
    if (m.ke.r > 0 || m.ke.g > 0 || m.ke.b > 0)
      out += "Ke " + FormatNumber(m.ke.r) + " " + FormatNumber(m.ke.g) + " " +
             FormatNumber(m.ke.b) + "\n";
    out += "\n";
  }
  return out;
}

std::string CameraLine(const Vec3& eye, const Vec3& target) {
  std::string s = "camera: ";
  const double values[6] = {eye.x, eye.y, eye.z, target.x, target.y, target.z};
  for (int i = 0; i < 6; ++i) s += (i ? "," : "") + FormatNumber(values[i]);
  return s;
}

}  // namespace beamrad::generator_internal
