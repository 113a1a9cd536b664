#include "relume/stray_cameras.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <numeric>
#include <set>
#include <unordered_set>
#include <utility>

#include "relume/error.h"
#include "relume/similarity.h"
#include "relume/statistics.h"

namespace relume {
namespace {

// Image names in shooting order: runs of digits compare as numbers, so IMG_9 comes before
// IMG_10 whether or not the camera pads its counter.
bool NaturalLess(const std::string& a, const std::string& b) {
  size_t i = 0, j = 0;
  while (i < a.size() && j < b.size()) {
    if (std::isdigit(static_cast<unsigned char>(a[i])) &&
        std::isdigit(static_cast<unsigned char>(b[j]))) {
      size_t ie = i, je = j;
      while (ie < a.size() && std::isdigit(static_cast<unsigned char>(a[ie]))) ++ie;
      while (je < b.size() && std::isdigit(static_cast<unsigned char>(b[je]))) ++je;
      const std::string da = a.substr(i, ie - i), db = b.substr(j, je - j);
      const size_t za = da.find_first_not_of('0'), zb = db.find_first_not_of('0');
      const std::string na = za == std::string::npos ? "" : da.substr(za);
      const std::string nb = zb == std::string::npos ? "" : db.substr(zb);
      if (na.size() != nb.size()) return na.size() < nb.size();
      if (na != nb) return na < nb;
      i = ie;
      j = je;
    } else {
      if (a[i] != b[j]) return a[i] < b[j];
      ++i;
      ++j;
    }
  }
  return a.size() - i < b.size() - j || (a.size() - i == b.size() - j && a < b);
}

// Photos turned far from both neighbours in the shooting order, while those agree: one bad
// registration in a walk round the object. Nothing when the order is not a walk.
std::set<size_t> SequenceOutliers(const std::vector<Camera>& cameras, double max_turn_deg) {
  if (max_turn_deg <= 0 || cameras.size() < 5) return {};
  std::vector<size_t> order(cameras.size());
  std::iota(order.begin(), order.end(), size_t{0});
  std::sort(order.begin(), order.end(), [&](size_t a, size_t b) {
    return NaturalLess(cameras[a].image_name, cameras[b].image_name);
  });
  std::vector<double> steps;
  for (size_t k = 0; k + 1 < order.size(); ++k) {
    steps.push_back(RotationAngleDeg(cameras[order[k]].R, cameras[order[k + 1]].R));
  }
  if (Median(steps) > max_turn_deg / 4) return {};
  std::set<size_t> outliers;
  for (size_t k = 1; k + 1 < order.size(); ++k) {
    const Camera& before = cameras[order[k - 1]];
    const Camera& after = cameras[order[k + 1]];
    if (steps[k - 1] > max_turn_deg && steps[k] > max_turn_deg &&
        RotationAngleDeg(before.R, after.R) <= max_turn_deg / 2) {
      outliers.insert(order[k]);
    }
  }
  return outliers;
}

}  // namespace

void StrayCameraOptions::Check() const {
  if (!(max_distance_ratio == 0 || max_distance_ratio > 1)) {
    Fail("stray cameras: the distance ratio must be 0 (off) or above 1, not {}",
         max_distance_ratio);
  }
  if (!(max_axis_angle_deg > 0 && max_axis_angle_deg <= 180)) {
    Fail("stray cameras: the axis angle must be in (0, 180] degrees, not {}", max_axis_angle_deg);
  }
  if (!(max_sequence_turn_deg >= 0 && max_sequence_turn_deg <= 180)) {
    Fail("stray cameras: the sequence turn must be 0 (off) or in (0, 180] degrees, not {}",
         max_sequence_turn_deg);
  }
}

std::vector<std::string> FindStrayCameras(const ColmapModel& model,
                                          const StrayCameraOptions& options) {
  options.Check();
  const std::vector<Camera>& cameras = model.cameras.cameras;
  if (cameras.size() < 3 || model.points.empty()) return {};
  // The per-axis median of the points: the object, or the middle of the room around it;
  // either way where a photographer walking around the object points the camera.
  std::vector<double> xs, ys, zs;
  xs.reserve(model.points.size());
  ys.reserve(model.points.size());
  zs.reserve(model.points.size());
  for (const SparsePoint& p : model.points) {
    xs.push_back(p.position.x);
    ys.push_back(p.position.y);
    zs.push_back(p.position.z);
  }
  const glm::dvec3 centre(Median(std::move(xs)), Median(std::move(ys)), Median(std::move(zs)));
  std::vector<double> distances;
  distances.reserve(cameras.size());
  for (const Camera& c : cameras) distances.push_back(glm::length(c.Center() - centre));
  const double typical = Median(distances);
  const double cos_max = std::cos(options.max_axis_angle_deg * M_PI / 180);
  const std::set<size_t> turned = SequenceOutliers(cameras, options.max_sequence_turn_deg);
  std::vector<std::string> strays;
  for (size_t i = 0; i < cameras.size(); ++i) {
    const bool far =
        options.max_distance_ratio > 0 && distances[i] > options.max_distance_ratio * typical;
    const glm::dvec3 to_centre = centre - cameras[i].Center();
    const bool away = glm::length(to_centre) > 0 &&
                      glm::dot(cameras[i].Forward(), glm::normalize(to_centre)) < cos_max;
    if (far || away || turned.count(i) != 0) strays.push_back(cameras[i].image_name);
  }
  return strays;
}

ColmapModel WithoutPhotos(const ColmapModel& model, const std::vector<std::string>& names) {
  const std::set<std::string> gone(names.begin(), names.end());
  ColmapModel result;
  std::unordered_set<uint32_t> gone_ids;
  for (size_t i = 0; i < model.cameras.cameras.size(); ++i) {
    const Camera& camera = model.cameras.cameras[i];
    const bool has_id = i < model.image_ids.size();
    if (gone.count(camera.image_name) != 0) {
      if (has_id) gone_ids.insert(model.image_ids[i]);
      continue;
    }
    result.cameras.cameras.push_back(camera);
    if (has_id) result.image_ids.push_back(model.image_ids[i]);
  }
  for (const SparsePoint& point : model.points) {
    SparsePoint kept = point;
    kept.track_images.clear();
    for (uint32_t id : point.track_images) {
      if (gone_ids.count(id) == 0) kept.track_images.push_back(id);
    }
    if (!point.track_images.empty() && kept.track_images.size() < 2) continue;
    kept.track_length = point.track_images.empty() ? point.track_length
                                                   : static_cast<int>(kept.track_images.size());
    result.points.push_back(kept);
  }
  return result;
}

}  // namespace relume
