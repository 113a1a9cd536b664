#include "relume/light.h"

#include <algorithm>
#include <set>

#include "relume/error.h"
#include "relume/json_io.h"

namespace relume {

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
    if (json.contains("shape") && json["shape"] != "rectangle") {
      Fail("{}: only rectangular area lights are supported", where);
    }
    light.center = RequireVec3(json, "center", where);
    light.normal = RequireVec3(json, "normal", where);
    light.u_axis = RequireVec3(json, "u_axis", where);
    const Json& size = RequireField(json, "size_m", where);
    if (!size.is_array() || size.size() != 2 || !size[0].is_number() || !size[1].is_number()) {
      Fail("{}: size_m must be [along u, along normal x u]", where);
    }
    light.size = {size[0].get<double>(), size[1].get<double>()};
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
