// Lifting a reflection above the flat surface (see shading_normal.h).
#include "relume/shading_normal.h"

#include <algorithm>
#include <cmath>

namespace relume {

glm::vec3 ValidReflectionNormal(glm::vec3 ng, const glm::vec3& v, const glm::vec3& n) {
  if (glm::dot(ng, v) < 0.0f) ng = -ng;
  const float vz = glm::dot(v, ng);
  // A reflection may always be as shallow as the view itself.
  const float threshold = std::min(0.9f * vz, 0.01f);
  const glm::vec3 reflected = 2.0f * glm::dot(n, v) * n - v;
  if (glm::dot(ng, reflected) >= threshold) return n;

  // In the frame (x, ng) with n in its plane, the new normal is (sqrt(1 - z^2), z) with
  // 2 (sqrt(1 - z^2) v.x + z v.z) z - v.z = threshold: a quadratic in z^2 with two roots.
  const glm::vec3 tangential = n - glm::dot(n, ng) * ng;
  const float tangential_length = glm::length(tangential);
  if (!(tangential_length > 1e-7f)) return ng;
  const glm::vec3 x = tangential / tangential_length;
  const float vx = glm::dot(v, x);
  const float a = vx * vx + vz * vz;
  if (!(a > 0.0f)) return ng;
  const float b = std::sqrt(std::max(0.0f, vx * vx * (a - threshold * threshold)));
  const float c = vz * threshold + a;
  const float z2[2] = {0.5f * (c + b) / a, 0.5f * (c - b) / a};
  bool valid[2];
  glm::vec2 candidate[2];
  float height[2];  // ng . reflection for each root
  for (int i = 0; i < 2; ++i) {
    valid[i] = z2[i] > 1e-5f && z2[i] <= 1.0f + 1e-5f;
    candidate[i] =
        glm::vec2(std::sqrt(std::max(0.0f, 1.0f - z2[i])), std::sqrt(std::max(0.0f, z2[i])));
    height[i] = 2.0f * (candidate[i].x * vx + candidate[i].y * vz) * candidate[i].y - vz;
  }
  glm::vec2 chosen;
  if (valid[0] && valid[1]) {
    const bool above0 = height[0] >= 1e-5f, above1 = height[1] >= 1e-5f;
    // Both lift the reflection: the shallower one stays closer to n. Otherwise the one above.
    if (above0 && above1) {
      chosen = height[0] < height[1] ? candidate[0] : candidate[1];
    } else {
      chosen = height[0] > height[1] ? candidate[0] : candidate[1];
    }
  } else if (valid[0] || valid[1]) {
    chosen = valid[0] ? candidate[0] : candidate[1];
  } else {
    return ng;
  }
  return glm::normalize(chosen.x * x + chosen.y * ng);
}

}  // namespace relume
