#include "relume/sift_matching.h"

#include <spdlog/spdlog.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <map>
#include <mutex>

#include "relume/error.h"
#include "relume/files.h"

namespace relume {
namespace {

// Rows of the first photo per matrix product: bounds the distance block at 512 × n floats.
constexpr int kBlockRows = 512;

// The two largest dot products seen, in COLMAP's scan order (the first of equal ones wins).
struct BestTwo {
  float best = 0;
  float second = 0;
  int index = -1;
  void Update(float dot, int candidate) {
    if (dot > best) {
      second = best;
      best = dot;
      index = candidate;
    } else if (dot > second) {
      second = dot;
    }
  }
};

// COLMAP's test (FindBestMatchesOneWayBruteForce): descriptors have length 512, so the angle
// is acos(dot / 512²); the nearest must lie within max_distance and below max_ratio times the
// second nearest's angle. Same float and double arithmetic as COLMAP, so the same verdicts.
bool Accept(const BestTwo& b, const SiftMatchOptions& options) {
  if (b.index < 0) return false;
  constexpr float kDotToCosine = 1.0f / (512.0f * 512.0f);
  const float best = std::acos(std::min(kDotToCosine * b.best, 1.0f));
  if (best > options.max_distance) return false;
  const float second = std::acos(std::min(kDotToCosine * b.second, 1.0f));
  return best < options.max_ratio * second;
}

}  // namespace

void SiftMatchOptions::Check() const {
  if (!(max_ratio > 0 && max_ratio <= 1)) Fail("sift matching: max_ratio must be in (0, 1]");
  if (!(max_distance > 0 && max_distance <= M_PI)) {
    Fail("sift matching: max_distance must be in (0, pi] radians");
  }
  if (min_num_matches < 1) Fail("sift matching: min_num_matches must be at least 1");
}

std::vector<std::pair<int, int>> MatchSiftDescriptors(const SiftDescriptors& a,
                                                      const SiftDescriptors& b,
                                                      const SiftMatchOptions& options) {
  const int na = static_cast<int>(a.rows());
  const int nb = static_cast<int>(b.rows());
  std::vector<std::pair<int, int>> matches;
  if (na == 0 || nb == 0) return matches;
  // The descriptors' integer dot products (at most 255² × 128 < 2²⁴) are exact in float
  // whatever the summation order, so a float matrix product gives COLMAP's integer distances.
  const Eigen::Matrix<float, Eigen::Dynamic, 128, Eigen::RowMajor> fa = a.cast<float>();
  const Eigen::Matrix<float, Eigen::Dynamic, 128, Eigen::RowMajor> fb = b.cast<float>();
  std::vector<BestTwo> row_best(na);
  std::vector<BestTwo> col_best(options.cross_check ? nb : 0);
  Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> dots;
  for (int r0 = 0; r0 < na; r0 += kBlockRows) {
    const int rows = std::min(kBlockRows, na - r0);
    dots.noalias() = fa.middleRows(r0, rows) * fb.transpose();
    for (int i = 0; i < rows; ++i) {
      const float* row = dots.row(i).data();
      BestTwo& best = row_best[r0 + i];
      for (int j = 0; j < nb; ++j) best.Update(row[j], j);
      if (options.cross_check) {
        for (int j = 0; j < nb; ++j) col_best[j].Update(row[j], r0 + i);
      }
    }
  }
  for (int i = 0; i < na; ++i) {
    if (!Accept(row_best[i], options)) continue;
    const int j = row_best[i].index;
    if (options.cross_check && !(Accept(col_best[j], options) && col_best[j].index == i)) continue;
    matches.emplace_back(i, j);
  }
  return matches;
}

RawMatchSummary WriteRawMatches(const std::filesystem::path& database,
                                const std::vector<std::pair<std::string, std::string>>& pairs,
                                const SiftMatchOptions& options,
                                const std::filesystem::path& output, const std::string& label) {
  options.Check();
  const ColmapDatabase db(database);
  const std::map<std::string, int> ids = db.ImageIds();
  // Each photo's descriptors once (the Rodin's 400: 124 MB), read before the parallel part:
  // SQLite handles are not shared between threads here. A photo COLMAP did not extract is
  // left out of matching, as COLMAP's own matchers leave it.
  std::map<std::string, SiftDescriptors> descriptors;
  std::vector<std::string> absent;
  for (const auto& [first, second] : pairs) {
    for (const std::string* name : {&first, &second}) {
      if (descriptors.count(*name) != 0) continue;
      const auto id = ids.find(*name);
      if (id == ids.end()) absent.push_back(*name);
      descriptors.emplace(*name,
                          id == ids.end() ? SiftDescriptors(0, 128) : db.Descriptors(id->second));
    }
  }
  if (!absent.empty()) {
    spdlog::warn("{} photo(s) are not in {} and are left out of matching (first: {})",
                 absent.size(), database.string(), absent.front());
  }

  std::vector<std::string> texts(pairs.size());
  std::vector<int> counts(pairs.size(), 0);
  std::atomic<int> done{0};
  std::mutex log_mutex;
  const int n = static_cast<int>(pairs.size());
  const int report_every = std::max(1, n / 20);
  tbb::parallel_for(0, n, [&](int p) {
    const auto& [first, second] = pairs[p];
    const auto matches =
        MatchSiftDescriptors(descriptors.at(first), descriptors.at(second), options);
    counts[p] = static_cast<int>(matches.size());
    if (counts[p] >= options.min_num_matches) {
      std::string& text = texts[p];
      text.reserve(matches.size() * 12 + first.size() + second.size() + 4);
      text.append(first).append(" ").append(second).append("\n");
      for (const auto& [i, j] : matches) text += fmt::format("{} {}\n", i, j);
      text += "\n";
    }
    const int finished = ++done;
    if (finished % report_every == 0 || finished == n) {
      const std::lock_guard<std::mutex> lock(log_mutex);
      spdlog::info("  {}: [{}/{}] pairs", label, finished, n);
    }
  });

  RawMatchSummary summary;
  summary.pairs = n;
  std::string list;
  for (int p = 0; p < n; ++p) {
    if (texts[p].empty()) continue;
    ++summary.pairs_written;
    summary.matches += counts[p];
    list += texts[p];
  }
  WriteTextFileAtomic(output, list);
  return summary;
}

}  // namespace relume
