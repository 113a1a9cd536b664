// A small shoot of its own for tests that edit it: every `step`-th photo (and mask) of the
// suzanne sample with its shoot.json, the truth cameras and mesh beside them, and a
// relume.toml that imports those (relative paths) at a small atlas resolution.
#pragma once

#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

#include "relume/files.h"
#include "stage_runner.h"

namespace relume::testing {

inline std::filesystem::path CopyShoot(const std::filesystem::path& dir, int step, int resolution,
                                       const std::string& extra_toml = "") {
  namespace fs = std::filesystem;
  const fs::path from = Suzanne();
  fs::create_directories(dir / "images");
  fs::create_directories(dir / "masks");
  std::vector<fs::path> photos;
  for (const auto& entry : fs::directory_iterator(from / "shoot" / "images")) {
    photos.push_back(entry.path());
  }
  std::sort(photos.begin(), photos.end());
  for (size_t k = 0; k < photos.size(); k += size_t(step)) {
    fs::copy_file(photos[k], dir / "images" / photos[k].filename());
    const fs::path mask = from / "shoot" / "masks" / (photos[k].stem().string() + ".png");
    if (fs::exists(mask)) fs::copy_file(mask, dir / "masks" / mask.filename());
  }
  fs::copy_file(from / "shoot" / "shoot.json", dir / "shoot.json");
  fs::copy_file(from / "truth" / "cameras.json", dir / "cameras.json");
  fs::copy_file(from / "truth" / "mesh.obj", dir / "mesh.obj");
  WriteTextFileAtomic(dir / "relume.toml",
                      "[sfm]\nimport-cameras = \"cameras.json\"\n\n[mesh]\n"
                      "import-mesh = \"mesh.obj\"\n\n[separate]\nresolution = " +
                          std::to_string(resolution) + "\n" + extra_toml);
  return dir;
}

}  // namespace relume::testing
