// SIFT descriptor matching for the features COLMAP extracted, done in relume. COLMAP 3.8's CPU
// matcher takes each descriptor distance as its own dot product (0.1–0.2 s of CPU for a pair of
// the Rodin's 2,400-feature photos here, two thirds of its sfm); the same distances as blocked
// matrix products are several times faster. The rule is COLMAP's, so the matches are the same:
// the nearest neighbour by descriptor angle, under a distance cap and Lowe's ratio, kept only
// when mutual. COLMAP then verifies them (`matches_importer --match_type raw`).
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "relume/colmap_database.h"

namespace relume {

struct SiftMatchOptions {
  double max_ratio = 0.8;     // nearest / second-nearest angle (COLMAP's SiftMatching.max_ratio)
  double max_distance = 0.7;  // radians between descriptors (SiftMatching.max_distance)
  bool cross_check = true;    // keep only mutual nearest neighbours
  // A pair with fewer matches is not written: verification needs as many inliers
  // (SiftMatching.min_num_inliers).
  int min_num_matches = 15;
  void Check() const;
};

// Feature index pairs (row of `a`, row of `b`), ascending in the row of `a`.
std::vector<std::pair<int, int>> MatchSiftDescriptors(const SiftDescriptors& a,
                                                      const SiftDescriptors& b,
                                                      const SiftMatchOptions& options);

struct RawMatchSummary {
  int pairs = 0;          // pairs asked for
  int pairs_written = 0;  // with at least min_num_matches matches
  int64_t matches = 0;    // in the pairs written
};

// Matches each pair of photos (names as in the database) with the descriptors of a COLMAP
// database and writes them as COLMAP's raw match list ("a.jpg b.jpg", one "i j" line per
// match, a blank line), atomically, for `colmap matches_importer --match_type raw`. Parallel
// over pairs; shows progress under `label`. A photo the database lacks is left out, with a
// warning; a missing or malformed database fails, naming it.
RawMatchSummary WriteRawMatches(const std::filesystem::path& database,
                                const std::vector<std::pair<std::string, std::string>>& pairs,
                                const SiftMatchOptions& options,
                                const std::filesystem::path& output, const std::string& label);

}  // namespace relume
