// Light descriptions shared by relight, evaluate and report. Intensities are in the datasets'
// linear pixel units: a Lambertian surface of albedo rho at r metres, lit at angle theta by a
// point light of intensity I, reads rho I cos(theta) / (pi r^2).
#pragma once

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "relume/envmap.h"

namespace relume {

enum class LightType { kFlash, kPoint, kArea, kEnvironment };
enum class AreaShape { kRectangle, kDisk };

struct Light {
  std::string name;
  LightType type = LightType::kPoint;
  // point
  glm::dvec3 position{0.0};
  double intensity = 0.0;
  // area (one-sided rectangle or disk, uniform radiance, emitting along `normal`)
  AreaShape shape = AreaShape::kRectangle;
  glm::dvec3 center{0.0}, normal{0.0, 0.0, -1.0}, u_axis{1.0, 0.0, 0.0};
  glm::dvec2 size{0.0};  // rectangle: along u_axis and normal x u_axis; disk: the diameter twice
  double radiance = 0.0;
  // environment
  std::filesystem::path file;
  double strength = 1.0;
  std::shared_ptr<const EnvironmentMap> environment;

  // Area lights: the emitting area (m²); a uniformly distributed point on it from a point of
  // the unit square (stratification is kept: the disk uses Shirley's concentric map); and
  // where the ray x + t l meets the emitter's plane from its front, with `edge` the position
  // in half-sizes (rectangle: the larger of |u|, |w|; disk: the radius), <= 1 on the light.
  double Area() const;
  glm::vec3 AreaPoint(glm::vec2 unit) const;
  bool HitArea(const glm::vec3& x, const glm::vec3& l, float* distance, float* edge) const;
};

const char* LightTypeName(LightType type);

// Several lights rendered together as one image (light transport is linear: the image is
// the sum of each member's rendering times its scale).
struct LightRig {
  struct Member {
    size_t light = 0;  // index into LightSetup::lights
    double scale = 1.0;
  };
  std::string name;
  std::vector<Member> members;
};

struct LightSetup {
  std::vector<Light> lights;
  std::vector<LightRig> rigs;
};

// Reads a light file: either the datasets' form {"name": {"type": ...}, ...} or relume's
// {"lights": [{"name": ..., "type": ...}, ...], "rigs": [{"name": ..., "lights": ["key",
// {"light": "studio", "scale": 0.5}]}]}. Environment files are resolved relative to the JSON
// file and loaded (validated). Names are unique. Errors name the file and the light or rig.
LightSetup ReadLightSetup(const std::filesystem::path& path);
// The lights of a file alone (its rigs are validated and left out).
std::vector<Light> ReadLights(const std::filesystem::path& path);

}  // namespace relume
