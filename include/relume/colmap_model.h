// COLMAP sparse models (cameras, images, points3D) in COLMAP's text and binary formats.
#pragma once

#include <cstdint>
#include <filesystem>
#include <vector>

#include <glm/glm.hpp>

#include "relume/camera.h"

namespace relume {

struct SparsePoint {
  glm::dvec3 position{0.0};
  glm::dvec3 color{0.0};  // 0..255
  double error = 0;
  int track_length = 0;
  std::vector<uint32_t> track_images;  // COLMAP image ids of the photos that observe it
};

struct ColmapModel {
  CameraSet cameras;  // one entry per registered image, intrinsics resolved
  std::vector<uint32_t> image_ids;  // COLMAP's id of each entry of `cameras` (empty when unknown)
  std::vector<SparsePoint> points;
};

// Reads a model folder holding cameras/images/points3D as .txt or .bin (text preferred when
// both exist). Camera models: SIMPLE_PINHOLE, PINHOLE, SIMPLE_RADIAL, RADIAL, OPENCV,
// FULL_OPENCV (k4..k6 must be zero); others are refused with a clear error.
ColmapModel ReadColmapModel(const std::filesystem::path& folder);
// Writes cameras.txt, images.txt and points3D.txt (one OPENCV camera per distinct intrinsics).
void WriteColmapTextModel(const std::filesystem::path& folder, const ColmapModel& model);

}  // namespace relume
