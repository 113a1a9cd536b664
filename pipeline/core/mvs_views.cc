#include "relume/mvs_views.h"

#include <algorithm>
#include <cmath>

#include <spdlog/spdlog.h>
#include <tbb/parallel_for.h>
#include <opencv2/imgproc.hpp>

#include "relume/error.h"
#include "relume/image.h"
#include "relume/stage.h"

namespace relume {

float MvsView::Sample(float x, float y) const {
  x -= 0.5f;
  y -= 0.5f;
  if (!(x >= 0 && y >= 0 && x <= width - 1.001f && y <= height - 1.001f)) return -1.0f;
  const int x0 = int(x), y0 = int(y);
  const float ax = x - x0, ay = y - y0;
  const float* row = gray.data() + size_t(y0) * width + x0;
  const float top = row[0] + ax * (row[1] - row[0]);
  const float bottom = row[width] + ax * (row[width + 1] - row[width]);
  return top + ay * (bottom - top);
}

glm::dvec3 ViewsFocus(const std::vector<MvsView>& views) {
  // Minimise sum_i |(I - d_i d_i^T)(x - c_i)|^2 over x.
  glm::dmat3 A(0.0);
  glm::dvec3 b(0.0);
  for (const MvsView& v : views) {
    const glm::dvec3 d = glm::normalize(glm::transpose(v.R) * glm::dvec3(0, 0, 1));
    const glm::dmat3 P = glm::dmat3(1.0) - glm::outerProduct(d, d);
    A += P;
    b += P * v.Center();
  }
  if (std::abs(glm::determinant(A)) < 1e-12)
    Fail("multi-view stereo: the cameras' optical axes are all parallel; cannot locate the object");
  return glm::inverse(A) * b;
}

namespace {

// One channel resized to w x h with `interpolation`, then remapped through the distortion
// model so every later step can use a plain pinhole projection.
cv::Mat ToPinhole(const cv::Mat& channel, const Intrinsics& k, int w, int h, int interpolation) {
  cv::Mat small;
  cv::resize(channel, small, cv::Size(w, h), 0, 0, interpolation);
  const Intrinsics ks = k.Rescaled(w, h);
  if (!ks.HasDistortion()) return small;
  cv::Mat mx(h, w, CV_32F), my(h, w, CV_32F);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const glm::dvec2 d = ks.Distort({(x + 0.5 - ks.cx) / ks.fx, (y + 0.5 - ks.cy) / ks.fy});
      mx.at<float>(y, x) = float(d.x * ks.fx + ks.cx - 0.5);
      my.at<float>(y, x) = float(d.y * ks.fy + ks.cy - 0.5);
    }
  }
  cv::Mat out;
  cv::remap(small, out, mx, my, cv::INTER_LINEAR, cv::BORDER_CONSTANT, 0);
  return out;
}

// Working-resolution pinhole grey image of a photo (area-averaged when shrinking).
void Undistort(const Image& photo, const Intrinsics& k, double scale, MvsView* view) {
  cv::Mat src(photo.height, photo.width, CV_32FC(photo.channels),
              const_cast<float*>(photo.pixels.data()));
  cv::Mat gray;
  if (photo.channels >= 3) {
    std::vector<cv::Mat> ch;
    cv::split(src, ch);
    gray = (ch[0] + ch[1] + ch[2]) / 3.0f;
  } else {
    cv::extractChannel(src, gray, 0);
  }
  const cv::Mat out =
      ToPinhole(gray, k, view->width, view->height, scale < 1 ? cv::INTER_AREA : cv::INTER_LINEAR);
  view->gray.assign(out.begin<float>(), out.end<float>());
}

std::vector<uint8_t> LoadMask(const std::filesystem::path& path, const Intrinsics& k, int w,
                              int h) {
  const Image m = ReadImage(path, /*assume_linear=*/true);
  cv::Mat src(m.height, m.width, CV_32FC(m.channels), const_cast<float*>(m.pixels.data()));
  cv::Mat c0;
  cv::extractChannel(src, c0, 0);
  const cv::Mat small = ToPinhole(c0, k, w, h, cv::INTER_AREA);
  cv::Mat bin = small >= 0.5f;
  cv::dilate(bin, bin, cv::Mat::ones(3, 3, CV_8U));
  std::vector<uint8_t> mask(size_t(w) * h);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) mask[size_t(y) * w + x] = bin.at<uint8_t>(y, x) ? 1 : 0;
  }
  return mask;
}

// What a view shows: its pixels on a grid over the central 80 % of the frame (inside its mask
// when it has one), lifted to `depth`, the typical depth of the surface it sees. A neighbour is
// judged by how much of this it sees and from where, so a close-up of one part of a large
// object gets partners that see that part, not ones whose optical axes merely cross its own
// somewhere in front of both cameras.
std::vector<glm::dvec3> Footprint(const MvsView& v, double depth) {
  constexpr int kGrid = 8;
  std::vector<glm::dvec3> inside, all;
  for (int gy = 0; gy < kGrid; ++gy) {
    for (int gx = 0; gx < kGrid; ++gx) {
      const int x = int((0.1 + 0.8 * (gx + 0.5) / kGrid) * v.width);
      const int y = int((0.1 + 0.8 * (gy + 0.5) / kGrid) * v.height);
      const glm::dvec3 X = v.ToWorld(v.Unproject(x + 0.5, y + 0.5, depth));
      all.push_back(X);
      if (!v.mask.empty() && v.InMask(x, y)) inside.push_back(X);
    }
  }
  return inside.empty() ? all : inside;
}

// How well `other` pairs with the view whose footprint is `footprint` (centre `centre`): the
// share of the footprint it sees, times a preference for triangulation angles (median over
// the shared points) near `ideal`, divided by the resolution mismatch (the ratio of the two
// cameras' distances). Zero when it sees under 30 % of the footprint or the angle is outside
// [lo, hi].
double PairScore(const std::vector<glm::dvec3>& footprint, const glm::dvec3& centre,
                 const MvsView& other, double lo, double hi, double ideal) {
  constexpr double kMinShared = 0.3;
  std::vector<double> angles, scales;
  angles.reserve(footprint.size());
  scales.reserve(footprint.size());
  const glm::dvec3 other_centre = other.Center();
  for (const glm::dvec3& X : footprint) {
    glm::dvec2 px;
    double z;
    if (!other.Project(X, &px, &z)) continue;
    const glm::dvec3 di = X - centre, dj = X - other_centre;
    const double ri = glm::length(di), rj = glm::length(dj);
    angles.push_back(std::acos(std::clamp(glm::dot(di, dj) / (ri * rj), -1.0, 1.0)));
    scales.push_back(std::max(ri, rj) / std::min(ri, rj));
  }
  const double shared = double(angles.size()) / double(footprint.size());
  if (angles.empty() || shared < kMinShared) return 0;
  const auto median = [](std::vector<double>& values) {
    std::nth_element(values.begin(), values.begin() + values.size() / 2, values.end());
    return values[values.size() / 2];
  };
  const double angle = median(angles), scale = median(scales);
  if (angle < lo || angle > hi) return 0;
  return shared * std::exp(-std::pow((angle - ideal) / (0.5 * (hi - lo)), 2)) / scale;
}

}  // namespace

void ChooseNeighbours(std::vector<MvsView>& views, const std::vector<double>& depths,
                      const MvsViewOptions& o) {
  const double lo = o.min_angle_deg * M_PI / 180, hi = o.max_angle_deg * M_PI / 180;
  const double ideal = 0.5 * (lo + hi) * 0.6;  // favour small baselines: better matches
  if (depths.size() != views.size())
    Fail("multi-view stereo: {} footprint depths for {} views", depths.size(), views.size());
  tbb::parallel_for(size_t(0), views.size(), [&](size_t i) {
    const std::vector<glm::dvec3> footprint = Footprint(views[i], depths[i]);
    const glm::dvec3 centre = views[i].Center();
    std::vector<std::pair<double, int>> scored;
    // A view with fewer than 2 partners in range (sparse photo sets) accepts up to 1.5 x the
    // largest angle: wide-baseline matches beat an empty depth map.
    for (double widen : {1.0, 1.5}) {
      if (scored.size() >= 2) break;
      scored.clear();
      for (size_t j = 0; j < views.size(); ++j) {
        if (j == i) continue;
        const double s = PairScore(footprint, centre, views[j], lo, hi * widen, ideal);
        if (s > 0) scored.push_back({-s, int(j)});
      }
    }
    std::sort(scored.begin(), scored.end());
    views[i].neighbours.clear();
    for (size_t k = 0; k < scored.size() && int(k) < o.num_neighbours; ++k) {
      views[i].neighbours.push_back(scored[k].second);
    }
  });
}

std::vector<MvsView> LoadMvsViews(const Shoot& shoot, const CameraSet& cameras,
                                  const std::vector<SparsePoint>& points,
                                  const MvsViewOptions& options) {
  std::vector<const Camera*> chosen;
  for (const std::string& name : shoot.image_names) {
    if (const Camera* c = cameras.Find(name)) chosen.push_back(c);
  }
  if (chosen.size() < 2) {
    Fail("multi-view stereo: only {} of the {} photos in {} have a camera; need at least 2",
         chosen.size(), shoot.image_names.size(), shoot.images_dir.string());
  }
  if (options.max_views > 0 && int(chosen.size()) > options.max_views) {
    std::vector<const Camera*> subset;
    subset.reserve(size_t(options.max_views));
    for (int i = 0; i < options.max_views; ++i) {
      subset.push_back(chosen[size_t(double(i) * chosen.size() / options.max_views)]);
    }
    chosen = subset;
  }
  std::vector<MvsView> views(chosen.size());
  Progress progress("photos loaded and undistorted", views.size());
  tbb::parallel_for(size_t(0), views.size(), [&](size_t i) {
    const Camera& cam = *chosen[i];
    const Image photo = ReadImage(shoot.ImagePath(cam.image_name), /*assume_linear=*/true);
    const Intrinsics k = cam.intrinsics.Rescaled(photo.width, photo.height);
    const int longest = std::max(photo.width, photo.height);
    const double scale = options.max_image_size > 0 && longest > options.max_image_size
                             ? double(options.max_image_size) / longest
                             : 1.0;
    MvsView& v = views[i];
    v.name = cam.image_name;
    v.width = std::max(8, int(std::lround(photo.width * scale)));
    v.height = std::max(8, int(std::lround(photo.height * scale)));
    const Intrinsics ks = k.Rescaled(v.width, v.height);
    v.fx = ks.fx;
    v.fy = ks.fy;
    v.cx = ks.cx;
    v.cy = ks.cy;
    v.R = cam.R;
    v.t = cam.t;
    Undistort(photo, k, scale, &v);
    const auto mask_path = shoot.MaskPath(cam.image_name);
    if (!mask_path.empty()) v.mask = LoadMask(mask_path, k, v.width, v.height);
    progress.Advance();
  });
  const glm::dvec3 focus = ViewsFocus(views);
  double median_distance = 0;
  {
    std::vector<double> d;
    d.reserve(views.size());
    for (const MvsView& v : views) d.push_back(glm::length(v.Center() - focus));
    std::nth_element(d.begin(), d.begin() + d.size() / 2, d.end());
    median_distance = d[d.size() / 2];
  }
  std::vector<double> footprint_depths;
  for (MvsView& v : views) {
    std::vector<double> depths;
    for (const SparsePoint& p : points) {
      const glm::dvec3 c = v.R * p.position + v.t;
      if (c.z <= 0) continue;
      const double x = v.fx * c.x / c.z + v.cx, y = v.fy * c.y / c.z + v.cy;
      if (x >= 0 && y >= 0 && x < v.width && y < v.height) depths.push_back(c.z);
    }
    if (depths.size() >= 20) {
      std::sort(depths.begin(), depths.end());
      v.depth_min = 0.8 * depths[depths.size() / 100];
      v.depth_max = 1.25 * depths[depths.size() - 1 - depths.size() / 100];
      footprint_depths.push_back(depths[depths.size() / 2]);
    } else {
      // No sparse points (imported cameras): the object lies around the focus, within a
      // radius of 0.7 times the typical camera distance (close-ups come nearer than that).
      const double z = (v.R * focus + v.t).z;
      v.depth_min = std::max(0.05 * z, z - 0.7 * median_distance);
      v.depth_max = z + 0.7 * median_distance;
      footprint_depths.push_back(z);
    }
    if (!(v.depth_max > v.depth_min && v.depth_min > 0)) {
      Fail("multi-view stereo: photo {} does not look at the object (depth range {}..{})", v.name,
           v.depth_min, v.depth_max);
    }
  }
  ChooseNeighbours(views, footprint_depths, options);
  for (const MvsView& v : views) {
    if (v.neighbours.empty()) {
      spdlog::warn(
          "multi-view stereo: photo {} has no neighbour within {}..{} degrees; its "
          "depth map stays empty",
          v.name, options.min_angle_deg, options.max_angle_deg);
    }
  }
  return views;
}

}  // namespace relume
