#include "relume/json_io.h"

#include "relume/error.h"
#include "relume/files.h"

namespace relume {

Json ReadJsonFile(const std::filesystem::path& path) {
  const std::string text = ReadTextFile(path);
  try {
    return Json::parse(text);
  } catch (const Json::exception& e) {
    Fail("{}: not valid JSON: {}", path.string(), e.what());
  }
}

void WriteJsonFileAtomic(const std::filesystem::path& path, const Json& json) {
  WriteTextFileAtomic(path, json.dump(1) + "\n");
}

const Json& RequireField(const Json& object, const std::string& key, const std::string& where) {
  if (!object.is_object()) Fail("{}: expected an object", where);
  const auto it = object.find(key);
  if (it == object.end()) Fail("{}: missing field \"{}\"", where, key);
  return *it;
}

double RequireNumber(const Json& object, const std::string& key, const std::string& where) {
  const Json& value = RequireField(object, key, where);
  if (!value.is_number()) Fail("{}: field \"{}\" must be a number", where, key);
  const double number = value.get<double>();
  if (!std::isfinite(number)) Fail("{}: field \"{}\" is not finite", where, key);
  return number;
}

std::string RequireString(const Json& object, const std::string& key, const std::string& where) {
  const Json& value = RequireField(object, key, where);
  if (!value.is_string()) Fail("{}: field \"{}\" must be a string", where, key);
  return value.get<std::string>();
}

namespace {
double FiniteNumber(const Json& value, const std::string& key, const std::string& where) {
  if (!value.is_number()) Fail("{}: field \"{}\" must hold numbers", where, key);
  const double number = value.get<double>();
  if (!std::isfinite(number)) Fail("{}: field \"{}\" holds a non-finite number", where, key);
  return number;
}
}  // namespace

glm::dvec3 RequireVec3(const Json& object, const std::string& key, const std::string& where) {
  const Json& value = RequireField(object, key, where);
  if (!value.is_array() || value.size() != 3) {
    Fail("{}: field \"{}\" must be an array of 3 numbers", where, key);
  }
  return {FiniteNumber(value[0], key, where), FiniteNumber(value[1], key, where),
          FiniteNumber(value[2], key, where)};
}

glm::dmat3 RequireMat3(const Json& object, const std::string& key, const std::string& where) {
  const Json& value = RequireField(object, key, where);
  if (!value.is_array() || value.size() != 3) {
    Fail("{}: field \"{}\" must be a 3x3 array", where, key);
  }
  glm::dmat3 m(0.0);
  for (int row = 0; row < 3; ++row) {
    if (!value[row].is_array() || value[row].size() != 3) {
      Fail("{}: field \"{}\" must be a 3x3 array", where, key);
    }
    for (int col = 0; col < 3; ++col) m[col][row] = FiniteNumber(value[row][col], key, where);
  }
  return m;
}

Json Mat3ToJson(const glm::dmat3& m) {
  Json rows = Json::array();
  for (int row = 0; row < 3; ++row) rows.push_back({m[0][row], m[1][row], m[2][row]});
  return rows;
}

Json Vec3ToJson(const glm::dvec3& v) { return Json::array({v.x, v.y, v.z}); }

}  // namespace relume
