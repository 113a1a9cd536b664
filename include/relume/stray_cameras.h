// Registered poses that cannot belong to a walk around one object. COLMAP can register a
// photo with few matches into a wrong pose: one of the Rodin's 400 came out flipped, 18 units
// from where Metashape places it. Such a photo would be projected onto a surface it never saw.
#pragma once

#include <string>
#include <vector>

#include "relume/colmap_model.h"

namespace relume {

struct StrayCameraOptions {
  // A camera farther from the sparse points' centre (their per-axis median) than this many
  // times the median camera's distance is a stray (0: no distance test). Lenient, since a
  // shoot may mix close-ups with overviews.
  double max_distance_ratio = 10;
  // A camera whose optical axis points more than this far from the points' centre is a stray.
  double max_axis_angle_deg = 90;
  // A photo turned more than this from both of its neighbours in the shooting order, while
  // they agree within half of it, is a stray (0: no sequence test). A photographer walking
  // round turns the camera a few degrees between shots (the Rodin's Metashape poses: median
  // 6.7°, at most 67°); a wrongly registered photo is often flipped (the Rodin's: 177°).
  // Applied only to a shoot whose name order is a walk: median step below a quarter of this.
  double max_sequence_turn_deg = 120;
  void Check() const;
};

// The image names of the model's stray cameras, in the model's order. The shooting order is
// the image names' (runs of digits compared as numbers: IMG_9 before IMG_10). A model with fewer
// than 3 cameras or no points has none.
std::vector<std::string> FindStrayCameras(const ColmapModel& model,
                                          const StrayCameraOptions& options);

// The model without these photos: their cameras, and their observations in the points'
// tracks; points left with fewer than 2 observations go too.
ColmapModel WithoutPhotos(const ColmapModel& model, const std::vector<std::string>& names);

}  // namespace relume
