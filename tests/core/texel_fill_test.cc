// Texels without data take their material from the nearest fitted surface in 3D, not from
// their atlas neighbours (which across a seam belong to another part of the object).
#include "relume/texel_fill.h"

#include <gtest/gtest.h>

#include "quad_mesh.h"

namespace relume {
namespace {

// Two 2 cm squares 50 cm apart, facing +z; in the atlas A fills the left half, B the right,
// so that A's right edge and B's left edge are atlas neighbours.
Mesh TwoDistantSquares() {
  Mesh mesh;
  testing::AppendQuad(&mesh, testing::SquareCorners({0, 0, 0}, 0.01f), {0, 0}, {0.5f, 1});
  testing::AppendQuad(&mesh, testing::SquareCorners({0, 0, 0.5f}, 0.01f), {0.5f, 0}, {1, 1});
  mesh.ComputeNormals();
  return mesh;
}

TEST(TexelFill, UnseenTexelsTakeTheNearestSurfacesMaterialNotTheAtlasNeighbours) {
  const int res = 64;
  const TexelAtlas atlas = RasterizeAtlas(TwoDistantSquares(), res);
  MaterialMaps maps;
  maps.diffuse_albedo = Image(res, res, 3);
  maps.specular_f0 = Image(res, res, 3);
  maps.ggx_alpha = Image(res, res, 1);
  const glm::vec3 red(0.8f, 0.1f, 0.1f), blue(0.1f, 0.1f, 0.8f);
  std::vector<uint8_t> has_data(atlas.Count(), 1);
  size_t unseen = 0;
  for (size_t t = 0; t < atlas.Count(); ++t) {
    const uint32_t texel = atlas.texel_of_index[t];
    const int x = int(texel % res), y = int(texel / res);
    const bool on_a = atlas.positions[t].z < 0.25f;
    // A's half next to the seam is unseen: 16 texels wide, wider than any atlas window.
    if (on_a && x >= res / 4) {
      has_data[t] = 0;
      ++unseen;
      continue;
    }
    maps.diffuse_albedo.SetRgb(x, y, on_a ? red : blue);
    maps.specular_f0.SetRgb(x, y, glm::vec3(on_a ? 0.04f : 0.9f));
    maps.ggx_alpha.At(x, y, 0) = on_a ? 0.2f : 0.6f;
  }
  ASSERT_GT(unseen, size_t(res * res / 8));

  EXPECT_EQ(FillFromNearestTexels(atlas, has_data, 0, &maps), 0u);  // off
  EXPECT_EQ(FillFromNearestTexels(atlas, has_data, 8, &maps), unseen);
  for (size_t t = 0; t < atlas.Count(); ++t) {
    const uint32_t texel = atlas.texel_of_index[t];
    const int x = int(texel % res), y = int(texel / res);
    const Material m = maps.At(x, y);
    const bool on_a = atlas.positions[t].z < 0.25f;
    EXPECT_EQ(m.diffuse_albedo, on_a ? red : blue) << x << "," << y;
    EXPECT_EQ(m.specular_f0, glm::vec3(on_a ? 0.04f : 0.9f)) << x << "," << y;
    EXPECT_EQ(m.alpha, on_a ? 0.2f : 0.6f) << x << "," << y;
  }
}

TEST(TexelFill, NothingToFillFromLeavesTheMapsAlone) {
  const TexelAtlas atlas = RasterizeAtlas(TwoDistantSquares(), 16);
  MaterialMaps maps;
  maps.diffuse_albedo = Image(16, 16, 3, 0.25f);
  maps.specular_f0 = Image(16, 16, 3, 0.04f);
  maps.ggx_alpha = Image(16, 16, 1, 0.3f);
  EXPECT_EQ(FillFromNearestTexels(atlas, std::vector<uint8_t>(atlas.Count(), 0), 8, &maps), 0u);
  EXPECT_EQ(maps.At(4, 4).diffuse_albedo, glm::vec3(0.25f));
  EXPECT_EQ(FillFromNearestTexels(atlas, std::vector<uint8_t>(atlas.Count(), 1), 8, &maps), 0u);
}

}  // namespace
}  // namespace relume
