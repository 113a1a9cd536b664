// Shadowed irradiance per atlas texel for one environment or area light, computed on first
// use and kept for every later pixel and view. The diffuse term then costs one lookup per
// pixel instead of many noisy visibility samples, so renders converge without grain.
#pragma once

#include <vector>

#include <glm/glm.hpp>

#include "relume/lazy_table.h"
#include "relume/light.h"
#include "relume/raycast.h"
#include "relume/texel_samples.h"

namespace relume {

class IrradianceCache {
 public:
  // `samples` visibility rays per texel; without `shadows` every direction is visible.
  // `shading_normals` (per texel, e.g. the fit's refined normals) replace the atlas' normals in
  // the cosine when given; rays still leave along the geometric normal.
  IrradianceCache(const TexelAtlas& atlas, const RayScene& scene, const Light& light,
                  int samples, bool shadows,
                  const std::vector<glm::vec3>* shading_normals = nullptr);

  // E(x_t) = ∫ L(l) V(x_t, l) max(0, n_t.l) dl for atlas texel index `texel`; thread-safe.
  glm::vec3 At(int texel) const;

 private:
  glm::vec3 Compute(int texel) const;

  const TexelAtlas& atlas_;
  const RayScene& scene_;
  const Light& light_;
  int samples_;
  bool shadows_;
  const std::vector<glm::vec3>* shading_normals_;
  LazyTable<glm::vec3> values_;
};

}  // namespace relume
