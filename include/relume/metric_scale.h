// Metric scale for a reconstruction known only up to a similarity (COLMAP's): the flash's
// inverse-square falloff (METHOD §1) needs distances in metres. Three sources, as a
// photographer has them: the focus distance each photo's EXIF records, one known
// camera-to-object distance, or reference cameras (e.g. a scaled alignment made elsewhere).
#pragma once

#include <string>
#include <vector>

#include "relume/colmap_model.h"
#include "relume/json_io.h"
#include "relume/similarity.h"

namespace relume {

struct MetricScale {
  std::string method;          // "subject_distance", "camera_distance", "reference", "none"
  Similarity transform;        // model -> metric frame (a pure scale unless "reference")
  int photos_used = 0;         // photos whose measurement entered the estimate
  double relative_spread = 0;  // median |ratio/median − 1| of the per-photo estimates

  Json ToJson() const;
};

// Per photo, the ratio of `distances_m[i]` (for model.cameras.cameras[i]; ≤ 0 = unknown) to
// the median depth of the sparse points that photo observes in the central 20 % of its frame
// (what autofocus measures); the median ratio over photos. Fails when fewer than 3 photos have
// both a distance and enough points.
MetricScale ScaleFromFocusDistances(const ColmapModel& model,
                                    const std::vector<double>& distances_m,
                                    const std::string& method);

// The similarity that aligns the model's camera centres with `reference`'s (same image names),
// which also brings the model into the reference's frame.
MetricScale ScaleFromReference(const ColmapModel& model, const CameraSet& reference);

}  // namespace relume
