#include "relume/barycentric.h"

#include <cmath>
#include <limits>

namespace relume {

bool Barycentric2D(glm::vec2 p, glm::vec2 a, glm::vec2 b, glm::vec2 c, glm::vec3* w) {
  const glm::vec2 v0 = b - a, v1 = c - a, v2 = p - a;
  const float den = v0.x * v1.y - v1.x * v0.y;
  if (std::abs(den) < 1e-12f) return false;
  const float u = (v2.x * v1.y - v1.x * v2.y) / den;
  const float v = (v0.x * v2.y - v2.x * v0.y) / den;
  *w = {1.0f - u - v, u, v};
  return true;
}

glm::vec3 ClosestBarycentric(glm::vec2 p, glm::vec2 a, glm::vec2 b, glm::vec2 c) {
  glm::vec3 w;
  if (Barycentric2D(p, a, b, c, &w) && w.x >= 0 && w.y >= 0 && w.z >= 0) return w;
  const glm::vec2 corners[3] = {a, b, c};
  float best = std::numeric_limits<float>::max();
  glm::vec3 best_w(1, 0, 0);
  for (int e = 0; e < 3; ++e) {
    const glm::vec2 s = corners[e], d = corners[(e + 1) % 3] - s;
    const float len2 = glm::dot(d, d);
    const float t = len2 > 0 ? glm::clamp(glm::dot(p - s, d) / len2, 0.0f, 1.0f) : 0.0f;
    const float dist = glm::length(p - (s + t * d));
    if (dist < best) {
      best = dist;
      best_w = glm::vec3(0.0f);
      best_w[e] = 1.0f - t;
      best_w[(e + 1) % 3] = t;
    }
  }
  return best_w;
}

}  // namespace relume
