// GGX / Cook–Torrance evaluation and sampling (METHOD.md §2, paper eq. 4).
#include "relume/brdf.h"

#include <algorithm>
#include <cmath>

namespace relume {

float SpecularLobe(float n_dot_l, float n_dot_v, float n_dot_h, float alpha,
                   const BrdfTerms& terms) {
  if (n_dot_l <= 0.0f || n_dot_v <= 0.0f) return 0.0f;
  const float d = GgxD(std::max(n_dot_h, 0.0f), alpha);
  const float g = terms.smith_g ? GgxSmithG1(n_dot_l, alpha) * GgxSmithG1(n_dot_v, alpha) : 1.0f;
  return d * g / (4.0f * n_dot_l * n_dot_v);
}

glm::vec3 EvalBrdf(const Material& m, const glm::vec3& n, const glm::vec3& l, const glm::vec3& v,
                   const BrdfTerms& terms) {
  const float n_dot_l = glm::dot(n, l);
  const float n_dot_v = glm::dot(n, v);
  if (n_dot_l <= 0.0f || n_dot_v <= 0.0f) return glm::vec3(0.0f);
  // l and v are both above the surface, so l + v cannot vanish.
  const glm::vec3 h = glm::normalize(l + v);
  glm::vec3 f = m.specular_f0;
  if (terms.fresnel) {
    const float c = 1.0f - std::clamp(glm::dot(v, h), 0.0f, 1.0f);
    const float c2 = c * c;
    f += (glm::vec3(1.0f) - m.specular_f0) * (c2 * c2 * c);
  }
  const float lobe = SpecularLobe(n_dot_l, n_dot_v, glm::dot(n, h), m.alpha, terms);
  return m.diffuse_albedo * float(1.0 / kPi) + f * lobe;
}

glm::vec3 SampleGgxVisibleNormal(const glm::vec3& n, const glm::vec3& v, float alpha, float u1,
                                 float u2) {
  glm::vec3 t, b;
  OrthonormalBasis(n, &t, &b);
  // Heitz 2018, listing 1, in the frame (t, b, n); a view at or below the horizon is nudged
  // just above it (the VNDF is undefined there).
  const glm::vec3 v_local(glm::dot(v, t), glm::dot(v, b), std::max(glm::dot(v, n), 1e-6f));
  // Stretch the view into the hemisphere configuration (alpha = 1).
  const glm::vec3 vh = glm::normalize(glm::vec3(alpha * v_local.x, alpha * v_local.y, v_local.z));
  const float len_sq = vh.x * vh.x + vh.y * vh.y;
  const glm::vec3 t1 = len_sq > 0.0f ? glm::vec3(-vh.y, vh.x, 0.0f) / std::sqrt(len_sq)
                                     : glm::vec3(1.0f, 0.0f, 0.0f);
  const glm::vec3 t2 = glm::cross(vh, t1);
  // Uniform point on the disk, warped onto the visible half of the projected hemisphere.
  const float r = std::sqrt(u1);
  const float phi = float(2.0 * kPi) * u2;
  const float p1 = r * std::cos(phi);
  const float s = 0.5f * (1.0f + vh.z);
  const float p2 = (1.0f - s) * std::sqrt(std::max(0.0f, 1.0f - p1 * p1)) + s * r * std::sin(phi);
  const glm::vec3 nh = p1 * t1 + p2 * t2 + std::sqrt(std::max(0.0f, 1.0f - p1 * p1 - p2 * p2)) * vh;
  // Unstretch back to the ellipsoid configuration.
  const glm::vec3 ne = glm::normalize(glm::vec3(alpha * nh.x, alpha * nh.y, std::max(nh.z, 1e-7f)));
  return glm::normalize(ne.x * t + ne.y * b + ne.z * n);
}

float GgxReflectionPdf(const glm::vec3& n, const glm::vec3& v, const glm::vec3& l, float alpha) {
  const float n_dot_v = glm::dot(n, v);
  if (n_dot_v <= 0.0f) return 0.0f;
  const glm::vec3 sum = v + l;
  const float len = glm::length(sum);
  if (len <= 1e-12f) return 0.0f;
  const glm::vec3 h = sum / len;
  const float v_dot_h = glm::dot(v, h);
  const float n_dot_h = glm::dot(n, h);
  if (v_dot_h <= 0.0f || n_dot_h <= 0.0f) return 0.0f;
  // D_v(h) = G1(v) (v.h) D(h) / (n.v); the reflection Jacobian is 1 / (4 v.h), so v.h cancels.
  return GgxSmithG1(n_dot_v, alpha) * GgxD(n_dot_h, alpha) / (4.0f * n_dot_v);
}

void OrthonormalBasis(const glm::vec3& n, glm::vec3* tangent, glm::vec3* bitangent) {
  // Duff et al. 2017, "Building an Orthonormal Basis, Revisited": branchless, no singularity.
  const float sign = std::copysign(1.0f, n.z);
  const float a = -1.0f / (sign + n.z);
  const float b = n.x * n.y * a;
  *tangent = glm::vec3(1.0f + sign * n.x * n.x * a, sign * b, -sign * n.x);
  *bitangent = glm::vec3(b, sign + n.y * n.y * a, -n.y);
}

}  // namespace relume
