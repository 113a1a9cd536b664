// Export of a bundle's fitted model to interchange formats: glTF 2.0 binary (.glb, metallic-
// roughness PBR with KHR_materials_specular where the dielectric F0 is not 0.04) and OBJ + MTL
// + PNG maps, both with the refined normals as a tangent-space normal map (tangent_space.h).
// The IBR sample stacks have no standard form and are not exported.
#pragma once

#include <cstdint>
#include <filesystem>
#include <vector>

#include "relume/bundle.h"
#include "relume/image.h"

namespace relume {

// The fitted Lambert + GGX model converted to glTF's metallic-roughness parameters, per atlas
// texel (row 0 = top = v 1), with the empty texels — and covered texels the fit left unseen
// (confidence 0, black albedo) — filled by dilation.
struct PbrMaps {
  Image base_color;          // RGB, linear
  Image metallic_roughness;  // RGB, linear: R unused (0), G = roughness, B = metallic
  Image specular_color;      // RGB, linear, dielectric F0 / (0.04 * specular_color_factor)
  float specular_color_factor = 1.0f;
  bool needs_specular = false;  // some dielectric texel's F0 differs from glTF's 0.04
};

// Texels with lum(F0) <= 0.15 are dielectric (baseColor = diffuse albedo), >= 0.25 metal
// (baseColor = F0), smoothly blended between; roughness = sqrt(alpha).
PbrMaps ConvertToPbr(const MaterialMaps& maps, const TexelAtlas& atlas, int dilation_passes = 16);

// Fills texels that the atlas does not cover: `passes` rings of the mean of covered (or already
// filled) 8-neighbours, then the mean of all covered texels, so filtering never bleeds black.
void DilateAtlasImage(Image& image, const TexelAtlas& atlas, int passes);
// The same with an explicit mask of known texels (row-major, width * height).
void DilateImage(Image& image, const std::vector<uint8_t>& known, int passes);

// 8-bit PNG of an image, in memory: sRGB-encoded when `srgb`, else the values as they are.
std::vector<uint8_t> EncodePng(const Image& image, bool srgb);

// Writes `path` (.glb) atomically. Relume's Z-up world becomes glTF's Y-up through the node's
// rotation; texcoords are (u, 1 - v). Errors name the file.
void WriteGlb(const std::filesystem::path& path, const Bundle& bundle);

// Writes `path` (.obj) with a sibling .mtl and <stem>_diffuse.png, <stem>_specular.png (F0,
// map_Ks), <stem>_roughness.png (map_Pr) and <stem>_normal.png (norm), each atomically.
// Positions stay in relume's frame.
void WriteObjExport(const std::filesystem::path& path, const Bundle& bundle);

}  // namespace relume
