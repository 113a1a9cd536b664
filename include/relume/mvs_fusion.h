// Depth-map fusion: keep the depths that agree with neighbour views (the geometric
// consistency check of Schönberger et al. 2016 / Galliani et al. 2015: reproject through the
// neighbour's depth map and back), carve with the masks, keep what lies in the object region,
// and average the survivors per voxel into one oriented point cloud for surface reconstruction.
#pragma once

#include <filesystem>
#include <vector>

#include <glm/glm.hpp>

#include "relume/mvs_patchmatch.h"
#include "relume/mvs_views.h"
#include "relume/object_region.h"

namespace relume {

struct OrientedPoints {
  std::vector<glm::vec3> positions;
  std::vector<glm::vec3> normals;  // outward (towards the cameras that saw the point)
  std::vector<int> support;        // depth samples averaged into the point
  size_t size() const { return positions.size(); }
};

struct FusionOptions {
  int min_consistent = 2;  // neighbour views that must agree
  float max_reprojection_px = 1.0f;
  float max_relative_depth = 0.01f;
  float max_normal_deg = 30.0f;
  double voxel_size = 0;  // metres; 0: the median pixel footprint
  bool carve_with_masks = true;
  ObjectRegion region;  // points outside it are dropped (unbounded: none)
};

struct FusionResult {
  OrientedPoints points;
  double voxel_size = 0;
  size_t consistent_samples = 0;
  size_t carved = 0;          // seen outside a mask
  size_t outside_region = 0;  // outside options.region
};

FusionResult FuseDepthMaps(const std::vector<MvsView>& views,
                           const std::vector<DepthNormalMap>& maps, const FusionOptions& options);

// Binary PLY with x y z nx ny nz (float) and red green blue (uchar), as Poisson reads it.
void WritePointsPly(const std::filesystem::path& path, const OrientedPoints& points);

}  // namespace relume
