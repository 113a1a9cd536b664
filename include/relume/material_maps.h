// The fitted material in the atlas' texel space, one linear image per role.
#pragma once

#include <filesystem>
#include <vector>

#include "relume/brdf.h"
#include "relume/image.h"
#include "relume/texel_samples.h"

namespace relume {

struct MaterialMaps {
  Image diffuse_albedo;  // RGB
  Image specular_f0;     // RGB
  Image ggx_alpha;       // 1 channel
  Image normal;          // RGB, world-space unit normal (refined where the fit refines it)
  Image fit_error;       // 1 channel: RMS relative residual of the texel's samples
  Image confidence;      // 1 channel: 0 = prior / neighbours' values, 1 = well sampled

  // Material of atlas texel (x, y).
  Material At(int x, int y) const;
  // Bilinear material at continuous texel coordinates, using only covered texels.
  Material Sample(const TexelAtlas& atlas, glm::vec2 texel) const;
};

// Per atlas texel, the normal to shade with: the normal map's where it holds one (a
// world-space unit normal at atlas resolution), the atlas' own elsewhere. `refined`, when
// given, says whether any of them differs from the atlas' (a fit that kept the mesh's normals
// writes the mesh's).
std::vector<glm::vec3> ShadingNormals(const TexelAtlas& atlas, const Image& normal_map,
                                      bool* refined = nullptr);

}  // namespace relume
