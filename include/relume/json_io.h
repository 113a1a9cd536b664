// JSON reading with errors that name the file and the offending field.
#pragma once

#include <filesystem>
#include <string>

#include <glm/glm.hpp>
#include <nlohmann/json.hpp>

namespace relume {

using Json = nlohmann::json;

Json ReadJsonFile(const std::filesystem::path& path);
void WriteJsonFileAtomic(const std::filesystem::path& path, const Json& json);

// Field accessors: `where` names the file (and object) for the error message.
const Json& RequireField(const Json& object, const std::string& key, const std::string& where);
double RequireNumber(const Json& object, const std::string& key, const std::string& where);
std::string RequireString(const Json& object, const std::string& key, const std::string& where);
glm::dvec3 RequireVec3(const Json& object, const std::string& key, const std::string& where);
// Row-major 3x3 ([[r00,r01,r02],...]) into a GLM (column-major) matrix.
glm::dmat3 RequireMat3(const Json& object, const std::string& key, const std::string& where);
Json Mat3ToJson(const glm::dmat3& m);
Json Vec3ToJson(const glm::dvec3& v);

}  // namespace relume
