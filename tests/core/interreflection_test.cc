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

// A texel on the plane whose mirror direction, seen from the flash's camera, meets the wall
// sees in its reflection the wall's flash-lit radiance there: (rho/pi) E cos_y / r^2. One whose
// mirror direction leaves the scene sees nothing.
TEST(FlashReflection, SeesTheLitWallInTheMirrorDirection) {
  const glm::vec3 camera(-0.3f, 0.0f, 0.3f);
  const Mesh mesh = Scene(true);
  const FlashScene s = MakeScene(mesh, camera);
  const std::vector<glm::vec3> reflected =
      FlashReflection(s.atlas, s.samples, mesh, s.photos, kFlash, s.albedo, 16, 0.02f);
  ASSERT_EQ(reflected.size(), s.samples.obs.size());
  const size_t t = NearestTexel(s.atlas, glm::vec3(0.0f));
  const glm::vec3 x = s.atlas.positions[t];
  // The mirror direction from x meets the wall at height z = 0.3 - x.x (the camera is at 45°).
  const glm::vec3 v = glm::normalize(camera - x);
  const glm::vec3 d = glm::reflect(-v, glm::vec3(0, 0, 1));
  const glm::vec3 y = x + d * ((kWallX - x.x) / d.x);
  const glm::vec3 to_flash = camera - y;
  const float r2 = glm::dot(to_flash, to_flash);
  const float expected = kRho / float(kPi) * float(kFlash) * (-to_flash.x / std::sqrt(r2)) / r2;
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(reflected[t][c], expected, 0.03f * expected);
  // Farther from the wall than the camera, the mirror direction points away from it.
  EXPECT_EQ(reflected[NearestTexel(s.atlas, glm::vec3(-0.9f, 0.0f, 0.0f))], glm::vec3(0.0f));
  EXPECT_EQ(reflected,
            FlashReflection(s.atlas, s.samples, mesh, s.photos, kFlash, s.albedo, 16, 0.02f));
  for (const glm::vec3& r :
       FlashReflection(s.atlas, s.samples, mesh, s.photos, kFlash, s.albedo, 0, 0.02f)) {
    EXPECT_EQ(r, glm::vec3(0.0f));
  }
}

}  // namespace
}  // namespace relume
