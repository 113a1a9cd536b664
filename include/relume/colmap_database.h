// Read access to a COLMAP database (SQLite): the photos and their SIFT descriptors. The schema's
// `images(image_id, name, ...)` and `descriptors(image_id, rows, cols, data)` tables are the
// same in COLMAP 3.x and 4.x.
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <string>

#include <Eigen/Core>

struct sqlite3;

namespace relume {

// One row per feature, COLMAP's unsigned-byte descriptors (unit length scaled to 512).
using SiftDescriptors = Eigen::Matrix<uint8_t, Eigen::Dynamic, 128, Eigen::RowMajor>;

class ColmapDatabase {
 public:
  // Opens read-only; fails naming the file when it is missing or not a COLMAP database.
  explicit ColmapDatabase(const std::filesystem::path& path);
  ~ColmapDatabase();
  ColmapDatabase(const ColmapDatabase&) = delete;
  ColmapDatabase& operator=(const ColmapDatabase&) = delete;

  // Image name (relative to COLMAP's image path) -> image_id.
  std::map<std::string, int> ImageIds() const;
  // The photo's descriptors (no rows when it has none); fails on a malformed blob.
  SiftDescriptors Descriptors(int image_id) const;

  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
  sqlite3* db_ = nullptr;
};

}  // namespace relume
