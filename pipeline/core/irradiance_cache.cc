#include "relume/irradiance_cache.h"

#include <cmath>

#include "relume/brdf.h"
#include "relume/error.h"
#include "relume/sampling.h"

namespace relume {

IrradianceCache::IrradianceCache(const TexelAtlas& atlas, const RayScene& scene, const Light& light,
                                 int samples, bool shadows,
                                 const std::vector<glm::vec3>* shading_normals)
    : atlas_(atlas),
      scene_(scene),
      light_(light),
      samples_(std::max(1, samples)),
      shadows_(shadows),
      shading_normals_(shading_normals),
      values_(atlas.Count()) {
  if (light.type != LightType::kEnvironment && light.type != LightType::kArea) {
    Fail("light \"{}\": an irradiance cache is for environment and area lights", light.name);
  }
}

glm::vec3 IrradianceCache::At(int texel) const {
  return values_.Get(size_t(texel), [&] { return Compute(texel); });
}

glm::vec3 IrradianceCache::Compute(int texel) const {
  const glm::vec3 x = atlas_.positions[texel];
  const glm::vec3 geometric = atlas_.normals[texel];
  const glm::vec3 n = shading_normals_ ? (*shading_normals_)[texel] : geometric;
  const glm::vec3 origin = x + geometric * (scene_.Epsilon() * 4.0f);
  SampleSequence rng(0x1f2e3d4cull, uint64_t(texel));
  LightSamplers seq(&rng);
  glm::vec3 sum(0.0f);
  if (light_.type == LightType::kArea) {
    // Stratified points on the light: E = ∫ L cosθ_l cosθ_s / r² V dA.
    const glm::vec3 ln(light_.normal);
    const int grid = std::max(1, int(std::sqrt(float(samples_))));
    const float area = float(light_.Area());
    for (int j = 0; j < grid; ++j) {
      for (int i = 0; i < grid; ++i) {
        const glm::vec2 r = seq.light.Next();
        const glm::vec3 p = light_.AreaPoint({(i + r.x) / grid, (j + r.y) / grid});
        const glm::vec3 to = p - x;
        const float d2 = glm::dot(to, to);
        const glm::vec3 l = to / std::sqrt(d2);
        const float cos_light = -glm::dot(ln, l), cos_surface = glm::dot(n, l);
        if (cos_light <= 0 || cos_surface <= 0) continue;
        if (shadows_ && !scene_.Visible(x, geometric, p)) continue;
        sum += glm::vec3(float(light_.radiance) * cos_light * cos_surface / d2);
      }
    }
    return sum * (area / float(grid * grid));
  }
  // Environment: half the rays from the map's luminance, half cosine-distributed, combined
  // with the balance heuristic so both bright small lights and broad sky converge.
  const EnvironmentMap& env = *light_.environment;
  if (!shadows_) return env.Irradiance(n);
  const int half = std::max(1, samples_ / 2);
  for (int k = 0; k < 2 * half; ++k) {
    const bool from_env = k < half;
    glm::vec3 l;
    if (from_env) {
      float pdf;
      const glm::vec2 r = seq.light.Next();
      l = env.Sample(r.x, r.y, &pdf);
    } else {
      const glm::vec2 r = seq.brdf.Next();
      l = SampleCosineHemisphere(n, r.x, r.y);
    }
    const float cos_l = glm::dot(n, l);
    if (cos_l <= 0) continue;
    const float pe = env.Pdf(l), pc = cos_l / float(kPi);
    const float pdf = from_env ? pe : pc;
    if (pdf <= 0) continue;
    if (scene_.Occluded(origin, l, 0.0f, 1e30f)) continue;
    sum += env.Lookup(l, 0.0f) * (cos_l / pdf) * (pdf / (pe + pc));
  }
  return sum / float(half);
}

}  // namespace relume
