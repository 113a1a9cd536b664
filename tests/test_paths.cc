#include "test_paths.h"

#include <unistd.h>

namespace relume::testing {

std::filesystem::path SourceDir() { return RELUME_SOURCE_DIR; }
std::filesystem::path BinDir() { return RELUME_BIN_DIR; }
std::filesystem::path SampleShoot() { return SourceDir() / "data-samples" / "suzanne"; }

std::filesystem::path SharedDataset(const std::string& name) {
  const std::filesystem::path path = SourceDir().parent_path() / "shared" / "datasets" / name;
  return std::filesystem::exists(path) ? path : std::filesystem::path();
}

std::filesystem::path TempDir(const std::string& name) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() /
                                    ("relume-test-" + name + "-" + std::to_string(getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

}  // namespace relume::testing
