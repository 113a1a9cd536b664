// Texture-space sample stacks (SHAPE.md): the mesh's UV atlas rasterised at a chosen
// resolution, and for every covered texel the photos that see it with their linear radiance.
// Built once by `separate`; `fit` and the IBR renderer read it.
#pragma once

#include <cstdint>
#include <filesystem>
#include <vector>

#include <glm/glm.hpp>

#include "relume/mesh.h"

namespace relume {

struct TexelAtlas {
  int resolution = 0;
  std::vector<int32_t> index_of_texel;   // resolution^2, -1 where no surface
  std::vector<uint32_t> texel_of_index;  // y * resolution + x (row 0 = top = v 1)
  std::vector<glm::vec3> positions;
  std::vector<glm::vec3> normals;
  std::vector<uint8_t> inside;  // 1: centre inside a triangle, 0: gutter texel

  size_t Count() const { return positions.size(); }
  int Lookup(int x, int y) const;  // -1 outside or uncovered
};

// Rasterises every face's UVs; texels whose centre lies within one texel of a chart but
// outside it (the gutter) get the nearest point of the chart, so bilinear lookups never blend
// in empty texels.
TexelAtlas RasterizeAtlas(const Mesh& mesh, int resolution);

// The size of a texel on the object: the median 3D distance between the surface points of
// texels side by side in the atlas.
float TexelSpacing(const TexelAtlas& atlas);

// Whether texel k, `atlas_distance` texels from texel t in the atlas, lies on the same stretch
// of surface as t: at most twice as far in 3D as in the atlas (plus a texel; `spacing`:
// TexelSpacing) and facing within 60 degrees of it. The atlas packs charts from elsewhere on
// the object, and the far side of a thin part, a few texels away.
bool SameStretchOfSurface(const TexelAtlas& atlas, size_t t, size_t k, float atlas_distance,
                          float spacing);

// Texel coordinates (continuous, centres at +0.5) of a UV; v = 1 is row 0.
inline glm::vec2 UvToTexel(const glm::vec2& uv, int resolution) {
  return {uv.x * resolution, (1.0f - uv.y) * resolution};
}

struct Observation {
  uint32_t photo = 0;
  glm::vec3 radiance{0.0f};  // linear; for the IBR stack: the microfacet sample M_i
  // Bit c set: the photo clipped channel c here, whose true radiance is then at least
  // `radiance[c]` (a censored sample); kAllChannelsClipped: all three.
  uint32_t saturated = 0;
};

// Compressed rows: the observations of texel k are obs[offsets[k] .. offsets[k+1]).
struct SampleStack {
  std::vector<uint64_t> offsets;
  std::vector<Observation> obs;

  size_t TexelCount() const { return offsets.empty() ? 0 : offsets.size() - 1; }
  size_t CountAt(size_t texel) const { return offsets[texel + 1] - offsets[texel]; }
  const Observation* Begin(size_t texel) const { return obs.data() + offsets[texel]; }
};

// Versioned binary files with sizes checked against the header (hostile input is refused).
void WriteAtlas(const std::filesystem::path& path, const TexelAtlas& atlas);
TexelAtlas ReadAtlas(const std::filesystem::path& path);
void WriteSampleStack(const std::filesystem::path& path, const SampleStack& stack);
SampleStack ReadSampleStack(const std::filesystem::path& path, size_t expected_texels,
                            uint32_t photo_count);

}  // namespace relume
