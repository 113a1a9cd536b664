// The closed scene that the one-bounce tests share: a diffuse plane at z = 0 facing up and,
// beside it, a diffuse wall at x = wall_x (2 m along y, 1 m tall) facing -x, lit by a point
// light. Midpoint quadrature of the irradiance the wall reflects onto a point of the plane.
#pragma once

#include <algorithm>
#include <cmath>

#include <glm/glm.hpp>

#include "relume/brdf.h"

namespace relume::testing {

// \int_wall (rho/pi) E(y) cos_x cos_y / d^2 dA at plane point x0, E(y) the light's irradiance
// on the wall.
inline double WallBounceIrradiance(const glm::dvec3& x0, const glm::dvec3& light, double intensity,
                                   double wall_x, double rho) {
  double sum = 0;
  const int nu = 400, nv = 200;
  const double du = 2.0 / nu, dv = 1.0 / nv;
  for (int i = 0; i < nu; ++i) {
    for (int j = 0; j < nv; ++j) {
      const glm::dvec3 y(wall_x, -1.0 + (i + 0.5) * du, (j + 0.5) * dv);
      const glm::dvec3 to_light = light - y;
      const double r2 = glm::dot(to_light, to_light);
      const double e = intensity * std::max(0.0, -to_light.x / std::sqrt(r2)) / r2;
      const glm::dvec3 d = x0 - y;
      const double d2 = glm::dot(d, d), len = std::sqrt(d2);
      const double cos_y = -d.x / len, cos_x = -d.z / len;
      if (cos_y > 0 && cos_x > 0) sum += rho / kPi * e * cos_x * cos_y / d2 * du * dv;
    }
  }
  return sum;
}

}  // namespace relume::testing
