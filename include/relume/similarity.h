// Similarity transforms x' = s·R·x + T between reconstructions: they give a COLMAP model (known
// only up to a similarity) the frame and metric scale of reference cameras, and measure how
// well one set of cameras agrees with another once the best similarity is applied.
#pragma once

#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "relume/camera.h"
#include "relume/colmap_model.h"

namespace relume {

struct Similarity {
  double scale = 1.0;
  glm::dmat3 rotation{1.0};
  glm::dvec3 translation{0.0};

  glm::dvec3 Apply(const glm::dvec3& x) const { return scale * (rotation * x) + translation; }
};

// The angle in degrees of the rotation between two world -> camera rotations (a·bᵀ): the
// rotation error of one pose against another.
double RotationAngleDeg(const glm::dmat3& a, const glm::dmat3& b);

// The least-squares similarity taking `from[i]` onto `to[i]` (Umeyama 1991, with the
// reflection guard). Needs at least three points that are not all on one line.
Similarity EstimateSimilarity(const std::vector<glm::dvec3>& from,
                              const std::vector<glm::dvec3>& to);

// The same photos seen from the frame x' = S(x): poses re-expressed, intrinsics untouched.
CameraSet TransformCameras(const CameraSet& cameras, const Similarity& s);
ColmapModel TransformModel(const ColmapModel& model, const Similarity& s);

// How far `estimate` is from `reference` after the similarity that best aligns their
// camera centres, fitted on the photos both contain. A mis-registered photo (a pose flipped to
// the far side, metres away) would bend a least-squares fit and inflate every error, so the
// fit starts from the least median of squares and is repeated without the photos whose centre
// error exceeds 5 times its median (they are still measured and listed in `outliers`).
struct CameraAlignment {
  struct PerPhoto {
    std::string image_name;
    double rotation_deg = 0;  // angle of R_est·R_refᵀ
    double center_m = 0;      // |C_est − C_ref| in the reference's units
  };
  Similarity similarity;  // estimate -> reference
  std::vector<PerPhoto> photos;
  std::vector<std::string> missing;   // in the reference, not in the estimate
  std::vector<std::string> outliers;  // left out of the final fit
  double median_rotation_deg = 0, max_rotation_deg = 0;
  double median_center_m = 0, max_center_m = 0;
};
CameraAlignment AlignCameras(const CameraSet& estimate, const CameraSet& reference);

}  // namespace relume
