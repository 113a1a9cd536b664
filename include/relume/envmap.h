// Equirectangular environment maps (the datasets' mapping: direction d, world Z up, maps to
// u = 0.5 - atan2(d_y, d_x) / 2pi and row-from-top = (0.5 - asin(d_z) / pi) * height), with a
// mip pyramid for the IBR mip-level rule, an irradiance map for diffuse shading, and
// luminance importance sampling for the fitted renderer.
#pragma once

#include <filesystem>
#include <vector>

#include <glm/glm.hpp>

#include "relume/image.h"

namespace relume {

class EnvironmentMap {
 public:
  // Loads an EXR (or any float image); refuses NaN, Inf, negative values beyond lossy
  // compression's ringing (tiny negatives are set to zero) and absurd sizes, naming the file.
  // `strength` multiplies the radiance.
  static EnvironmentMap Load(const std::filesystem::path& path, float strength = 1.0f);
  explicit EnvironmentMap(Image radiance);

  int Width() const { return levels_[0].width; }
  int Height() const { return levels_[0].height; }
  int LevelCount() const { return static_cast<int>(levels_.size()); }

  static glm::vec2 DirectionToUv(const glm::vec3& d);  // u in [0,1), v = row-from-top / height
  static glm::vec3 UvToDirection(const glm::vec2& uv);

  // Bilinear lookup at mip `level` (fractional levels blend two levels).
  glm::vec3 Lookup(const glm::vec3& direction, float level = 0.0f) const;
  // Cosine-weighted irradiance E(n) = integral of L(l) max(0, n.l) dl.
  glm::vec3 Irradiance(const glm::vec3& normal) const;

  // Importance sampling proportional to luminance x sin(theta); pdf per solid angle.
  glm::vec3 Sample(float u1, float u2, float* pdf) const;
  float Pdf(const glm::vec3& direction) const;

 private:
  void BuildPyramid();
  void BuildIrradiance();
  void BuildSampling();

  std::vector<Image> levels_;
  Image irradiance_;
  std::vector<float> marginal_cdf_;     // over rows, size H + 1
  std::vector<float> conditional_cdf_;  // per row, size H * (W + 1)
  float total_weight_ = 0.0f;
};

}  // namespace relume
