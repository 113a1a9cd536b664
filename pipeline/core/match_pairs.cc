#include "relume/match_pairs.h"

#include <algorithm>
#include <cstdlib>
#include <set>

namespace relume {

PhotoPairs ExhaustivePairs(const std::vector<std::string>& photos) {
  PhotoPairs pairs;
  for (size_t i = 0; i < photos.size(); ++i) {
    for (size_t j = i + 1; j < photos.size(); ++j) pairs.emplace_back(photos[i], photos[j]);
  }
  return pairs;
}

PhotoPairs SequentialPairs(const std::vector<std::string>& photos, int overlap) {
  const size_t n = photos.size();
  PhotoPairs pairs;
  for (size_t i = 0; i < n; ++i) {
    std::set<size_t> later;
    for (int step = 1; step < overlap; ++step) later.insert(i + size_t(step));
    for (int power = 0; power < std::min(overlap, 31); ++power)
      later.insert(i + (size_t(1) << power));
    for (const size_t j : later) {
      if (j < n) pairs.emplace_back(photos[i], photos[j]);
    }
  }
  return pairs;
}

PhotoPairs KeyframePairs(const std::vector<std::string>& photos, int overlap, int keyframe_every) {
  const int n = static_cast<int>(photos.size());
  const int k = keyframe_every > 0 ? keyframe_every : std::max(1, (n + 14) / 15);
  PhotoPairs pairs;
  for (int key = 0; key < n; key += k) {
    for (int i = 0; i < n; ++i) {
      // The sequential pass has |i − key| < overlap; a pair between two keyframes is listed once.
      if (std::abs(i - key) <= overlap || (i % k == 0 && i < key)) continue;
      pairs.emplace_back(photos[size_t(key)], photos[size_t(i)]);
    }
  }
  return pairs;
}

PhotoPairs UnionOfPairs(const PhotoPairs& first, const PhotoPairs& second) {
  std::set<std::pair<std::string, std::string>> seen;
  auto key = [](const std::pair<std::string, std::string>& p) {
    return p.first < p.second ? p : std::make_pair(p.second, p.first);
  };
  PhotoPairs pairs;
  for (const PhotoPairs* list : {&first, &second}) {
    for (const auto& pair : *list) {
      if (pair.first != pair.second && seen.insert(key(pair)).second) pairs.push_back(pair);
    }
  }
  return pairs;
}

}  // namespace relume
