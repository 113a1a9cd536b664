// The photos as multi-view stereo sees them: undistorted pinhole grey images at a working
// resolution, their masks, a depth range and the neighbour views each one is matched against.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "relume/camera.h"
#include "relume/colmap_model.h"
#include "relume/shoot.h"

namespace relume {

struct MvsView {
  std::string name;
  int width = 0, height = 0;
  double fx = 0, fy = 0, cx = 0, cy = 0;  // pinhole (undistorted), at the working resolution
  glm::dmat3 R{1.0};
  glm::dvec3 t{0.0};
  std::vector<float> gray;    // row-major, encoded (sRGB) luminance in [0,1]
  std::vector<uint8_t> mask;  // 1 = object; empty when the shoot has no masks
  double depth_min = 0, depth_max = 0;
  std::vector<int> neighbours;  // indices into the view list, best first

  glm::dvec3 Center() const { return -glm::transpose(R) * t; }
  bool InMask(int x, int y) const { return mask.empty() || mask[size_t(y) * width + x] != 0; }
  // Bilinear grey value at a continuous position (pixel centres at +0.5); -1 outside.
  float Sample(float x, float y) const;
  // Camera-frame point of pixel (x, y) (integer pixel, centre) at depth z.
  glm::dvec3 Unproject(double px, double py, double z) const {
    return {(px - cx) / fx * z, (py - cy) / fy * z, z};
  }
  glm::dvec3 ToWorld(const glm::dvec3& cam) const { return glm::transpose(R) * (cam - t); }
  // A world point's continuous pixel position and camera depth; false when it is behind the
  // camera or outside the frame.
  bool Project(const glm::dvec3& X, glm::dvec2* px, double* z) const {
    const glm::dvec3 c = R * X + t;
    if (c.z <= 0) return false;
    *px = {fx * c.x / c.z + cx, fy * c.y / c.z + cy};
    *z = c.z;
    return px->x >= 0 && px->y >= 0 && px->x < width && px->y < height;
  }
};

struct MvsViewOptions {
  int max_image_size = 640;  // longer side at most this many pixels (0: full size)
  int num_neighbours = 5;
  double min_angle_deg = 4;  // triangulation angle range for neighbour views
  double max_angle_deg = 45;
  // 0: every photo; else this many, evenly spread over the sorted names. PatchMatch costs ~5 s
  // a 640-pixel view on 2 cores without masks: 100 views of a 400-photo shoot take 8 minutes.
  int max_views = 100;
};

// Loads, undistorts and resizes the photos that have a camera, with their masks (dilated by
// a pixel so edge pixels are not lost). The depth range of each view comes from the sparse
// points it sees when there are any, otherwise from the point nearest to all optical axes.
std::vector<MvsView> LoadMvsViews(const Shoot& shoot, const CameraSet& cameras,
                                  const std::vector<SparsePoint>& points,
                                  const MvsViewOptions& options);

// Chooses each view's neighbours (best first, at most options.num_neighbours): the views that
// see most of its footprint (a grid of its pixels at `depths[i]`, the typical depth of what
// view i shows, inside its mask when it has one) at a triangulation angle within
// [min_angle_deg, max_angle_deg] and from a similar distance. LoadMvsViews calls it.
void ChooseNeighbours(std::vector<MvsView>& views, const std::vector<double>& depths,
                      const MvsViewOptions& options);

// The point closest (least squares) to every camera's optical axis: where the object is.
glm::dvec3 ViewsFocus(const std::vector<MvsView>& views);

}  // namespace relume
