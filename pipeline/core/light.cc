#include "relume/light.h"

#include <algorithm>
#include <cmath>
#include <set>

#include "relume/brdf.h"

#include "relume/error.h"
#include "relume/json_io.h"

namespace relume {

double Light::Area() const {
  return shape == AreaShape::kDisk ? kPi * 0.25 * size.x * size.x : size.x * size.y;
}

glm::vec3 Light::AreaPoint(glm::vec2 unit) const {
  const glm::vec3 u(u_axis), w = glm::cross(glm::vec3(normal), glm::vec3(u_axis));
  glm::vec2 p = unit - 0.5f;  // in [-1/2, 1/2]^2, in sizes
  if (shape == AreaShape::kDisk) {
    // Shirley–Chiu concentric map of the square onto the disk of radius 1/2.
    const glm::vec2 a = 2.0f * p;
    if (a.x == 0 && a.y == 0) return glm::vec3(center);
    float r, phi;
    if (std::abs(a.x) > std::abs(a.y)) {
      r = a.x;
      phi = float(kPi) / 4 * (a.y / a.x);
    } else {
      r = a.y;
      phi = float(kPi) / 2 - float(kPi) / 4 * (a.x / a.y);
    }
    p = 0.5f * r * glm::vec2(std::cos(phi), std::sin(phi));
  }
  return glm::vec3(center) + p.x * float(size.x) * u + p.y * float(size.y) * w;
}

bool Light::HitArea(const glm::vec3& x, const glm::vec3& l, float* distance, float* edge) const {
  const glm::vec3 c(center), ln(normal), u(u_axis);
  const float denom = -glm::dot(l, ln);
  if (denom <= 1e-6f) return false;  // parallel, or from behind: one-sided
  const float t = glm::dot(x - c, ln) / denom;
  if (t <= 0) return false;
  const glm::vec3 p = x + t * l - c;
  const float eu = glm::dot(p, u) / (0.5f * float(size.x));
  const float ew = glm::dot(p, glm::cross(ln, u)) / (0.5f * float(size.y));
  *distance = t;
  *edge = shape == AreaShape::kDisk ? std::sqrt(eu * eu + ew * ew)
                                    : std::max(std::abs(eu), std::abs(ew));
  return true;
}

const char* LightTypeName(LightType type) {
  switch (type) {
    case LightType::kFlash:
      return "flash";
    case LightType::kPoint:
      return "point";
    case LightType::kArea:
      return "area";
    case LightType::kEnvironment:
      return "environment";
  }
  return "unknown";
}

namespace {

Light ParseLight(const std::string& name, const Json& json, const std::filesystem::path& file) {
  const std::string where = fmt::format("{} (light \"{}\")", file.string(), name);
  Light light;
  light.name = name;
  const std::string type = RequireString(json, "type", where);
  if (type == "flash") {
    light.type = LightType::kFlash;
  } else if (type == "point") {
    light.type = LightType::kPoint;
    light.position = RequireVec3(json, "position", where);
    light.intensity = RequireNumber(json, "intensity", where);
    if (light.intensity < 0) Fail("{}: intensity must not be negative", where);
  } else if (type == "area") {
    light.type = LightType::kArea;
    const std::string shape = json.contains("shape") ? RequireString(json, "shape", where) : "";
    if (shape != "" && shape != "rectangle" && shape != "disk") {
      Fail("{}: unknown area light shape \"{}\" (rectangle or disk)", where, shape);
    }
    light.shape = shape == "disk" ? AreaShape::kDisk : AreaShape::kRectangle;
    light.center = RequireVec3(json, "center", where);
    light.normal = RequireVec3(json, "normal", where);
    if (light.shape == AreaShape::kDisk) {
      // A disk needs no orientation in its plane: any axis across the normal will do.
      const double diameter = RequireNumber(json, "diameter_m", where);
      light.size = {diameter, diameter};
      light.u_axis = json.contains("u_axis") ? RequireVec3(json, "u_axis", where)
                     : std::abs(light.normal.x) < 0.9 * glm::length(light.normal)
                         ? glm::cross(light.normal, glm::dvec3(1, 0, 0))
                         : glm::cross(light.normal, glm::dvec3(0, 1, 0));
    } else {
      light.u_axis = RequireVec3(json, "u_axis", where);
      const Json& size = RequireField(json, "size_m", where);
      if (!size.is_array() || size.size() != 2 || !size[0].is_number() || !size[1].is_number()) {
        Fail("{}: size_m must be [along u, along normal x u]", where);
      }
      light.size = {size[0].get<double>(), size[1].get<double>()};
    }
    light.radiance = RequireNumber(json, "radiance", where);
    // u_axis along the normal would leave no tangent frame (NaN after normalising); 1e400
    // parses as an infinite size.
    const double normal_length = glm::length(light.normal);
    if (normal_length < 1e-9 || glm::length(light.u_axis) < 1e-9 ||
        glm::length(glm::cross(light.normal / normal_length, light.u_axis)) <
            1e-6 * glm::length(light.u_axis) ||
        !(light.size.x > 0 && light.size.x < 1e6) || !(light.size.y > 0 && light.size.y < 1e6) ||
        light.radiance < 0) {
      Fail("{}: degenerate area light", where);
    }
    light.normal = glm::normalize(light.normal);
    light.u_axis =
        glm::normalize(light.u_axis - light.normal * glm::dot(light.u_axis, light.normal));
  } else if (type == "environment") {
    light.type = LightType::kEnvironment;
    light.file = file.parent_path() / RequireString(json, "file", where);
    light.strength = json.contains("strength") ? RequireNumber(json, "strength", where) : 1.0;
    if (light.strength < 0) Fail("{}: strength must not be negative", where);
    light.environment = std::make_shared<const EnvironmentMap>(
        EnvironmentMap::Load(light.file, float(light.strength)));
  } else {
    Fail("{}: unknown light type \"{}\" (flash, point, area, environment)", where, type);
  }
  return light;
}

LightRig ParseRig(const Json& json, size_t index, const std::vector<Light>& lights,
                  const std::filesystem::path& file) {
  if (!json.is_object()) Fail("{}: rig {} must be an object", file.string(), index);
  LightRig rig;
  rig.name = RequireString(json, "name", fmt::format("{} (rig {})", file.string(), index));
  const std::string where = fmt::format("{} (rig \"{}\")", file.string(), rig.name);
  const Json& members = RequireField(json, "lights", where);
  if (!members.is_array() || members.empty()) {
    Fail("{}: \"lights\" must be a non-empty array of light names", where);
  }
  for (const Json& member : members) {
    std::string name;
    LightRig::Member m;
    if (member.is_string()) {
      name = member.get<std::string>();
    } else if (member.is_object()) {
      name = RequireString(member, "light", where);
      if (member.contains("scale")) m.scale = RequireNumber(member, "scale", where);
    } else {
      Fail("{}: a member must be a light name or {{\"light\": name, \"scale\": s}}", where);
    }
    if (!(m.scale >= 0 && m.scale < 1e12)) Fail("{}: scale of \"{}\" must be >= 0", where, name);
    const auto it = std::find_if(lights.begin(), lights.end(),
                                 [&](const Light& light) { return light.name == name; });
    if (it == lights.end()) Fail("{}: no light named \"{}\" in the file", where, name);
    m.light = size_t(it - lights.begin());
    rig.members.push_back(m);
  }
  return rig;
}

// Names become file names (<view>_<name>.exr): unique, and safe in a path.
void CheckName(const std::string& name, const std::string& what, const std::filesystem::path& file,
               std::set<std::string>* seen) {
  if (name.empty() || name.find_first_of("/\\") != std::string::npos || name == "." ||
      name == "..") {
    Fail("{}: {} name \"{}\" cannot be a file name", file.string(), what, name);
  }
  if (!seen->insert(name).second) {
    Fail("{}: the name \"{}\" is used twice (lights and rigs need unique names)", file.string(),
         name);
  }
}

}  // namespace

LightSetup ReadLightSetup(const std::filesystem::path& path) {
  const Json json = ReadJsonFile(path);
  LightSetup setup;
  std::vector<Light>& lights = setup.lights;
  if (json.is_object() && json.contains("lights")) {
    const Json& list = json["lights"];
    if (!list.is_array()) Fail("{}: \"lights\" must be an array", path.string());
    for (size_t i = 0; i < list.size(); ++i) {
      const std::string name =
          list[i].is_object() && list[i].contains("name") && list[i]["name"].is_string()
              ? list[i]["name"].get<std::string>()
              : fmt::format("light{}", i);
      lights.push_back(ParseLight(name, list[i], path));
    }
    if (json.contains("rigs")) {
      const Json& rigs = json["rigs"];
      if (!rigs.is_array()) Fail("{}: \"rigs\" must be an array", path.string());
      for (size_t i = 0; i < rigs.size(); ++i) {
        setup.rigs.push_back(ParseRig(rigs[i], i, lights, path));
      }
    }
  } else if (json.is_object()) {
    for (const auto& [name, value] : json.items()) lights.push_back(ParseLight(name, value, path));
  } else {
    Fail("{}: expected a JSON object of lights", path.string());
  }
  if (lights.empty()) Fail("{}: holds no lights", path.string());
  std::set<std::string> names;
  for (const Light& light : lights) CheckName(light.name, "light", path, &names);
  for (const LightRig& rig : setup.rigs) CheckName(rig.name, "rig", path, &names);
  return setup;
}

std::vector<Light> ReadLights(const std::filesystem::path& path) {
  return ReadLightSetup(path).lights;
}

}  // namespace relume
