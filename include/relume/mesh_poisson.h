// Screened Poisson surface reconstruction (Kazhdan & Hoppe 2013) of an oriented point cloud,
// by running COLMAP's `poisson_mesher` (PoissonRecon and its density trimmer, CPU only).
#pragma once

#include <filesystem>
#include <string>

#include "relume/mesh.h"

namespace relume {

struct PoissonOptions {
  std::string colmap = "colmap";  // a name searched in PATH, or a path
  int depth = 10;                 // octree depth: cell = bounding box / 2^depth
  double trim = 7;                // drop faces whose sample density is below this level
  double point_weight = 1;        // screening weight
  int num_threads = -1;
};

// Reconstructs `points_ply` (x y z nx ny nz) into a mesh; the log goes to `log_path`. Throws
// relume::Error naming the command and the log's last lines when COLMAP fails.
Mesh PoissonReconstruct(const std::filesystem::path& points_ply,
                        const std::filesystem::path& mesh_ply,
                        const std::filesystem::path& log_path, const PoissonOptions& options);

}  // namespace relume
