// Screened Poisson surface reconstruction (Kazhdan & Hoppe 2013) of an oriented point cloud,
// by running COLMAP's `poisson_mesher` (PoissonRecon and its density trimmer, CPU only).
#pragma once

#include <filesystem>
#include <string>

#include "relume/mesh.h"

namespace relume {

struct PoissonOptions {
  std::string colmap = "colmap";  // a name searched in PATH, or a path
  int depth = 9;                  // octree depth: cell = bounding box / 2^depth
  // Drop faces whose sample density (an octree level, at most `depth`) is below this; < 0:
  // depth - 3, COLMAP's default ratio (trim 10 at depth 13).
  double trim = -1;
  double point_weight = 1;  // screening weight
  // One thread by default: PoissonRecon's OpenMP threads spin while waiting, which on a
  // shared two-core machine costs more than a second thread gains.
  int num_threads = 1;
  // The density trim COLMAP is given: `trim`, or depth - 3 when it is < 0.
  double DensityTrim() const { return trim < 0 ? depth - 3.0 : trim; }
};

// Reconstructs `points_ply` (x y z nx ny nz) into a mesh; the log goes to `log_path`. Throws
// relume::Error naming the command and the log's last lines when COLMAP fails.
Mesh PoissonReconstruct(const std::filesystem::path& points_ply,
                        const std::filesystem::path& mesh_ply,
                        const std::filesystem::path& log_path, const PoissonOptions& options);

}  // namespace relume
