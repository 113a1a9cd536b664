#include "relume/colmap_database.h"

#include <sqlite3.h>

#include <cstring>

#include "relume/error.h"

namespace relume {
namespace {

// A prepared statement, finalised on every path out.
class Statement {
 public:
  Statement(sqlite3* db, const std::filesystem::path& path, const char* sql) {
    if (sqlite3_prepare_v2(db, sql, -1, &stmt_, nullptr) != SQLITE_OK) {
      const std::string message = sqlite3_errmsg(db);
      sqlite3_finalize(stmt_);
      Fail("{}: not a COLMAP database ({})", path.string(), message);
    }
  }
  ~Statement() { sqlite3_finalize(stmt_); }
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;
  sqlite3_stmt* get() const { return stmt_; }

 private:
  sqlite3_stmt* stmt_ = nullptr;
};

}  // namespace

ColmapDatabase::ColmapDatabase(const std::filesystem::path& path) : path_(path) {
  if (!std::filesystem::is_regular_file(path)) Fail("{}: no such COLMAP database", path.string());
  if (sqlite3_open_v2(path.c_str(), &db_, SQLITE_OPEN_READONLY, nullptr) != SQLITE_OK) {
    const std::string message = db_ != nullptr ? sqlite3_errmsg(db_) : "out of memory";
    sqlite3_close(db_);
    db_ = nullptr;
    Fail("{}: cannot open the COLMAP database ({})", path.string(), message);
  }
}

ColmapDatabase::~ColmapDatabase() { sqlite3_close(db_); }

std::map<std::string, int> ColmapDatabase::ImageIds() const {
  Statement stmt(db_, path_, "SELECT image_id, name FROM images");
  std::map<std::string, int> ids;
  int rc = SQLITE_ROW;
  while ((rc = sqlite3_step(stmt.get())) == SQLITE_ROW) {
    const auto* name = reinterpret_cast<const char*>(sqlite3_column_text(stmt.get(), 1));
    ids[name != nullptr ? name : ""] = sqlite3_column_int(stmt.get(), 0);
  }
  if (rc != SQLITE_DONE) Fail("{}: reading its images: {}", path_.string(), sqlite3_errmsg(db_));
  return ids;
}

SiftDescriptors ColmapDatabase::Descriptors(int image_id) const {
  Statement stmt(db_, path_, "SELECT rows, cols, data FROM descriptors WHERE image_id = ?");
  sqlite3_bind_int(stmt.get(), 1, image_id);
  const int rc = sqlite3_step(stmt.get());
  if (rc == SQLITE_DONE) return SiftDescriptors(0, 128);
  if (rc != SQLITE_ROW) {
    Fail("{}: reading the descriptors of image {}: {}", path_.string(), image_id,
         sqlite3_errmsg(db_));
  }
  const int64_t rows = sqlite3_column_int64(stmt.get(), 0);
  const int64_t cols = sqlite3_column_int64(stmt.get(), 1);
  const void* data = sqlite3_column_blob(stmt.get(), 2);
  const int64_t bytes = sqlite3_column_bytes(stmt.get(), 2);
  if (rows < 0 || (rows > 0 && cols != 128) || bytes != rows * cols ||
      (rows > 0 && data == nullptr)) {
    Fail("{}: image {} has malformed descriptors ({} x {} in {} bytes; SIFT has 128 columns)",
         path_.string(), image_id, rows, cols, bytes);
  }
  SiftDescriptors descriptors(rows, 128);
  if (rows > 0) std::memcpy(descriptors.data(), data, static_cast<size_t>(bytes));
  return descriptors;
}

}  // namespace relume
