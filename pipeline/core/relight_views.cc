#include "relume/relight_views.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Eigenvalues>

#include "relume/brdf.h"
#include "relume/error.h"
#include "relume/files.h"

namespace relume {

namespace {

std::string Stem(const std::string& image_name) { return fs::path(image_name).stem().string(); }

double Median(std::vector<double> values) {
  std::nth_element(values.begin(), values.begin() + values.size() / 2, values.end());
  return values[values.size() / 2];
}

const std::vector<Camera>& PhotoCameras(const Bundle& bundle) {
  if (bundle.cameras.cameras.empty()) Fail("the bundle has no cameras to take views from");
  return bundle.cameras.cameras;
}

// The world's up as the photographer held the camera. A camera pitched towards the object
// tilts its own up axis, but a camera held level keeps its x axis horizontal whatever the
// pitch: up is the direction most nearly perpendicular to every camera's x axis (the smallest
// eigenvector of the sum of their outer products), signed by the cameras' mean -y. Where the
// x axes do not pin it down (rolled cameras, or all facing one way) the mean -y is used.
glm::dvec3 PhotographersUp(const std::vector<Camera>& photos) {
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  glm::dvec3 mean_up(0.0);
  for (const Camera& c : photos) {
    const glm::dvec3 right = glm::transpose(c.R) * glm::dvec3(1, 0, 0);
    const Eigen::Vector3d r(right.x, right.y, right.z);
    scatter += r * r.transpose();
    mean_up -= glm::transpose(c.R) * glm::dvec3(0, 1, 0);  // image rows run downwards
  }
  if (glm::length(mean_up) < 1e-9) mean_up = glm::dvec3(0, 0, 1);
  mean_up = glm::normalize(mean_up);
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen(scatter);
  const Eigen::Vector3d& values = eigen.eigenvalues();  // ascending
  if (!(values[0] < 0.25 * values[1])) return mean_up;
  glm::dvec3 up(eigen.eigenvectors()(0, 0), eigen.eigenvectors()(1, 0), eigen.eigenvectors()(2, 0));
  up = glm::normalize(up);
  return glm::dot(up, mean_up) < 0 ? -up : up;
}

}  // namespace

CameraSet PhotoViews(const Bundle& bundle, int count) {
  if (count < 1) Fail("--photo-views must be at least 1");
  const std::vector<Camera>& photos = PhotoCameras(bundle);
  CameraSet views;
  const size_t n = photos.size();
  for (int i = 0; i < count && size_t(i) < n; ++i) {
    Camera camera = photos[size_t(i) * n / size_t(count)];
    camera.image_name = Stem(camera.image_name);
    views.cameras.push_back(camera);
  }
  return views;
}

CameraSet NamedPhotoViews(const Bundle& bundle, const std::vector<std::string>& names) {
  const std::vector<Camera>& photos = PhotoCameras(bundle);
  CameraSet views;
  for (const std::string& name : names) {
    const auto it = std::find_if(photos.begin(), photos.end(), [&](const Camera& c) {
      return c.image_name == name || Stem(c.image_name) == name;
    });
    if (it == photos.end()) {
      Fail("--photos: the bundle has no photo \"{}\" (it has {} photos, e.g. {}, {})", name,
           photos.size(), photos.front().image_name, photos.back().image_name);
    }
    Camera camera = *it;
    camera.image_name = Stem(camera.image_name);
    views.cameras.push_back(camera);
  }
  return views;
}

void OrbitOptions::Check() const {
  if (frames < 1 || frames > 100000) Fail("--orbit must be in [1, 100000] frames");
  if (!std::isnan(elevation_deg) && !(std::abs(elevation_deg) < 90)) {
    Fail("--orbit-elevation must be in (-90, 90) degrees");
  }
  if (!std::isnan(distance) && !(distance > 0 && distance < 1e6)) {
    Fail("--orbit-distance must be a positive distance in metres");
  }
}

CameraSet OrbitViews(const Bundle& bundle, const OrbitOptions& options) {
  options.Check();
  const std::vector<Camera>& photos = PhotoCameras(bundle);
  glm::vec3 lo, hi;
  if (!bundle.mesh.Bounds(&lo, &hi)) Fail("the bundle's mesh is empty: no centre to orbit");
  const glm::dvec3 center = 0.5 * (glm::dvec3(lo) + glm::dvec3(hi));

  const glm::dvec3 up = PhotographersUp(photos);

  std::vector<double> elevations, distances;
  for (const Camera& c : photos) {
    const glm::dvec3 d = c.Center() - center;
    const double r = glm::length(d);
    if (r <= 0) continue;
    distances.push_back(r);
    elevations.push_back(std::asin(std::clamp(glm::dot(d, up) / r, -1.0, 1.0)));
  }
  if (distances.empty()) Fail("every photo's camera sits at the object's centre");
  const double elevation =
      std::isnan(options.elevation_deg) ? Median(elevations) : options.elevation_deg * kPi / 180;
  const double distance = std::isnan(options.distance) ? Median(distances) : options.distance;

  // Azimuth 0 at the first photo; a fallback axis when that photo looks straight down.
  glm::dvec3 e1 = photos.front().Center() - center;
  e1 -= up * glm::dot(e1, up);
  if (glm::length(e1) < 1e-9) e1 = glm::cross(up, glm::dvec3(1, 0, 0));
  if (glm::length(e1) < 1e-9) e1 = glm::cross(up, glm::dvec3(0, 1, 0));
  e1 = glm::normalize(e1);
  const glm::dvec3 e2 = glm::cross(up, e1);

  Intrinsics intrinsics = photos.front().intrinsics;
  intrinsics.k1 = intrinsics.k2 = intrinsics.k3 = intrinsics.p1 = intrinsics.p2 = 0;
  CameraSet views;
  for (int k = 0; k < options.frames; ++k) {
    const double azimuth = 2 * kPi * k / options.frames;
    const glm::dvec3 dir = std::cos(elevation) * (std::cos(azimuth) * e1 + std::sin(azimuth) * e2) +
                           std::sin(elevation) * up;
    Camera camera = LookAt(center + distance * dir, center, up, intrinsics);
    camera.image_name = fmt::format("orbit_{:04d}", k);
    views.cameras.push_back(camera);
  }
  return views;
}

void ResizeViews(CameraSet* views, int width) {
  if (width < 1 || width > 32768) Fail("--width must be in [1, 32768] pixels");
  for (Camera& camera : views->cameras) {
    const Intrinsics& k = camera.intrinsics;
    const int height = std::max(1, int(std::lround(double(k.height) * width / k.width)));
    camera.intrinsics = k.Rescaled(width, height);
  }
}

}  // namespace relume
