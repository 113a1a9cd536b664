#include "relume/material_maps.h"

#include <algorithm>
#include <cmath>

namespace relume {

Material MaterialMaps::At(int x, int y) const {
  Material m;
  m.diffuse_albedo = diffuse_albedo.Rgb(x, y);
  m.specular_f0 = specular_f0.Rgb(x, y);
  m.alpha = ggx_alpha.At(x, y, 0);
  return m;
}

Material MaterialMaps::Sample(const TexelAtlas& atlas, glm::vec2 texel) const {
  // Bilinear over the four nearest texel centres, renormalised over the covered ones so
  // that chart borders never blend in empty texels.
  const float fx = texel.x - 0.5f, fy = texel.y - 0.5f;
  const int x0 = int(std::floor(fx)), y0 = int(std::floor(fy));
  const float tx = fx - x0, ty = fy - y0;
  Material sum;
  sum.diffuse_albedo = sum.specular_f0 = glm::vec3(0.0f);
  sum.alpha = 0.0f;
  float total = 0.0f;
  for (int dy = 0; dy <= 1; ++dy) {
    for (int dx = 0; dx <= 1; ++dx) {
      const int x = x0 + dx, y = y0 + dy;
      if (atlas.Lookup(x, y) < 0) continue;
      const float w = (dx ? tx : 1.0f - tx) * (dy ? ty : 1.0f - ty);
      const Material m = At(x, y);
      sum.diffuse_albedo += w * m.diffuse_albedo;
      sum.specular_f0 += w * m.specular_f0;
      sum.alpha += w * m.alpha;
      total += w;
    }
  }
  if (total <= 1e-6f) {
    const int x = std::clamp(int(texel.x), 0, atlas.resolution - 1);
    const int y = std::clamp(int(texel.y), 0, atlas.resolution - 1);
    if (atlas.Lookup(x, y) >= 0) return At(x, y);
    return Material{};
  }
  sum.diffuse_albedo /= total;
  sum.specular_f0 /= total;
  sum.alpha /= total;
  return sum;
}

std::vector<glm::vec3> ShadingNormals(const TexelAtlas& atlas, const Image& normal_map,
                                      bool* refined) {
  std::vector<glm::vec3> normals = atlas.normals;
  if (refined) *refined = false;
  if (normal_map.width != atlas.resolution || normal_map.height != atlas.resolution ||
      normal_map.channels < 3) {
    return normals;
  }
  for (size_t t = 0; t < normals.size(); ++t) {
    const uint32_t texel = atlas.texel_of_index[t];
    const glm::vec3 n = normal_map.Rgb(int(texel % uint32_t(normal_map.width)),
                                       int(texel / uint32_t(normal_map.width)));
    const float len = glm::length(n);
    if (!(std::isfinite(len) && len > 0.5f)) continue;
    normals[t] = n / len;
    if (refined && glm::dot(normals[t], atlas.normals[t]) < 0.99999f) *refined = true;
  }
  return normals;
}

}  // namespace relume
