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
  // Visibility: a point must be the front-most fused surface in at least one view, and in
  // this share of the views that face it (0: no check). Polished metal mirrors its
  // surroundings consistently across neighbouring views, and the mirrored scene fuses into
  // phantom points behind the real surface: hidden from most views, seen only through the
  // gaps where the highlight left the real surface without depth.
  double min_visible_fraction = 0.4;
  // How far behind the front-most point a point may lie and still count as visible there, in
  // voxels (the fused surface's own thickness).
  double visibility_tolerance_voxels = 3;
  double max_view_angle_deg = 60;  // views that face a point: within this of its normal
};

struct FusionResult {
  OrientedPoints points;
  double voxel_size = 0;
  size_t consistent_samples = 0;
  size_t carved = 0;          // seen outside a mask
  size_t outside_region = 0;  // outside options.region
  size_t hidden = 0;          // failed the visibility check (options.min_visible_fraction)
};

FusionResult FuseDepthMaps(const std::vector<MvsView>& views,
                           const std::vector<DepthNormalMap>& maps, const FusionOptions& options);

struct PointVisibility {
  int visible = 0;  // facing views in which the point is the front-most fused surface
  int facing = 0;   // views that see the point's side of the surface, occluded or not
};

// For each point, in how many views it is the front-most of `points` (within `tolerance`
// metres of the nearest point splatted onto that pixel, or of the depth its own surface's
// splats span in a view whose pixel is wider than a voxel), among the views facing it. Points
// are splatted as squares of their voxel's projected size, at least 3 pixels across, so a
// surface leaves no gaps for what lies behind it to show through.
std::vector<PointVisibility> CountVisibleViews(const std::vector<MvsView>& views,
                                               const OrientedPoints& points, double voxel_size,
                                               double tolerance, double max_view_angle_deg);

// Binary PLY with x y z nx ny nz (float) and red green blue (uchar), as Poisson reads it.
void WritePointsPly(const std::filesystem::path& path, const OrientedPoints& points);

}  // namespace relume
