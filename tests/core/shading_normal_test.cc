// ValidReflectionNormal: left alone where the reflection is above the surface, lifted just to
// the threshold where it is not, always in the plane of the two normals.
#include "relume/shading_normal.h"

#include <algorithm>
#include <cmath>
#include <random>

#include <gtest/gtest.h>

namespace relume {
namespace {

glm::vec3 Reflect(const glm::vec3& v, const glm::vec3& n) { return 2.0f * glm::dot(v, n) * n - v; }

TEST(ShadingNormal, AReflectionAboveTheSurfaceKeepsItsNormal) {
  const glm::vec3 ng(0, 0, 1);
  const glm::vec3 n = glm::normalize(glm::vec3(0.2f, 0.1f, 1.0f));
  const glm::vec3 v = glm::normalize(glm::vec3(-0.3f, 0.2f, 1.0f));
  const glm::vec3 out = ValidReflectionNormal(ng, v, n);
  EXPECT_FLOAT_EQ(out.x, n.x);
  EXPECT_FLOAT_EQ(out.y, n.y);
  EXPECT_FLOAT_EQ(out.z, n.z);
}

TEST(ShadingNormal, AReflectionBelowTheSurfaceIsLiftedToTheThreshold) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  const glm::vec3 ng(0, 0, 1);
  int lifted = 0;
  for (int i = 0; i < 2000; ++i) {
    // A view near the horizon and a smooth normal tilted up to 30 degrees off the flat one.
    const float view_elevation = 0.002f + 0.3f * u(rng), view_azimuth = 6.2831853f * u(rng);
    const glm::vec3 v(std::cos(view_elevation) * std::cos(view_azimuth),
                      std::cos(view_elevation) * std::sin(view_azimuth), std::sin(view_elevation));
    const float tilt = 0.52f * u(rng), tilt_azimuth = 6.2831853f * u(rng);
    const glm::vec3 n(std::sin(tilt) * std::cos(tilt_azimuth),
                      std::sin(tilt) * std::sin(tilt_azimuth), std::cos(tilt));
    const float threshold = std::min(0.9f * v.z, 0.01f);
    const glm::vec3 out = ValidReflectionNormal(ng, v, n);
    ASSERT_NEAR(glm::length(out), 1.0f, 1e-4f);
    const float height = glm::dot(ng, Reflect(v, out));
    if (glm::dot(ng, Reflect(v, n)) >= threshold) continue;
    ++lifted;
    // Lifted just to the threshold, facing the viewer, in the plane of n and ng.
    EXPECT_NEAR(height, threshold, 2e-3f)
        << "view elevation " << view_elevation << " tilt " << tilt;
    EXPECT_GT(glm::dot(out, v), 0.0f);
    EXPECT_GT(out.z, 0.0f);
    EXPECT_NEAR(glm::dot(out, glm::cross(n, ng)), 0.0f, 1e-4f);
  }
  EXPECT_GT(lifted, 200);  // the draw does reach the case
}

TEST(ShadingNormal, ASmoothNormalFacingAwayFromTheViewerIsTurnedTowardsIt) {
  // A silhouette: the flat triangle faces the viewer barely, the smooth normal away from it.
  const glm::vec3 ng = glm::normalize(glm::vec3(0.05f, 0, 1));
  const glm::vec3 v(1, 0, 0);
  const glm::vec3 n = glm::normalize(glm::vec3(-0.3f, 0, 1));
  ASSERT_LT(glm::dot(n, v), 0.0f);
  const glm::vec3 out = ValidReflectionNormal(ng, v, n);
  EXPECT_GT(glm::dot(out, v), 0.0f);
  EXPECT_GE(glm::dot(ng, Reflect(v, out)), 0.0f);
  // The flat normal given the other way round gives the same answer.
  const glm::vec3 flipped = ValidReflectionNormal(-ng, v, n);
  EXPECT_NEAR(glm::length(flipped - out), 0.0f, 1e-6f);
}

}  // namespace
}  // namespace relume
