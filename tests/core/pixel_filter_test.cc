#include "relume/pixel_filter.h"

#include <gtest/gtest.h>

#include <cmath>

#include "relume/error.h"

namespace relume {
namespace {

// The window's integral from -radius to d by the midpoint rule, from its weights alone.
double IntegratedWeight(const PixelFilter& filter, double d) {
  constexpr int kSteps = 20000;
  const double a = -filter.Radius(), step = (std::min(d, double(filter.Radius())) - a) / kSteps;
  if (step <= 0) return 0.0;
  double sum = 0.0;
  for (int i = 0; i < kSteps; ++i) sum += filter.Weight(float(a + (i + 0.5) * step));
  return sum * step;
}

TEST(PixelFilter, WeightIntegratesToOneAndVanishesBeyondTheRadius) {
  for (float radius : {0.75f, 1.05f, 1.5f}) {
    const PixelFilter filter(radius);
    EXPECT_NEAR(IntegratedWeight(filter, radius), 1.0, 1e-4) << radius;
    EXPECT_EQ(filter.Weight(radius), 0.0f);
    EXPECT_EQ(filter.Weight(-radius - 0.1f), 0.0f);
    EXPECT_GT(filter.Weight(0.0f), filter.Weight(0.5f * radius));
  }
}

TEST(PixelFilter, CdfIsTheWeightsIntegral) {
  for (float radius : {0.75f, 1.05f, 2.0f}) {
    const PixelFilter filter(radius);
    EXPECT_EQ(filter.Cdf(-radius - 0.01), 0.0);
    EXPECT_EQ(filter.Cdf(radius), 1.0);
    EXPECT_NEAR(filter.Cdf(0.0), 0.5, 1e-12);
    for (double share : {-0.9, -0.5, -0.1, 0.3, 0.7}) {
      const double d = share * radius;
      EXPECT_NEAR(filter.Cdf(d), IntegratedWeight(filter, d), 1e-5) << radius << " " << d;
    }
  }
}

TEST(PixelFilter, OffsetsAreDistributedAsTheWindow) {
  const PixelFilter filter(1.05f);
  EXPECT_NEAR(filter.Offset(0.5f), 0.0f, 1e-4f);
  EXPECT_NEAR(filter.Offset(0.0f), -1.05f, 1e-3f);
  EXPECT_NEAR(filter.Offset(1.0f), 1.05f, 1e-3f);
  for (float u : {0.05f, 0.2f, 0.37f}) EXPECT_NEAR(filter.Offset(u), -filter.Offset(1 - u), 1e-4f);
  // The share of evenly spaced quantiles whose offset lies below d is the window's CDF at d.
  constexpr int kDraws = 100000;
  for (double d : {-0.6, -0.25, 0.1, 0.4, 0.8}) {
    int below = 0;
    for (int i = 0; i < kDraws; ++i) below += filter.Offset((i + 0.5f) / kDraws) < d;
    EXPECT_NEAR(double(below) / kDraws, filter.Cdf(d), 2e-3) << d;
  }
}

TEST(PixelFilter, RejectsARadiusOutOfRange) {
  EXPECT_THROW(PixelFilter(0.0f), Error);
  EXPECT_THROW(PixelFilter(std::nanf("")), Error);
  EXPECT_THROW(PixelFilter(5.0f), Error);
}

}  // namespace
}  // namespace relume
