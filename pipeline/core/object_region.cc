#include "relume/object_region.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "relume/error.h"

namespace relume {

ObjectRegion ObjectRegion::AroundCameras(const std::vector<glm::dvec3>& centres, double margin,
                                         int num_directions) {
  if (centres.size() < 4) {
    Fail("object region: {} camera(s) cannot enclose the object; need at least 4", centres.size());
  }
  if (num_directions < 6) Fail("object region: need at least 6 directions");
  ObjectRegion region;
  // Fibonacci sphere: every direction and, for even counts, nearly its opposite too; a slab
  // per direction bounds both sides, so the k-DOP is closed either way.
  const double golden = M_PI * (3 - std::sqrt(5.0));
  std::vector<double> widths;
  for (int i = 0; i < num_directions; ++i) {
    const double z = 1 - 2 * (i + 0.5) / num_directions, r = std::sqrt(1 - z * z);
    const glm::dvec3 d(r * std::cos(i * golden), r * std::sin(i * golden), z);
    double lo = std::numeric_limits<double>::max(), hi = -lo;
    for (const glm::dvec3& c : centres) {
      lo = std::min(lo, glm::dot(d, c));
      hi = std::max(hi, glm::dot(d, c));
    }
    region.directions_.push_back(d);
    region.lower_.push_back(lo);
    region.upper_.push_back(hi);
    widths.push_back(hi - lo);
  }
  std::vector<double> sorted = widths;
  std::sort(sorted.begin(), sorted.end());
  region.min_width_ = sorted.front();
  region.max_width_ = sorted.back();
  const double pad = margin * sorted[sorted.size() / 2];
  for (size_t i = 0; i < widths.size(); ++i) {
    region.lower_[i] -= pad;
    region.upper_[i] += pad;
  }
  return region;
}

bool ObjectRegion::Contains(const glm::dvec3& x) const {
  for (size_t i = 0; i < directions_.size(); ++i) {
    const double s = glm::dot(directions_[i], x);
    if (s < lower_[i] || s > upper_[i]) return false;
  }
  return true;
}

}  // namespace relume
