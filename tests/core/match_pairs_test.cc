#include "relume/match_pairs.h"

#include <set>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <gtest/gtest.h>

namespace relume {
namespace {

std::vector<std::string> Photos(int n) {
  std::vector<std::string> photos;
  for (int i = 0; i < n; ++i) photos.push_back(fmt::format("p{:03}.jpg", i));
  return photos;
}

TEST(MatchPairs, SequentialPairsAreColmapsWithQuadraticOverlap) {
  const auto photos = Photos(400);
  const PhotoPairs pairs = SequentialPairs(photos, 15);
  std::set<int> after_first;
  std::set<std::pair<std::string, std::string>> seen;
  for (const auto& [a, b] : pairs) {
    EXPECT_LT(a, b);
    EXPECT_TRUE(seen.insert({a, b}).second) << a << " " << b;
    if (a == "p000.jpg") after_first.insert(std::stoi(b.substr(1)));
  }
  // The next 14, then strides 16, 32, ..., 256 (2^i for i < 15 within 400 photos).
  const std::set<int> expected = {1,  2,  3,  4,  5,  6,  7,  8,   9,  10,
                                  11, 12, 13, 14, 16, 32, 64, 128, 256};
  EXPECT_EQ(after_first, expected);
  EXPECT_EQ(SequentialPairs(Photos(2), 15).size(), 1u);
  EXPECT_TRUE(SequentialPairs(Photos(1), 15).empty());
}

TEST(MatchPairs, ExhaustiveAndUnion) {
  EXPECT_EQ(ExhaustivePairs(Photos(10)).size(), 45u);
  const PhotoPairs a = {{"x", "y"}, {"y", "z"}};
  const PhotoPairs b = {{"y", "x"}, {"x", "z"}, {"z", "z"}, {"x", "z"}};
  const PhotoPairs u = UnionOfPairs(a, b);
  ASSERT_EQ(u.size(), 3u);
  EXPECT_EQ(u[2], std::make_pair(std::string("x"), std::string("z")));
}

}  // namespace
}  // namespace relume
