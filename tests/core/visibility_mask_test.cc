// The per-texel visibility mask: its octahedral cells and a roof's shadow (its tangent frame
// is OrthonormalBasis, tested in brdf_test).
#include "relume/visibility_mask.h"

#include <gtest/gtest.h>

#include <cmath>

#include "quad_mesh.h"
#include "relume/mesh.h"
#include "relume/sampling.h"

namespace relume {
namespace {

TEST(VisibilityMask, CellsRoundTripOverTheHemisphere) {
  for (int cell = 0; cell < 64; ++cell) {
    const glm::vec3 d = VisibilityMask::CellDirection(cell);
    EXPECT_NEAR(glm::length(d), 1.0f, 1e-6f);
    EXPECT_GT(d.z, 0.0f);
    EXPECT_EQ(VisibilityMask::Cell(d), cell);
  }
  // The pole and the horizon land in cells; the four cells around the pole share it.
  EXPECT_GE(VisibilityMask::Cell({0, 0, 1}), 0);
  EXPECT_LT(VisibilityMask::Cell({1, 0, 0}), 64);
}

// A ground quad at z = 0 under a 0.4 m roof at z = 0.1: from the ground's centre the sky
// straight up is blocked and a direction 80° off the normal is open.
TEST(VisibilityMask, RoofShadowsTheZenithNotTheHorizon) {
  Mesh mesh;
  testing::AppendQuad(&mesh, testing::SquareCorners({0, 0, 0}, 1.0f), {0.0f, 0.0f}, {0.6f, 0.6f});
  testing::AppendQuad(&mesh, testing::SquareCorners({0, 0, 0.1f}, 0.2f), {0.7f, 0.7f},
                      {0.9f, 0.9f});
  mesh.ComputeNormals();
  const TexelAtlas atlas = RasterizeAtlas(mesh, 64);
  const RayScene scene(mesh);
  int centre = -1;
  for (size_t t = 0; t < atlas.Count(); ++t) {
    if (centre < 0 || glm::length(atlas.positions[t]) < glm::length(atlas.positions[centre])) {
      centre = int(t);
    }
  }
  ASSERT_GE(centre, 0);
  ASSERT_LT(atlas.positions[centre].z, 0.01f);
  const VisibilityMask mask(atlas, scene);
  EXPECT_FALSE(mask.Visible(centre, {0, 0, 1}));
  const float a = 80.0f * float(kPi) / 180.0f;
  EXPECT_TRUE(mask.Visible(centre, {std::sin(a), 0, std::cos(a)}));
  EXPECT_FALSE(mask.Visible(centre, {0, 0, -1}));  // below the horizon
}

}  // namespace
}  // namespace relume
