// The object region of an unmasked shoot: the hull of camera centres around an object.
#include "relume/object_region.h"

#include <gtest/gtest.h>

#include <cmath>

#include "relume/error.h"

namespace relume {
namespace {

// Cameras on rings at several heights of a sphere of radius 1 about the origin, as a
// photographer circling a statue takes them.
std::vector<glm::dvec3> Rings(const std::vector<double>& heights, int per_ring = 24) {
  std::vector<glm::dvec3> centres;
  for (double z : heights) {
    const double r = std::sqrt(1 - z * z);
    for (int i = 0; i < per_ring; ++i) {
      const double a = 2 * M_PI * i / per_ring;
      centres.emplace_back(r * std::cos(a), r * std::sin(a), z);
    }
  }
  return centres;
}

TEST(ObjectRegion, HoldsTheObjectAndLeavesOutTheRoom) {
  const ObjectRegion region = ObjectRegion::AroundCameras(Rings({-0.5, 0.0, 0.5, 0.9}), 0.0);
  EXPECT_FALSE(region.Unbounded());
  EXPECT_TRUE(region.Contains({0, 0, 0}));
  EXPECT_TRUE(region.Contains({0.3, -0.2, 0.4}));
  EXPECT_TRUE(region.Contains({0, 0, -0.45}));  // the base, above the lowest ring
  EXPECT_FALSE(region.Contains({2.0, 0, 0}));   // a wall behind the cameras
  EXPECT_FALSE(region.Contains({0.0, -1.5, 0.2}));
  EXPECT_FALSE(region.Contains({0, 0, -0.8}));  // the floor, below every camera
  EXPECT_NEAR(region.MaxWidth(), 2.0, 0.05);
  EXPECT_GT(region.MinWidth(), 1.3);  // top to bottom ring: 1.4
}

TEST(ObjectRegion, MarginReachesBelowTheLowestCameras) {
  const auto centres = Rings({-0.5, 0.0, 0.5, 0.9});
  EXPECT_FALSE(ObjectRegion::AroundCameras(centres, 0.0).Contains({0, 0, -0.7}));
  // Median width ~1.9: a 10 % margin moves each bound out by ~0.19.
  const ObjectRegion wide = ObjectRegion::AroundCameras(centres, 0.1);
  EXPECT_TRUE(wide.Contains({0, 0, -0.7}));
  EXPECT_FALSE(wide.Contains({0, 0, -0.95}));
}

TEST(ObjectRegion, OneRingIsFlatAndTooFewCamerasFail) {
  const ObjectRegion ring = ObjectRegion::AroundCameras(Rings({0.0}), 0.1);
  EXPECT_LT(ring.MinWidth(), 0.2 * ring.MaxWidth());  // the mesh stage's flatness test
  EXPECT_THROW(ObjectRegion::AroundCameras(Rings({0.0}, 3), 0.1), Error);
  EXPECT_TRUE(ObjectRegion().Unbounded());
  EXPECT_TRUE(ObjectRegion().Contains({1e6, -1e6, 3}));
}

}  // namespace
}  // namespace relume
