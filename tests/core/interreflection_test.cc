// The flash light a texel receives off the rest of the object, against a quadrature.
#include "relume/interreflection.h"

#include <gtest/gtest.h>

#include <cmath>

#include "quad_mesh.h"
#include "wall_bounce.h"

namespace relume {
namespace {

constexpr float kRho = 0.5f;
constexpr double kFlash = 3.0;
constexpr float kWallX = 0.3f;

// A 2 m plane at z = 0, facing up, and optionally a 1 m tall wall at x = 0.3 facing -x.
Mesh Scene(bool wall) {
  Mesh mesh;
  testing::AppendQuad(&mesh, testing::SquareCorners(glm::vec3(0.0f), 1.0f), {0.0f, 0.0f},
                      {0.6f, 0.6f});
  if (wall) {
    testing::AppendQuad(&mesh, {{{kWallX, -1, 0}, {kWallX, -1, 1}, {kWallX, 1, 1}, {kWallX, 1, 0}}},
                        {0.65f, 0.65f}, {0.95f, 0.95f});
  }
  mesh.ComputeNormals();
  return mesh;
}

struct FlashScene {
  TexelAtlas atlas;
  SampleStack samples;
  std::vector<PhotoGeometry> photos;
  Image albedo;
};

// One photo whose flash is at `flash`; every texel has one observation of it.
FlashScene MakeScene(const Mesh& mesh, const glm::vec3& flash) {
  FlashScene s;
  s.atlas = RasterizeAtlas(mesh, 64);
  s.photos = {{flash, flash}};
  s.samples.offsets.push_back(0);
  for (size_t t = 0; t < s.atlas.Count(); ++t) {
    s.samples.obs.push_back({0, glm::vec3(0.1f), 0});
    s.samples.offsets.push_back(s.samples.obs.size());
  }
  s.albedo = Image(64, 64, 3, kRho);
  return s;
}

size_t NearestTexel(const TexelAtlas& atlas, const glm::vec3& p) {
  size_t best = 0;
  for (size_t t = 0; t < atlas.Count(); ++t) {
    if (glm::distance(atlas.positions[t], p) < glm::distance(atlas.positions[best], p)) best = t;
  }
  return best;
}

TEST(FlashInterreflection, MatchesQuadratureBesideAWall) {
  const glm::vec3 flash(-0.3f, 0.0f, 0.8f);
  const Mesh mesh = Scene(true);
  const FlashScene s = MakeScene(mesh, flash);
  const std::vector<glm::vec3> indirect =
      FlashInterreflection(s.atlas, s.samples, mesh, s.photos, kFlash, s.albedo, 1024);
  ASSERT_EQ(indirect.size(), s.samples.obs.size());
  const size_t t = NearestTexel(s.atlas, glm::vec3(0.0f));
  const glm::dvec3 x0(s.atlas.positions[t]);
  ASSERT_LT(glm::length(x0), 0.05);
  ASSERT_GT(s.atlas.normals[t].z, 0.99f);
  const double expected =
      testing::WallBounceIrradiance(x0, glm::dvec3(flash), kFlash, kWallX, kRho);
  ASSERT_GT(expected, 0.0);
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(indirect[t][c], expected, 0.05 * expected);
  // Behind the wall (x > 0.3) the flash does not reach the wall's lit face: nothing.
  const size_t behind = NearestTexel(s.atlas, glm::vec3(0.6f, 0.0f, 0.0f));
  EXPECT_EQ(indirect[behind], glm::vec3(0.0f));
  // Deterministic.
  EXPECT_EQ(indirect,
            FlashInterreflection(s.atlas, s.samples, mesh, s.photos, kFlash, s.albedo, 1024));
}

TEST(FlashInterreflection, NothingOnALonePlaneOrWithoutRays) {
  const Mesh mesh = Scene(false);
  const FlashScene s = MakeScene(mesh, glm::vec3(0.0f, 0.0f, 0.8f));
  for (int rays : {0, 64}) {
    for (const glm::vec3& e :
         FlashInterreflection(s.atlas, s.samples, mesh, s.photos, kFlash, s.albedo, rays)) {
      EXPECT_EQ(e, glm::vec3(0.0f));
    }
  }
}

}  // namespace
}  // namespace relume
