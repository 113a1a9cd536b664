#include "relume/mvs_contours.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <map>
#include <tuple>

#include <tbb/parallel_for.h>
#include <opencv2/imgproc.hpp>

#include "relume/error.h"
#include "relume/image.h"
#include "relume/point_grid.h"

namespace relume {

void ContourOptions::Check() const {
  if (pixel_step < 1) Fail("contours: the pixel step must be at least 1, not {}", pixel_step);
  if (!(max_interval_voxels > 0)) Fail("contours: the longest hull segment must be positive");
  if (!(fill_radius_voxels > 0)) Fail("contours: the fill radius must be positive");
  if (!(max_gap_voxels >= 0)) Fail("contours: the longest gap inside a hull segment must be >= 0");
  if (min_seeing_views < 0) Fail("contours: the views a hull point needs must be >= 0");
}

std::vector<SilhouetteView> LoadSilhouettes(const Shoot& shoot, const CameraSet& cameras,
                                            const std::vector<MvsView>& views) {
  if (shoot.masks_dir.empty()) return {};
  std::vector<SilhouetteView> out(views.size());
  tbb::parallel_for(size_t(0), views.size(), [&](size_t i) {
    const Camera* camera = cameras.Find(views[i].name);
    if (camera == nullptr) Fail("{}: no camera for the mask", views[i].name);
    const std::filesystem::path path = shoot.MaskPath(views[i].name);
    const Image mask = ReadImage(path, /*assume_linear=*/true);
    SilhouetteView& s = out[i];
    s.camera = *camera;
    s.camera.intrinsics = camera->intrinsics.Rescaled(mask.width, mask.height);
    s.inside.resize(size_t(mask.width) * mask.height);
    for (int y = 0; y < mask.height; ++y) {
      for (int x = 0; x < mask.width; ++x)
        s.inside[size_t(y) * mask.width + x] = mask.At(x, y, 0) >= 0.5f;
    }
    cv::Mat in(mask.height, mask.width, CV_8U, s.inside.data()), dilated;
    cv::dilate(in, dilated, cv::Mat::ones(3, 3, CV_8U));
    s.inside_dilated.assign(dilated.begin<uint8_t>(), dilated.end<uint8_t>());
    s.depth_min = views[i].depth_min;
    s.depth_max = views[i].depth_max;
  });
  return out;
}

bool InVisualHull(const std::vector<SilhouetteView>& views, const glm::dvec3& x, size_t skip,
                  int min_seeing) {
  int seeing = 0;
  for (size_t j = 0; j < views.size(); ++j) {
    if (j == skip) continue;
    glm::dvec2 p;
    if (!views[j].camera.Project(x, &p)) continue;
    const int w = views[j].camera.intrinsics.width;
    if (!views[j].inside_dilated[size_t(p.y) * w + size_t(p.x)]) return false;
    ++seeing;
  }
  return seeing >= min_seeing;
}

namespace {

using VoxelKey = std::tuple<int64_t, int64_t, int64_t>;

struct Sum {
  glm::dvec3 position{0.0}, normal{0.0};
  int count = 0;
};

}  // namespace

ContourResult ContourPoints(const std::vector<SilhouetteView>& views, const OrientedPoints& fused,
                            double voxel, const ContourOptions& options) {
  options.Check();
  if (!(voxel > 0)) Fail("contours: the voxel size must be positive");
  ContourResult result;
  // Per view, then merged in view order: the same points in the same order on every run.
  std::vector<std::vector<std::pair<VoxelKey, Sum>>> per_view(views.size());
  std::atomic<size_t> rays{0}, confined{0}, crossing{0}, too_long{0};
  const double step = 0.5 * voxel, max_interval = options.max_interval_voxels * voxel,
               max_gap = options.max_gap_voxels * voxel;
  // A shoot with fewer views: all the others must see the point.
  const int min_seeing = std::min(options.min_seeing_views, int(views.size()) - 1);
  tbb::parallel_for(size_t(0), views.size(), [&](size_t i) {
    const SilhouetteView& v = views[i];
    const int w = v.camera.intrinsics.width, h = v.camera.intrinsics.height;
    // The outward normal of the silhouette from the blurred mask's gradient (a pixel's own
    // neighbours give only four directions).
    cv::Mat in(h, w, CV_8U, const_cast<uint8_t*>(v.inside.data())), soft, gx, gy;
    in.convertTo(soft, CV_32F);
    cv::GaussianBlur(soft, soft, cv::Size(7, 7), 1.5);
    cv::Sobel(soft, gx, CV_32F, 1, 0);
    cv::Sobel(soft, gy, CV_32F, 0, 1);
    const glm::dvec3 centre = v.camera.Center(), forward = v.camera.Forward();
    std::vector<std::pair<VoxelKey, Sum>>& found = per_view[i];
    size_t boundary = 0;
    for (int y = 1; y + 1 < h; ++y) {
      for (int x = 1; x + 1 < w; ++x) {
        const size_t k = size_t(y) * w + x;
        if (!v.inside[k] ||
            (v.inside[k - 1] && v.inside[k + 1] && v.inside[k - w] && v.inside[k + w])) {
          continue;
        }
        if (boundary++ % size_t(options.pixel_step) != 0) continue;
        const glm::dvec2 g(gx.at<float>(y, x), gy.at<float>(y, x));
        if (glm::length(g) < 1e-6) continue;
        const glm::dvec2 outward = -glm::normalize(g);
        // The silhouette's edge lies half a pixel out from the boundary pixel's centre.
        const glm::dvec2 edge = glm::dvec2(x + 0.5, y + 0.5) + 0.5 * outward;
        const glm::dvec3 ray = v.camera.PixelRay(edge);
        const double along = glm::dot(ray, forward);
        if (!(along > 1e-6)) continue;
        ++rays;
        // The ray's segments inside the other views' masks, between the view's depth range. A
        // grazing ray runs along the hull's boundary, and the other masks' pixel staircases let
        // it out and in again there: a stretch that starts within max_gap of the last one's end
        // extends it.
        const double t0 = v.depth_min / along, t1 = v.depth_max / along;
        std::vector<std::pair<double, double>> segments;
        bool inside = false;
        for (double t = t0; t <= t1; t += step) {
          const bool now = InVisualHull(views, centre + t * ray, i, min_seeing);
          if (now && !inside && (segments.empty() || t - segments.back().second > max_gap)) {
            segments.push_back({t, t});
          }
          if (now) segments.back().second = t;
          inside = now;
        }
        if (segments.size() != 1) {
          crossing += segments.size() > 1;
          continue;
        }
        const double first = segments[0].first, last = segments[0].second;
        if (last - first > max_interval) {
          ++too_long;
          continue;
        }
        ++confined;
        const glm::dvec3 point = centre + 0.5 * (first + last) * ray;
        // The normal: perpendicular to the ray, towards the image-plane outward direction.
        const glm::dvec3 beside = v.camera.PixelRay(edge + outward) - ray;
        glm::dvec3 normal = beside - glm::dot(beside, ray) * ray;
        if (!(glm::length(normal) > 0)) continue;
        normal = glm::normalize(normal);
        const glm::dvec3 cell = glm::floor(point / voxel);
        Sum s;
        s.position = point;
        s.normal = normal;
        s.count = 1;
        found.push_back({{int64_t(cell.x), int64_t(cell.y), int64_t(cell.z)}, s});
      }
    }
  });
  std::map<VoxelKey, Sum> voxels;
  for (const auto& found : per_view) {
    for (const auto& [key, s] : found) {
      Sum& sum = voxels[key];
      sum.position += s.position;
      sum.normal += s.normal;
      sum.count += s.count;
    }
  }
  result.rays = rays;
  result.confined = confined;
  result.crossing = crossing;
  result.too_long = too_long;
  const PointGrid grid(fused.positions, float(voxel));
  const float radius = float(options.fill_radius_voxels * voxel);
  for (const auto& [key, sum] : voxels) {
    const glm::vec3 p(sum.position / double(sum.count));
    if (!fused.positions.empty() && !grid.Nearest(p, 1, radius).empty()) continue;
    const double length = glm::length(sum.normal);
    if (!(length > 0)) continue;
    result.points.positions.push_back(p);
    result.points.normals.push_back(glm::vec3(sum.normal / length));
    result.points.support.push_back(sum.count);
  }
  result.added = result.points.size();
  return result;
}

}  // namespace relume
