// Texels without data take their material from the nearest fitted surface in 3D, not from
// their atlas neighbours (which across a seam belong to another part of the object); gutter
// texels, which saw the surface beyond their chart's edge, take their own chart's values.
#include "relume/texel_fill.h"

#include <gtest/gtest.h>

#include "quad_mesh.h"
#include "relume/error.h"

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

// Two charts meeting along a seam on the surface (x = 0), apart in the atlas (columns 0-15 and
// 32-47 at 64 texels). Each gutter texel holds the other chart's material, as if its samples
// had seen only the surface beyond the seam.
TEST(TexelFill, GutterTexelsTakeTheirOwnChartsValuesFromInside) {
  const int res = 64;
  const TexelAtlas atlas = RasterizeAtlas(testing::TwoChartsAlongASeam(0.01f), res);
  const glm::vec3 f0_left(0.04f), f0_right(0.95f, 0.64f, 0.54f);
  const float alpha_left = 0.3f, alpha_right = 0.1f;
  Image f0(res, res, 3, 0.0f), alpha(res, res, 1, 0.0f);
  size_t gutter = 0;
  auto left_chart = [&](size_t t) { return atlas.texel_of_index[t] % res < 24; };
  for (size_t t = 0; t < atlas.Count(); ++t) {
    const uint32_t texel = atlas.texel_of_index[t];
    const int x = int(texel % res), y = int(texel / res);
    const bool left = left_chart(t) == (atlas.inside[t] != 0);
    gutter += atlas.inside[t] ? 0 : 1;
    f0.SetRgb(x, y, left ? f0_left : f0_right);
    alpha.At(x, y, 0) = left ? alpha_left : alpha_right;
  }
  ASSERT_GT(gutter, 0u);
  const Image f0_before = f0, alpha_before = alpha;
  FillGutterFromInside(atlas, &f0);
  FillGutterFromInside(atlas, &alpha);
  for (size_t t = 0; t < atlas.Count(); ++t) {
    const uint32_t texel = atlas.texel_of_index[t];
    const int x = int(texel % res), y = int(texel / res);
    if (atlas.inside[t]) {
      EXPECT_EQ(f0.Rgb(x, y), f0_before.Rgb(x, y)) << x << ", " << y;
      EXPECT_EQ(alpha.At(x, y, 0), alpha_before.At(x, y, 0)) << x << ", " << y;
      continue;
    }
    const bool left = left_chart(t);
    EXPECT_NEAR(glm::distance(f0.Rgb(x, y), left ? f0_left : f0_right), 0.0f, 1e-6f)
        << x << ", " << y;
    EXPECT_NEAR(alpha.At(x, y, 0), left ? alpha_left : alpha_right, 1e-6f) << x << ", " << y;
  }
  // Untouched off the atlas; a map of another size, or of more than 4 channels, refused.
  EXPECT_EQ(f0.Rgb(60, 60), glm::vec3(0.0f));
  Image small(res / 2, res / 2, 3, 0.0f), wide(res, res, 5, 0.0f);
  EXPECT_THROW(FillGutterFromInside(atlas, &small), Error);
  EXPECT_THROW(FillGutterFromInside(atlas, &wide), Error);
}

}  // namespace
}  // namespace relume
