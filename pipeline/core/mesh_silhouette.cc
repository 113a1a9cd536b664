#include "relume/mesh_silhouette.h"

#include <algorithm>
#include <cmath>

#include <tbb/parallel_for.h>
#include <opencv2/imgproc.hpp>

#include "relume/error.h"
#include "relume/mesh_smoothing.h"
#include "relume/raycast.h"

namespace relume {
namespace {

// Signed distance (pixels) from each pixel centre to the edge of a w × h coverage image (1 =
// inside), which lies half a pixel beyond the last pixel inside: positive outside, negative
// inside.
cv::Mat SignedEdgeDistance(const uint8_t* coverage, int w, int h) {
  const cv::Mat in(h, w, CV_8U, const_cast<uint8_t*>(coverage));
  cv::Mat outside = in == 0, inside = in != 0, to_inside, to_outside;
  cv::distanceTransform(outside, to_inside, cv::DIST_L2, cv::DIST_MASK_PRECISE);  // 0 inside
  cv::distanceTransform(inside, to_outside, cv::DIST_L2, cv::DIST_MASK_PRECISE);  // 0 outside
  cv::Mat signed_distance(h, w, CV_32F);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const bool is_in = in.at<uint8_t>(y, x) != 0;
      signed_distance.at<float>(y, x) =
          is_in ? -(to_outside.at<float>(y, x) - 0.5f) : to_inside.at<float>(y, x) - 0.5f;
    }
  }
  return signed_distance;
}

// Which pixels of a view the mesh covers (the ray through the pixel centre meets it). With
// `mask_distance`, only the pixels within `band` of the mask's edge are traced; the others
// keep the mask's value.
std::vector<uint8_t> RenderCoverage(const RayScene& scene, const SilhouetteView& v,
                                    const cv::Mat* mask_distance = nullptr, float band = 0) {
  const int w = v.camera.intrinsics.width, h = v.camera.intrinsics.height;
  std::vector<uint8_t> covered(v.inside);
  const glm::vec3 origin(v.camera.Center());
  tbb::parallel_for(0, h, [&](int y) {
    for (int x = 0; x < w; ++x) {
      if (mask_distance != nullptr && std::abs(mask_distance->at<float>(y, x)) > band) continue;
      covered[size_t(y) * w + x] =
          scene.Occluded(origin, glm::vec3(v.camera.PixelRay({x + 0.5, y + 0.5})), 0.0f, 1e30f);
    }
  });
  return covered;
}

float Bilinear(const cv::Mat& m, double x, double y) {
  x -= 0.5;  // pixel centres at +0.5
  y -= 0.5;
  const int x0 = std::clamp(int(std::floor(x)), 0, m.cols - 2),
            y0 = std::clamp(int(std::floor(y)), 0, m.rows - 2);
  const float fx = float(std::clamp(x - x0, 0.0, 1.0)), fy = float(std::clamp(y - y0, 0.0, 1.0));
  return (1 - fy) * ((1 - fx) * m.at<float>(y0, x0) + fx * m.at<float>(y0, x0 + 1)) +
         fy * ((1 - fx) * m.at<float>(y0 + 1, x0) + fx * m.at<float>(y0 + 1, x0 + 1));
}

}  // namespace

void SilhouetteFitOptions::Check() const {
  if (iterations < 0) Fail("silhouette fit iterations {}: must be ≥ 0", iterations);
  if (!(grazing_deg > 0 && grazing_deg < 45)) {
    Fail("silhouette fit grazing angle {}°: must lie in (0, 45)", grazing_deg);
  }
  if (!(max_offset_px > 0)) Fail("silhouette fit max offset {} px: must be > 0", max_offset_px);
  if (spread_steps < 0) Fail("silhouette fit spread steps {}: must be ≥ 0", spread_steps);
  if (!(falloff_rings >= 0 && falloff_rings <= 32)) {
    Fail("silhouette fit falloff {} rings: must lie in [0, 32]", falloff_rings);
  }
  if (!(step > 0 && step <= 1)) Fail("silhouette fit step {}: must lie in (0, 1]", step);
}

SilhouetteAgreement MeasureSilhouettes(const Mesh& mesh, const std::vector<SilhouetteView>& views,
                                       size_t view_step) {
  SilhouetteAgreement a;
  if (views.empty() || mesh.faces.empty()) return a;
  const RayScene scene(mesh);
  size_t inside = 0, missed = 0, extra = 0;
  for (size_t i = 0; i < views.size(); i += std::max<size_t>(view_step, 1)) {
    const std::vector<uint8_t> covered = RenderCoverage(scene, views[i]);
    for (size_t k = 0; k < covered.size(); ++k) {
      const bool mask = views[i].inside[k] != 0;
      inside += mask;
      missed += mask && covered[k] == 0;
      extra += !mask && covered[k] != 0;
    }
  }
  if (inside > 0) {
    a.missed = double(missed) / double(inside);
    a.extra = double(extra) / double(inside);
  }
  return a;
}

namespace {

// Carries each measured move to the neighbours, so that the band around a contour moves
// together instead of folding at its edge: the weighted mean of the measured moves (num / den
// per vertex) within `steps` rings, 0 beyond.
std::vector<double> PlateauMoves(const VertexRings& rings, int steps, std::vector<double> num,
                                 std::vector<double> den) {
  const size_t n = num.size();
  std::vector<double> next_num(n), next_den(n);
  for (int s = 0; s < steps; ++s) {
    tbb::parallel_for(size_t(0), n, [&](size_t v) {
      double a = num[v], b = den[v];
      for (uint32_t k = rings.start[v]; k < rings.start[v + 1]; ++k) {
        a += 0.5 * num[rings.ring[k]];
        b += 0.5 * den[rings.ring[k]];
      }
      next_num[v] = a;
      next_den[v] = b;
    });
    num.swap(next_num);
    den.swap(next_den);
  }
  std::vector<double> move(n, 0.0);
  for (size_t v = 0; v < n; ++v) {
    if (den[v] > 0) move[v] = num[v] / den[v];
  }
  return move;
}

// The move field d that minimises Σ_contour w (d − t)² + Σ_edges (d_i − d_j)² + μ Σ d², with
// t = num / den and w = kContourWeight·den the contour vertices' measured moves and their
// weights, and μ = 1 / rings²: off the contours d is a screened average of its neighbours,
// falling by about 1/rings a ring, so the moved band ends smoothly. Jacobi steps from the
// measured moves.
std::vector<double> SmoothMoves(const VertexRings& rings, double falloff_rings,
                                const std::vector<double>& num, const std::vector<double>& den) {
  constexpr double kContourWeight = 4;
  const size_t n = num.size();
  const double mu = 1 / (falloff_rings * falloff_rings);
  std::vector<double> target(n), weight(n), d(n), next(n);
  for (size_t v = 0; v < n; ++v) {
    weight[v] = kContourWeight * den[v];
    target[v] = den[v] > 0 ? num[v] / den[v] : 0.0;
    d[v] = target[v];
  }
  const int steps = int(std::ceil(4 * falloff_rings * falloff_rings)) + 8;
  for (int s = 0; s < steps; ++s) {
    tbb::parallel_for(size_t(0), n, [&](size_t v) {
      double sum = weight[v] * target[v], count = weight[v] + mu;
      for (uint32_t k = rings.start[v]; k < rings.start[v + 1]; ++k) {
        sum += d[rings.ring[k]];
        count += 1;
      }
      next[v] = sum / count;
    });
    d.swap(next);
  }
  return d;
}

}  // namespace

SilhouetteFitReport FitToSilhouettes(Mesh* mesh, const std::vector<SilhouetteView>& views,
                                     const SilhouetteFitOptions& options) {
  options.Check();
  SilhouetteFitReport report;
  if (options.iterations == 0 || views.empty() || mesh->faces.empty()) return report;
  std::vector<cv::Mat> distance(views.size());
  tbb::parallel_for(size_t(0), views.size(), [&](size_t i) {
    const Intrinsics& k = views[i].camera.intrinsics;
    distance[i] = SignedEdgeDistance(views[i].inside.data(), k.width, k.height);
  });
  const VertexRings rings = BuildVertexRings(*mesh);
  const size_t n = mesh->positions.size();
  const double sin_grazing = std::sin(options.grazing_deg * M_PI / 180);
  std::vector<glm::dvec3> centres(views.size());
  for (size_t i = 0; i < views.size(); ++i) centres[i] = views[i].camera.Center();
  std::vector<double> num(n), den(n), offset_abs(n);
  std::vector<uint32_t> offset_count(n);
  std::vector<glm::vec3> normal(n, glm::vec3(0.0f));
  for (int it = 0; it < options.iterations; ++it) {
    // The mesh shares its vertices (no UV seams yet): every corner of a vertex holds the
    // same angle-weighted vertex normal.
    mesh->ComputeNormals();
    for (size_t f = 0; f < mesh->faces.size(); ++f) {
      for (int k = 0; k < 3; ++k) normal[mesh->faces[f][k]] = mesh->corner_normals[3 * f + k];
    }
    const RayScene scene(*mesh);
    float edge = 0;
    for (size_t v = 0; v < n; v += 97) {  // the longest of a sample of edges
      if (rings.start[v + 1] == rings.start[v]) continue;
      edge = std::max(
          edge, glm::length(mesh->positions[rings.ring[rings.start[v]]] - mesh->positions[v]));
    }
    // A vertex near a view's contour generator projects inside the mesh's own silhouette
    // unless it is the outermost one there (by R·(1 − cos a) for a normal a off grazing): the
    // offset to move by is between the mesh's rendered edge and the mask's, both measured at
    // the vertex's projection. Measured from the vertex itself, it grew a sphere that matched
    // its masks by 0.06 % of its radius each iteration.
    std::fill(num.begin(), num.end(), 0.0);
    std::fill(den.begin(), den.end(), 0.0);
    std::fill(offset_abs.begin(), offset_abs.end(), 0.0);
    std::fill(offset_count.begin(), offset_count.end(), 0u);
    const float band = float(options.max_offset_px) + 3;
    for (size_t i = 0; i < views.size(); ++i) {
      const Camera& cam = views[i].camera;
      const glm::dvec3& centre = centres[i];
      const std::vector<uint8_t> covered = RenderCoverage(scene, views[i], &distance[i], band);
      const cv::Mat mesh_distance =
          SignedEdgeDistance(covered.data(), cam.intrinsics.width, cam.intrinsics.height);
      tbb::parallel_for(size_t(0), n, [&](size_t v) {
        if (rings.boundary[v]) return;
        const glm::dvec3 p(mesh->positions[v]), nv(normal[v]);
        const double range = glm::length(p - centre);
        const glm::dvec3 ray = (p - centre) / range;
        const double grazing = std::abs(glm::dot(ray, nv));
        if (grazing > sin_grazing) return;
        glm::dvec2 pixel;
        double depth = 0;
        if (!cam.Project(p, &pixel, &depth)) return;
        const double to_mask = Bilinear(distance[i], pixel.x, pixel.y);
        if (std::abs(to_mask) > options.max_offset_px) return;
        const double s = to_mask - Bilinear(mesh_distance, pixel.x, pixel.y);
        if (std::abs(s) > options.max_offset_px) return;
        if (scene.Occluded(glm::vec3(centre), glm::vec3(ray), 0.0f, float(range) - 2 * edge)) {
          return;
        }
        // Moving along the normal (perpendicular to the ray here) by t moves the projection
        // by t·f/depth pixels towards the outside of the silhouette.
        const double weight = 1 - grazing / sin_grazing;
        num[v] += weight * (-s * depth / cam.intrinsics.fx);
        den[v] += weight;
        offset_abs[v] += std::abs(s);
        ++offset_count[v];
      });
    }
    size_t contour = 0;
    double offset_sum = 0;
    for (size_t v = 0; v < n; ++v) {
      if (offset_count[v] == 0) continue;
      ++contour;
      offset_sum += offset_abs[v] / offset_count[v];
    }
    if (it == 0 && contour > 0) report.mean_offset_px = offset_sum / double(contour);
    report.contour_vertices = contour;
    const std::vector<double> move = options.falloff_rings > 0
                                         ? SmoothMoves(rings, options.falloff_rings, num, den)
                                         : PlateauMoves(rings, options.spread_steps, num, den);
    tbb::parallel_for(size_t(0), n, [&](size_t v) {
      mesh->positions[v] += float(options.step * move[v]) * normal[v];
    });
  }
  mesh->ComputeNormals();
  return report;
}

void SurfaceRefinementOptions::Check() const {
  bilateral.Check();
  smoothing.Check();
  silhouette_fit.Check();
}

SilhouetteFitReport RefineSurface(Mesh* mesh, const std::vector<SilhouetteView>& views,
                                  const SurfaceRefinementOptions& options) {
  options.Check();
  const auto smooth = [&] {
    FilterNormalsBilateral(mesh, options.bilateral);
    SmoothTaubin(mesh, options.smoothing);
  };
  SilhouetteFitReport report;
  if (!views.empty() && options.silhouette_fit.iterations > 0) {
    if (options.smooth_before_fit) smooth();
    report = FitToSilhouettes(mesh, views, options.silhouette_fit);
  }
  smooth();
  return report;
}

}  // namespace relume
