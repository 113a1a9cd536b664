#include "relume/sift_matching.h"

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <set>
#include <sstream>
#include <string>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "relume/colmap_database.h"
#include "relume/error.h"
#include "test_paths.h"

namespace relume {
namespace {

namespace fs = std::filesystem;
using Matches = std::set<std::pair<int, int>>;

// SIFT-like rows: non-negative, unit length scaled to 512, clamped to a byte, as COLMAP stores.
SiftDescriptors FromFloats(const Eigen::MatrixXf& rows) {
  SiftDescriptors d(rows.rows(), 128);
  for (int i = 0; i < rows.rows(); ++i) {
    const Eigen::VectorXf unit = rows.row(i).cwiseMax(0.0f).normalized() * 512.0f;
    for (int k = 0; k < 128; ++k) d(i, k) = uint8_t(std::min(255.0f, std::round(unit[k])));
  }
  return d;
}

Eigen::MatrixXf RandomRows(int n, std::mt19937* rng) {
  std::gamma_distribution<float> g(0.5f, 1.0f);  // sparse-ish, like gradient histograms
  Eigen::MatrixXf m(n, 128);
  for (int i = 0; i < n; ++i) {
    for (int k = 0; k < 128; ++k) m(i, k) = g(*rng);
  }
  return m;
}

// COLMAP's brute-force rule written out pair by pair, in integers (FindBestMatchesBruteForce).
Matches Reference(const SiftDescriptors& a, const SiftDescriptors& b, double ratio,
                  double max_distance) {
  auto one_way = [&](const SiftDescriptors& x, const SiftDescriptors& y) {
    std::vector<int> best_of(x.rows(), -1);
    for (int i = 0; i < x.rows(); ++i) {
      int best = 0, second = 0, index = -1;
      for (int j = 0; j < y.rows(); ++j) {
        const int dot = x.row(i).cast<int>().dot(y.row(j).cast<int>());
        if (dot > best) {
          second = best;
          best = dot;
          index = j;
        } else if (dot > second) {
          second = dot;
        }
      }
      const float norm = 1.0f / (512.0f * 512.0f);
      const float d1 = std::acos(std::min(norm * best, 1.0f));
      const float d2 = std::acos(std::min(norm * second, 1.0f));
      if (index >= 0 && d1 <= max_distance && d1 < ratio * d2) best_of[i] = index;
    }
    return best_of;
  };
  const auto ab = one_way(a, b), ba = one_way(b, a);
  Matches m;
  for (int i = 0; i < a.rows(); ++i) {
    if (ab[i] >= 0 && ba[ab[i]] == i) m.insert({i, ab[i]});
  }
  return m;
}

TEST(MatchSiftDescriptors, AreColmapsBruteForceMatches) {
  std::mt19937 rng(7);
  // b: a's first 300 rows shuffled, with noise, among 900 rows of others; 1,100 rows of `a`
  // cross the 512-row blocks of the matrix product.
  const Eigen::MatrixXf base = RandomRows(1100, &rng);
  std::vector<int> order(300);
  for (int i = 0; i < 300; ++i) order[i] = i;
  std::shuffle(order.begin(), order.end(), rng);
  Eigen::MatrixXf other = RandomRows(1200, &rng);
  std::normal_distribution<float> noise(0.0f, 0.15f);
  for (int i = 0; i < 300; ++i) {
    for (int k = 0; k < 128; ++k) other(order[i], k) = base(i, k) + noise(rng);
  }
  const SiftDescriptors a = FromFloats(base), b = FromFloats(other);
  const auto matches = MatchSiftDescriptors(a, b, SiftMatchOptions{});
  const Matches got(matches.begin(), matches.end());
  EXPECT_EQ(got, Reference(a, b, 0.8, 0.7));
  int right = 0;
  for (const auto& [i, j] : got) right += i < 300 && order[i] == j;
  EXPECT_GT(right, 280);                   // the shuffled copies are found
  EXPECT_LT(int(got.size()) - right, 10);  // and little else
  for (size_t k = 1; k < matches.size(); ++k) EXPECT_LT(matches[k - 1].first, matches[k].first);
}

TEST(MatchSiftDescriptors, RatioDistanceAndCrossCheckReject) {
  std::mt19937 rng(3);
  const Eigen::MatrixXf x = RandomRows(1, &rng);
  // Two copies of the query: the nearest is no nearer than the second (the ratio test).
  Eigen::MatrixXf copies(2, 128);
  copies.row(0) = x.row(0);
  copies.row(1) = x.row(0) * 1.01f;
  EXPECT_TRUE(MatchSiftDescriptors(FromFloats(x), FromFloats(copies), SiftMatchOptions{}).empty());
  // A spike about 85° from a random row: beyond the distance cap, unless it is lifted.
  Eigen::MatrixXf spike = Eigen::MatrixXf::Zero(1, 128);
  spike(0, 5) = 1;
  const SiftDescriptors a = FromFloats(spike), b = FromFloats(RandomRows(1, &rng));
  EXPECT_TRUE(MatchSiftDescriptors(a, b, SiftMatchOptions{}).empty());
  SiftMatchOptions lax;
  lax.max_ratio = 1.0;
  lax.max_distance = M_PI;
  EXPECT_EQ(MatchSiftDescriptors(a, b, lax).size(), 1u);
  // Two queries whose nearest is the same row: only the nearer is mutual.
  const SiftDescriptors single = FromFloats(x);
  SiftDescriptors twice(2, 128);
  twice.row(0) = single.row(0);
  Eigen::MatrixXf nudged = x;
  nudged(0, 0) += 0.3f * x.row(0).maxCoeff();
  twice.row(1) = FromFloats(nudged).row(0);
  EXPECT_EQ(MatchSiftDescriptors(twice, single, lax).size(), 1u);
  lax.cross_check = false;
  EXPECT_EQ(MatchSiftDescriptors(twice, single, lax).size(), 2u);
  EXPECT_TRUE(MatchSiftDescriptors(SiftDescriptors(0, 128), b, SiftMatchOptions{}).empty());
  SiftMatchOptions bad;
  bad.max_ratio = 0;
  EXPECT_THROW(bad.Check(), Error);
}

// COLMAP extracts the sample shoot's features; relume reads them and writes a raw match list
// that COLMAP's matches_importer verifies.
TEST(WriteRawMatches, ReadsColmapsDatabaseAndWritesWhatColmapImports) {
  if (std::system("colmap help > /dev/null 2>&1") != 0) GTEST_SKIP() << "colmap not installed";
  const fs::path dir = testing::TempDir("raw-matches");
  const fs::path images = testing::SampleShoot() / "shoot" / "images";
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(images)) names.push_back(e.path().filename());
  std::sort(names.begin(), names.end());
  names.resize(3);
  std::ofstream(dir / "list.txt") << names[0] << "\n" << names[1] << "\n" << names[2] << "\n";
  const fs::path database = dir / "database.db";
  const std::string extract = fmt::format(
      "colmap feature_extractor --database_path '{}' --image_path '{}' --image_list_path '{}' "
      "--SiftExtraction.use_gpu 0 --SiftExtraction.num_threads 2 > '{}' 2>&1",
      database.string(), images.string(), (dir / "list.txt").string(),
      (dir / "extract.log").string());
  ASSERT_EQ(std::system(extract.c_str()), 0);

  const ColmapDatabase db(database);
  const auto ids = db.ImageIds();
  ASSERT_EQ(ids.size(), 3u);
  const SiftDescriptors first = db.Descriptors(ids.at(names[0]));
  ASSERT_GT(first.rows(), 50);
  EXPECT_EQ(db.Descriptors(12345).rows(), 0);  // no such image: no features

  const fs::path raw = dir / "raw.txt";
  const RawMatchSummary summary =
      WriteRawMatches(database, {{names[0], names[1]}, {names[0], names[2]}, {names[1], names[2]}},
                      SiftMatchOptions{}, raw, "test");
  EXPECT_EQ(summary.pairs, 3);
  EXPECT_GE(summary.pairs_written, 1);  // neighbours in a turntable walk share features
  std::ifstream in(raw);
  std::string line;
  int pairs = 0, lines = 0;
  bool header = true;
  while (std::getline(in, line)) {
    if (line.empty()) {
      header = true;
      continue;
    }
    std::istringstream words(line);
    std::string u, v;
    words >> u >> v;
    if (header) {
      ++pairs;
      header = false;
      EXPECT_NE(std::find(names.begin(), names.end(), u), names.end()) << line;
    } else {
      ++lines;
      EXPECT_LT(std::stoi(u), first.rows() * 10) << line;
    }
  }
  EXPECT_EQ(pairs, summary.pairs_written);
  EXPECT_EQ(lines, summary.matches);
  const std::string verify = fmt::format(
      "colmap matches_importer --database_path '{}' --match_list_path '{}' --match_type raw "
      "--SiftMatching.use_gpu 0 > '{}' 2>&1",
      database.string(), raw.string(), (dir / "verify.log").string());
  EXPECT_EQ(std::system(verify.c_str()), 0);

  // A photo the database lacks is left out (COLMAP extracted nothing of it); a file that is
  // not a database is named.
  const RawMatchSummary absent =
      WriteRawMatches(database, {{names[0], "nothere.png"}}, SiftMatchOptions{}, raw, "test");
  EXPECT_EQ(absent.pairs, 1);
  EXPECT_EQ(absent.pairs_written, 0);
  EXPECT_EQ(fs::file_size(raw), 0u);
  std::ofstream(dir / "junk.db") << "not sqlite";
  try {
    ColmapDatabase junk(dir / "junk.db");
    junk.ImageIds();
    ADD_FAILURE() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("junk.db"), std::string::npos) << e.what();
  }
  EXPECT_THROW(ColmapDatabase(dir / "missing.db"), Error);
}

}  // namespace
}  // namespace relume
