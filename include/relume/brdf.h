// GGX / Cook–Torrance reflectance (METHOD.md §2, paper eq. 4), templated on the scalar so the
// same formulas serve the renderer and Ceres' automatic derivatives.
#pragma once

#include <cmath>

#include <glm/glm.hpp>

namespace relume {

constexpr double kPi = 3.14159265358979323846;

// GGX normal distribution D(h) = a^2 / (pi ((n.h)^2 (a^2 - 1) + 1)^2); integrates to 1 against
// (n.h) over the hemisphere.
template <typename T>
T GgxD(T n_dot_h, T alpha) {
  const T a2 = alpha * alpha;
  const T d = n_dot_h * n_dot_h * (a2 - T(1)) + T(1);
  return a2 / (T(kPi) * d * d);
}

// Smith's masking term for GGX, G1(v) = 2 (n.v) / ((n.v) + sqrt(a^2 + (1 - a^2)(n.v)^2)).
template <typename T>
T GgxSmithG1(T n_dot_v, T alpha) {
  using std::sqrt;
  const T a2 = alpha * alpha;
  return T(2) * n_dot_v / (n_dot_v + sqrt(a2 + (T(1) - a2) * n_dot_v * n_dot_v));
}

struct BrdfTerms {
  bool smith_g = true;     // separable Smith shadowing-masking G1(l) G1(v)
  bool fresnel = false;    // Schlick's Fresnel on F0
};

struct Material {
  glm::vec3 diffuse_albedo{0.0f};
  glm::vec3 specular_f0{0.04f};
  float alpha = 0.3f;  // GGX alpha (= roughness^2 in Blender's terms)
};

// Specular lobe factor without F0: D G / (4 (n.l)(n.v)) (G = 1 when disabled).
float SpecularLobe(float n_dot_l, float n_dot_v, float n_dot_h, float alpha,
                   const BrdfTerms& terms);
// The BRDF f_r(l, v) (per sr); multiply by radiance and (n.l) to shade.
glm::vec3 EvalBrdf(const Material& m, const glm::vec3& n, const glm::vec3& l,
                   const glm::vec3& v, const BrdfTerms& terms);
// Samples a GGX visible normal (Heitz 2018) for view v; returns the halfway vector.
glm::vec3 SampleGgxVisibleNormal(const glm::vec3& n, const glm::vec3& v, float alpha, float u1,
                                 float u2);
// Density (per solid angle of l) of reflecting v across a VNDF-sampled halfway vector.
float GgxReflectionPdf(const glm::vec3& n, const glm::vec3& v, const glm::vec3& l, float alpha);
// Orthonormal basis around n.
void OrthonormalBasis(const glm::vec3& n, glm::vec3* tangent, glm::vec3* bitangent);

}  // namespace relume
