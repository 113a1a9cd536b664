#include "relume/mesh_alignment.h"

#include <algorithm>
#include <cmath>

#include <tbb/parallel_for.h>
#include <Eigen/Dense>

#include "relume/error.h"
#include "relume/mesh_distance.h"
#include "relume/point_grid.h"

namespace relume {

void MeshAlignmentOptions::Check() const {
  if (samples < 100) Fail("mesh alignment: samples must be at least 100, not {}", samples);
  if (reference_samples < samples) {
    Fail("mesh alignment: reference samples ({}) must be at least the samples ({})",
         reference_samples, samples);
  }
  if (max_iterations < 1) Fail("mesh alignment: max iterations must be at least 1");
  if (!(keep_fraction > 0 && keep_fraction <= 1)) {
    Fail("mesh alignment: keep fraction must be in (0, 1], not {}", keep_fraction);
  }
  if (!(max_distance > 0)) Fail("mesh alignment: max distance must be positive");
}

namespace {

using Vector7 = Eigen::Matrix<double, 7, 1>;

struct Correspondence {
  double residual = 0;  // signed distance to the reference sample's plane
  Vector7 jacobian = Vector7::Zero();
};

Eigen::Vector3d ToEigen(const glm::dvec3& v) { return {v.x, v.y, v.z}; }

// The Gauss-Newton step, only along what the surfaces constrain. A surface of revolution (a
// torus, a vase) says nothing about a turn about its axis: the normal equations are singular
// there and a plain solve lets that turn drift by their noise. Rotation and scale are measured
// in metres at the object's size so that every direction has the units of a displacement;
// directions with under 1e-3 of the strongest curvature are left where the cameras put them.
Vector7 ConstrainedStep(const Eigen::Matrix<double, 7, 7>& normal, const Vector7& rhs,
                        double size) {
  Vector7 unit = Vector7::Ones();
  unit.head<3>().setConstant(1 / size);
  unit(6) = 1 / size;
  const Eigen::Matrix<double, 7, 7> scaled = unit.asDiagonal() * normal * unit.asDiagonal();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 7, 7>> eigen(scaled);
  const Vector7 b = unit.asDiagonal() * rhs;
  const double strongest = eigen.eigenvalues().maxCoeff();
  Vector7 step = Vector7::Zero();
  for (int i = 0; i < 7; ++i) {
    const double lambda = eigen.eigenvalues()(i);
    if (!(lambda > 1e-3 * strongest)) continue;
    const Vector7 v = eigen.eigenvectors().col(i);
    step -= v * (v.dot(b) / lambda);
  }
  return unit.asDiagonal() * step;
}

}  // namespace

MeshAlignment AlignMeshToReference(const Mesh& mesh, const Mesh& reference,
                                   const MeshAlignmentOptions& options) {
  options.Check();
  std::vector<uint32_t> faces;
  const std::vector<glm::vec3> targets =
      SampleSurface(reference, options.reference_samples, 11, &faces);
  std::vector<glm::vec3> target_normals(targets.size());
  for (size_t i = 0; i < targets.size(); ++i) target_normals[i] = reference.FaceNormal(faces[i]);
  const std::vector<glm::vec3> sources = SampleSurface(mesh, options.samples, 7);
  glm::dvec3 centre(0.0);
  for (const glm::vec3& p : sources) centre += glm::dvec3(p);
  centre /= double(sources.size());
  glm::vec3 lo, hi;
  reference.Bounds(&lo, &hi);
  const double size = double(glm::length(hi - lo));
  const PointGrid grid(targets, 0.0f);  // the finest grid it allows: 256 cells a side

  // The update is taken about the sources' centre, so rotation, translation and scale are
  // nearly uncorrelated: x' = (1 + ds) dR (x - c) + c + dt, linearised as
  // x' ≈ x + w × (x - c) + dt + ds (x - c).
  MeshAlignment result;
  Similarity s;
  std::vector<Correspondence> matches(sources.size());
  std::vector<char> found(sources.size());
  for (int iteration = 0; iteration < options.max_iterations; ++iteration) {
    tbb::parallel_for(size_t(0), sources.size(), [&](size_t i) {
      const glm::dvec3 x = s.Apply(glm::dvec3(sources[i]));
      const std::vector<uint32_t> nearest =
          grid.Nearest(glm::vec3(x), 1, float(options.max_distance));
      found[i] = nearest.empty() ? 0 : 1;
      if (!found[i]) return;
      const Eigen::Vector3d n = ToEigen(glm::dvec3(target_normals[nearest[0]]));
      const Eigen::Vector3d arm = ToEigen(x - centre);
      Correspondence& m = matches[i];
      m.residual = n.dot(ToEigen(x - glm::dvec3(targets[nearest[0]])));
      m.jacobian << arm.cross(n), n, n.dot(arm);
    });
    std::vector<double> magnitudes;
    for (size_t i = 0; i < sources.size(); ++i) {
      if (found[i]) magnitudes.push_back(std::abs(matches[i].residual));
    }
    if (magnitudes.size() < 7) {
      Fail("mesh alignment: only {} points of the mesh lie within {} m of the reference",
           magnitudes.size(), options.max_distance);
    }
    const size_t keep =
        std::max<size_t>(7, size_t(options.keep_fraction * double(magnitudes.size())));
    std::nth_element(magnitudes.begin(), magnitudes.begin() + std::ptrdiff_t(keep - 1),
                     magnitudes.end());
    const double cutoff = magnitudes[keep - 1];
    Eigen::Matrix<double, 7, 7> normal = Eigen::Matrix<double, 7, 7>::Zero();
    Vector7 rhs = Vector7::Zero();
    double squares = 0;
    size_t used = 0;
    for (size_t i = 0; i < sources.size(); ++i) {
      if (!found[i] || std::abs(matches[i].residual) > cutoff) continue;
      normal += matches[i].jacobian * matches[i].jacobian.transpose();
      rhs += matches[i].jacobian * matches[i].residual;
      squares += matches[i].residual * matches[i].residual;
      ++used;
    }
    const double rms = std::sqrt(squares / double(used));
    if (iteration == 0) result.rms_before = rms;
    result.rms_after = rms;
    result.matched = used;
    result.iterations = iteration + 1;
    const Vector7 step = ConstrainedStep(normal, rhs, size);
    if (!step.allFinite()) Fail("mesh alignment: the surfaces do not constrain a similarity");
    const Eigen::Vector3d w = step.head<3>();
    const double angle = w.norm();
    const Eigen::Matrix3d turn = angle > 0 ? Eigen::AngleAxisd(angle, w / angle).toRotationMatrix()
                                           : Eigen::Matrix3d::Identity();
    glm::dmat3 d_rotation;
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) d_rotation[c][r] = turn(r, c);
    }
    const double d_scale = 1 + step(6);
    const glm::dvec3 d_translation(step(3), step(4), step(5));
    // Compose: x -> d_scale · dR · (s(x) − c) + c + dt.
    s.rotation = d_rotation * s.rotation;
    s.scale *= d_scale;
    s.translation = d_scale * (d_rotation * (s.translation - centre)) + centre + d_translation;
    // Converged once no point of the object moves by more than 1e-7 of its size.
    if ((angle + std::abs(step(6))) * size + glm::length(d_translation) < 1e-7 * size) break;
  }
  result.similarity = s;
  return result;
}

Mesh TransformMesh(const Mesh& mesh, const Similarity& s) {
  Mesh out = mesh;
  for (glm::vec3& p : out.positions) p = glm::vec3(s.Apply(glm::dvec3(p)));
  for (glm::vec3& n : out.corner_normals) n = glm::vec3(s.rotation * glm::dvec3(n));
  return out;
}

}  // namespace relume
