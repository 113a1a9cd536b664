// The grid's nearest neighbours against a brute-force search, with and without a predicate and
// a distance limit, for queries inside and outside the points' box.
#include "relume/point_grid.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>

namespace relume {
namespace {

std::vector<uint32_t> BruteForce(const std::vector<glm::vec3>& points, const glm::vec3& q, size_t k,
                                 float max_distance, bool odd_only) {
  std::vector<std::pair<float, uint32_t>> all;
  for (uint32_t i = 0; i < points.size(); ++i) {
    const float d = glm::length(points[i] - q);
    if (d <= max_distance && (!odd_only || i % 2 == 1)) all.push_back({d, i});
  }
  std::sort(all.begin(), all.end());
  std::vector<uint32_t> out;
  for (size_t i = 0; i < std::min(k, all.size()); ++i) out.push_back(all[i].second);
  return out;
}

TEST(PointGrid, NearestAgreesWithBruteForce) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  // Points on a sphere's surface (as texels are), the queries anywhere around it.
  std::vector<glm::vec3> points;
  for (int i = 0; i < 3000; ++i) {
    points.push_back(0.1f * glm::normalize(glm::vec3(u(rng), u(rng), u(rng))));
  }
  const PointGrid grid(points, 0.004f);
  for (int q = 0; q < 200; ++q) {
    const glm::vec3 query = 0.15f * glm::vec3(u(rng), u(rng), u(rng));
    EXPECT_EQ(grid.Nearest(query, 8),
              BruteForce(points, query, 8, std::numeric_limits<float>::infinity(), false));
    EXPECT_EQ(grid.Nearest(query, 5, 0.03f, [](uint32_t i) { return i % 2 == 1; }),
              BruteForce(points, query, 5, 0.03f, true));
  }
}

TEST(PointGrid, EmptyAndDegenerateInputs) {
  const std::vector<glm::vec3> none;
  EXPECT_TRUE(PointGrid(none, 1.0f).Nearest(glm::vec3(0.0f), 3).empty());
  const std::vector<glm::vec3> same(5, glm::vec3(1.0f, 2.0f, 3.0f));  // a box of size 0
  const PointGrid grid(same, 0.0f);
  EXPECT_EQ(grid.Nearest(glm::vec3(0.0f), 3).size(), 3u);
  EXPECT_TRUE(grid.Nearest(glm::vec3(0.0f), 0).empty());
  EXPECT_TRUE(grid.Nearest(glm::vec3(0.0f), 3, 1.0f).empty());  // all 3.7 away
}

}  // namespace
}  // namespace relume
