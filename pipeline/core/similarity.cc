#include "relume/similarity.h"

#include <algorithm>
#include <cmath>
#include <random>

#include <Eigen/Dense>

#include "relume/error.h"
#include "relume/statistics.h"

namespace relume {

double RotationAngleDeg(const glm::dmat3& a, const glm::dmat3& b) {
  const glm::dmat3 d = a * glm::transpose(b);
  const double c = std::clamp((d[0][0] + d[1][1] + d[2][2] - 1.0) / 2.0, -1.0, 1.0);
  return std::acos(c) * 180.0 / M_PI;
}

Similarity EstimateSimilarity(const std::vector<glm::dvec3>& from,
                              const std::vector<glm::dvec3>& to) {
  if (from.size() != to.size()) Fail("similarity: {} points against {}", from.size(), to.size());
  if (from.size() < 3) Fail("similarity: needs at least 3 point pairs, got {}", from.size());
  const size_t n = from.size();
  Eigen::Matrix3Xd x(3, n), y(3, n);
  for (size_t i = 0; i < n; ++i) {
    x.col(Eigen::Index(i)) << from[i].x, from[i].y, from[i].z;
    y.col(Eigen::Index(i)) << to[i].x, to[i].y, to[i].z;
  }
  const Eigen::Vector3d mx = x.rowwise().mean(), my = y.rowwise().mean();
  const Eigen::Matrix3Xd xc = x.colwise() - mx, yc = y.colwise() - my;
  const double var_x = xc.squaredNorm() / double(n);
  const Eigen::Matrix3d cov = yc * xc.transpose() / double(n);
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(cov, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::Vector3d& sv = svd.singularValues();
  // Collinear (or coincident) points leave the rotation about their line undetermined.
  if (var_x <= 0.0 || sv(1) <= 1e-12 * std::max(sv(0), 1e-300)) {
    Fail("similarity: the {} points are collinear or coincident; cannot align", n);
  }
  Eigen::Matrix3d sign = Eigen::Matrix3d::Identity();
  if ((svd.matrixU() * svd.matrixV().transpose()).determinant() < 0) sign(2, 2) = -1;
  const Eigen::Matrix3d r = svd.matrixU() * sign * svd.matrixV().transpose();
  const double scale = (sv.asDiagonal() * sign).trace() / var_x;
  const Eigen::Vector3d t = my - scale * r * mx;
  Similarity s;
  s.scale = scale;
  for (int row = 0; row < 3; ++row) {
    for (int col = 0; col < 3; ++col) s.rotation[col][row] = r(row, col);  // glm: column-major
  }
  s.translation = glm::dvec3(t(0), t(1), t(2));
  return s;
}

// x = Rᵀ(x' − T)/s, so x_cam = R_c x + t_c becomes (x_cam·s) = R_c Rᵀ x' − R_c Rᵀ T + s·t_c:
// the camera frame is scaled with the world, so depths come out in the new units.
CameraSet TransformCameras(const CameraSet& cameras, const Similarity& s) {
  CameraSet out = cameras;
  for (Camera& c : out.cameras) {
    const glm::dmat3 r = c.R * glm::transpose(s.rotation);
    c.t = s.scale * c.t - r * s.translation;
    c.R = r;
  }
  return out;
}

ColmapModel TransformModel(const ColmapModel& model, const Similarity& s) {
  ColmapModel out = model;
  out.cameras = TransformCameras(model.cameras, s);  // reprojection errors are in pixels: unchanged
  for (SparsePoint& p : out.points) p.position = s.Apply(p.position);
  return out;
}

CameraAlignment AlignCameras(const CameraSet& estimate, const CameraSet& reference) {
  CameraAlignment result;
  std::vector<const Camera*> est, ref;
  for (const Camera& r : reference.cameras) {
    const Camera* e = estimate.FindPhoto(r.image_name);
    if (e == nullptr) {
      result.missing.push_back(r.image_name);
      continue;
    }
    est.push_back(e);
    ref.push_back(&r);
  }
  std::vector<glm::dvec3> from, to;
  for (size_t i = 0; i < est.size(); ++i) {
    from.push_back(est[i]->Center());
    to.push_back(ref[i]->Center());
  }
  if (from.size() < 3) {
    Fail("camera alignment: only {} photo(s) are in both camera sets; at least 3 are needed",
         from.size());
  }
  // Least median of squares (Rousseeuw 1984): of the least-squares fit and the fits to 300
  // random triples, the one with the smallest median centre error — a gross outlier bends the
  // least-squares fit until every error looks alike — then least squares again on the photos
  // within 5 of its median errors (a floor far below any real error keeps exact data whole).
  auto errors_of = [&](const Similarity& sim) {
    std::vector<double> errors;
    for (size_t i = 0; i < from.size(); ++i)
      errors.push_back(glm::length(sim.Apply(from[i]) - to[i]));
    return errors;
  };
  double extent = 0;
  for (const glm::dvec3& c : to) extent = std::max(extent, glm::length(c - to[0]));
  Similarity best = EstimateSimilarity(from, to);
  double best_median = Median(errors_of(best));
  std::mt19937 rng(1);
  std::uniform_int_distribution<size_t> pick(0, from.size() - 1);
  for (int trial = 0; trial < 300 && from.size() > 3; ++trial) {
    const size_t a = pick(rng), b = pick(rng), c = pick(rng);
    const double area = glm::length(glm::cross(from[b] - from[a], from[c] - from[a]));
    const double span = glm::length(from[b] - from[a]) + glm::length(from[c] - from[a]);
    if (a == b || b == c || a == c || !(area > 0.01 * span * span)) continue;
    const Similarity candidate =
        EstimateSimilarity({from[a], from[b], from[c]}, {to[a], to[b], to[c]});
    const double median = Median(errors_of(candidate));
    if (median < best_median) {
      best = candidate;
      best_median = median;
    }
  }
  const double limit = std::max(5 * best_median, 1e-4 * extent);
  const std::vector<double> errors = errors_of(best);
  std::vector<bool> inlier(from.size());
  std::vector<glm::dvec3> f, t;
  for (size_t i = 0; i < from.size(); ++i) {
    inlier[i] = errors[i] <= limit;
    if (inlier[i]) {
      f.push_back(from[i]);
      t.push_back(to[i]);
    }
  }
  result.similarity = f.size() >= 3 ? EstimateSimilarity(f, t) : best;
  for (size_t i = 0; i < from.size(); ++i) {
    if (!inlier[i]) result.outliers.push_back(ref[i]->image_name);
  }
  const CameraSet aligned = [&] {
    CameraSet subset;
    for (const Camera* e : est) subset.cameras.push_back(*e);
    return TransformCameras(subset, result.similarity);
  }();
  std::vector<double> rotations, centers;
  for (size_t i = 0; i < est.size(); ++i) {
    CameraAlignment::PerPhoto p;
    p.image_name = ref[i]->image_name;
    p.rotation_deg = RotationAngleDeg(aligned.cameras[i].R, ref[i]->R);
    p.center_m = glm::length(aligned.cameras[i].Center() - ref[i]->Center());
    rotations.push_back(p.rotation_deg);
    centers.push_back(p.center_m);
    result.photos.push_back(p);
  }
  result.median_rotation_deg = Median(rotations);
  result.median_center_m = Median(centers);
  result.max_rotation_deg = *std::max_element(rotations.begin(), rotations.end());
  result.max_center_m = *std::max_element(centers.begin(), centers.end());
  return result;
}

}  // namespace relume
