#include "relume/light.h"

#include "relume/error.h"
#include "relume/json_io.h"

namespace relume {

const char* LightTypeName(LightType type) {
  switch (type) {
    case LightType::kFlash: return "flash";
    case LightType::kPoint: return "point";
    case LightType::kArea: return "area";
    case LightType::kEnvironment: return "environment";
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
    light.u_axis = glm::normalize(light.u_axis - light.normal * glm::dot(light.u_axis, light.normal));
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

}  // namespace

std::vector<Light> ReadLights(const std::filesystem::path& path) {
  const Json json = ReadJsonFile(path);
  std::vector<Light> lights;
  if (json.is_object() && json.contains("lights")) {
    const Json& list = json["lights"];
    if (!list.is_array()) Fail("{}: \"lights\" must be an array", path.string());
    for (size_t i = 0; i < list.size(); ++i) {
      const std::string name = list[i].is_object() && list[i].contains("name") &&
                                       list[i]["name"].is_string()
                                   ? list[i]["name"].get<std::string>()
                                   : fmt::format("light{}", i);
      lights.push_back(ParseLight(name, list[i], path));
    }
  } else if (json.is_object()) {
    for (const auto& [name, value] : json.items()) lights.push_back(ParseLight(name, value, path));
  } else {
    Fail("{}: expected a JSON object of lights", path.string());
  }
  if (lights.empty()) Fail("{}: holds no lights", path.string());
  return lights;
}

}  // namespace relume
