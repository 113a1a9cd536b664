#include "relume/barycentric.h"

#include <algorithm>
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

UvCoverage RasterizeUvTriangles(size_t face_count, int resolution,
                                const std::function<glm::vec2(size_t, int)>& uv_texel) {
  const size_t n = size_t(resolution) * size_t(resolution);
  UvCoverage cover;
  cover.face.assign(n, -1);
  cover.bary.assign(n, glm::vec3(0.0f));
  cover.inside.assign(n, 0);
  std::vector<float> gutter_distance(n, std::numeric_limits<float>::max());
  for (int pass = 0; pass < 2; ++pass) {
    const float grow = pass == 0 ? 0.0f : 1.5f;
    for (size_t f = 0; f < face_count; ++f) {
      const glm::vec2 a = uv_texel(f, 0), b = uv_texel(f, 1), c = uv_texel(f, 2);
      const glm::vec2 lo = glm::min(a, glm::min(b, c)) - grow;
      const glm::vec2 hi = glm::max(a, glm::max(b, c)) + grow;
      const int x0 = std::max(0, int(std::floor(lo.x))), y0 = std::max(0, int(std::floor(lo.y)));
      const int x1 = std::min(resolution - 1, int(std::ceil(hi.x)));
      const int y1 = std::min(resolution - 1, int(std::ceil(hi.y)));
      for (int y = y0; y <= y1; ++y) {
        for (int x = x0; x <= x1; ++x) {
          const size_t t = size_t(y) * size_t(resolution) + size_t(x);
          const glm::vec2 p(float(x) + 0.5f, float(y) + 0.5f);
          if (pass == 0) {
            glm::vec3 w;
            if (cover.face[t] < 0 && Barycentric2D(p, a, b, c, &w) && w.x >= -1e-6f &&
                w.y >= -1e-6f && w.z >= -1e-6f) {
              cover.face[t] = int64_t(f);
              cover.bary[t] = w;
              cover.inside[t] = 1;
            }
          } else if (!cover.inside[t]) {
            const glm::vec3 w = ClosestBarycentric(p, a, b, c);
            const float d = glm::length(p - (w.x * a + w.y * b + w.z * c));
            if (d < 1.5f && d < gutter_distance[t]) {
              gutter_distance[t] = d;
              cover.face[t] = int64_t(f);
              cover.bary[t] = w;
            }
          }
        }
      }
    }
  }
  return cover;
}

}  // namespace relume
