// Synthetic texel observations for the fit's tests, generated with the exact model the fit
// assumes: I = E (n.l)/r^2 [rho/pi + F0 D G / (4 (n.l)(n.v))], D = GGX, G = Smith G1(l) G1(v).
#pragma once

#include <cmath>
#include <vector>

#include <glm/glm.hpp>

#include "relume/brdf.h"
#include "relume/fitting.h"

namespace relume::testing_fit {

inline constexpr double kFlash = 1.5915494309189535;  // the datasets' calibrated intensity

struct Synthetic {
  glm::vec3 x{0.0f};
  glm::vec3 n{0.0f, 0.0f, 1.0f};
  std::vector<PhotoGeometry> photos;
  std::vector<Observation> obs;
};

inline glm::vec3 ModelRadiance(const glm::vec3& x, const glm::vec3& n, const PhotoGeometry& photo,
                               const Material& m) {
  const glm::vec3 to_flash = photo.flash - x;
  const float r2 = glm::dot(to_flash, to_flash);
  const glm::vec3 l = to_flash / std::sqrt(r2);
  const glm::vec3 v = glm::normalize(photo.center - x);
  const glm::vec3 h = glm::normalize(l + v);
  const float nl = glm::dot(n, l), nv = glm::dot(n, v), nh = glm::dot(n, h);
  const float lobe =
      GgxD(nh, m.alpha) * GgxSmithG1(nl, m.alpha) * GgxSmithG1(nv, m.alpha) / (4.0f * nl * nv);
  return float(kFlash) * nl / r2 * (m.diffuse_albedo / float(kPi) + m.specular_f0 * lobe);
}

// Photos on a tilted spiral around the normal (0.5 .. 0.8 m away, `min_degrees` to
// `max_degrees` off), with the flash 6 cm "above" each lens, as a photographer walking around
// the object would take.
inline Synthetic MakeTexel(const Material& m, int count, glm::vec3 normal = {0, 0, 1},
                           float min_degrees = 0.0f, float max_degrees = 70.0f) {
  Synthetic s;
  s.x = glm::vec3(0.01f, -0.02f, 0.03f);
  s.n = glm::normalize(normal);
  glm::vec3 t, b;
  OrthonormalBasis(s.n, &t, &b);
  for (int i = 0; i < count; ++i) {
    const float theta =
        glm::radians(min_degrees + (max_degrees - min_degrees) * (float(i) + 0.5f) / float(count));
    const float phi = 2.39996323f * float(i);  // golden angle
    const float dist = 0.5f + 0.3f * float((i * 7) % count) / float(count);
    const glm::vec3 dir =
        std::sin(theta) * (std::cos(phi) * t + std::sin(phi) * b) + std::cos(theta) * s.n;
    PhotoGeometry photo;
    photo.center = s.x + dist * dir;
    // "Up" in the camera frame: perpendicular to the view direction.
    glm::vec3 up = glm::cross(dir, glm::cross(glm::vec3(0.3f, 0.4f, 0.866f), dir));
    if (glm::length(up) < 1e-3f) up = t;
    photo.flash = photo.center + 0.06f * glm::normalize(up);
    s.photos.push_back(photo);
    s.obs.push_back({uint32_t(i), ModelRadiance(s.x, s.n, photo, m)});
  }
  return s;
}

}  // namespace relume::testing_fit
