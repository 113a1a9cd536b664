#include "relume/metric_scale.h"

#include <algorithm>
#include <cmath>
#include <unordered_map>

#include "relume/error.h"
#include "relume/statistics.h"

namespace relume {
namespace {

double RelativeSpread(const std::vector<double>& values, double median) {
  std::vector<double> deviations;
  deviations.reserve(values.size());
  for (double v : values) deviations.push_back(std::abs(v / median - 1.0));
  return Median(deviations);
}

// Depths of the points a photo observes that project inside the central `fraction` of its
// frame (a box fraction·W × fraction·H about the principal point's image centre).
std::vector<double> CentralDepths(const Camera& camera, const std::vector<const SparsePoint*>& seen,
                                  double fraction) {
  const Intrinsics& in = camera.intrinsics;
  const double half_w = 0.5 * fraction * in.width, half_h = 0.5 * fraction * in.height;
  std::vector<double> depths;
  for (const SparsePoint* p : seen) {
    glm::dvec2 pixel;
    double depth = 0;
    if (!camera.Project(p->position, &pixel, &depth)) continue;
    if (std::abs(pixel.x - 0.5 * in.width) <= half_w &&
        std::abs(pixel.y - 0.5 * in.height) <= half_h) {
      depths.push_back(depth);
    }
  }
  return depths;
}

}  // namespace

Json MetricScale::ToJson() const {
  return {{"method", method},
          {"metres_per_model_unit", transform.scale},
          {"photos_used", photos_used},
          {"relative_spread", relative_spread}};
}

MetricScale ScaleFromFocusDistances(const ColmapModel& model,
                                    const std::vector<double>& distances_m,
                                    const std::string& method) {
  const auto& cameras = model.cameras.cameras;
  if (distances_m.size() != cameras.size()) {
    Fail("metric scale: {} distances for {} cameras", distances_m.size(), cameras.size());
  }
  if (model.image_ids.size() != cameras.size()) {
    Fail(
        "metric scale: the sparse model has no image ids, so it cannot tell which points each "
        "photo sees");
  }
  std::unordered_map<uint32_t, size_t> index_of;
  for (size_t i = 0; i < cameras.size(); ++i) index_of[model.image_ids[i]] = i;
  std::vector<std::vector<const SparsePoint*>> seen(cameras.size());
  for (const SparsePoint& p : model.points) {
    for (uint32_t id : p.track_images) {
      const auto it = index_of.find(id);
      if (it != index_of.end()) seen[it->second].push_back(&p);
    }
  }
  constexpr size_t kMinPoints = 8;
  std::vector<double> ratios;
  for (size_t i = 0; i < cameras.size(); ++i) {
    if (!(distances_m[i] > 0)) continue;
    std::vector<double> depths = CentralDepths(cameras[i], seen[i], 0.2);
    // A textureless centre may hold few features: widen the window rather than drop the photo.
    if (depths.size() < kMinPoints) depths = CentralDepths(cameras[i], seen[i], 0.4);
    if (depths.size() < kMinPoints) continue;
    const double model_depth = Median(depths);
    if (model_depth > 0) ratios.push_back(distances_m[i] / model_depth);
  }
  if (ratios.size() < 3) {
    Fail(
        "metric scale from {}: only {} photo(s) have a distance and {}+ sparse points near the "
        "frame centre; at least 3 are needed",
        method, ratios.size(), kMinPoints);
  }
  MetricScale scale;
  scale.method = method;
  scale.transform.scale = Median(ratios);
  scale.photos_used = int(ratios.size());
  scale.relative_spread = RelativeSpread(ratios, scale.transform.scale);
  return scale;
}

MetricScale ScaleFromReference(const ColmapModel& model, const CameraSet& reference) {
  const CameraAlignment alignment = AlignCameras(model.cameras, reference);
  MetricScale scale;
  scale.method = "reference";
  scale.transform = alignment.similarity;
  scale.photos_used = int(alignment.photos.size());
  // Spread of the centre residuals relative to the scene's size.
  double extent = 0;
  for (const Camera& c : reference.cameras) {
    extent = std::max(extent, glm::length(c.Center() - reference.cameras.front().Center()));
  }
  scale.relative_spread = extent > 0 ? alignment.median_center_m / extent : 0.0;
  return scale;
}

}  // namespace relume
