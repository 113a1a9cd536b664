#include "relume/fitting.h"

#include <chrono>
#include <cmath>

#include <ceres/tiny_solver.h>
#include <ceres/tiny_solver_autodiff_function.h>
#include <spdlog/spdlog.h>
#include <tbb/parallel_for.h>

#include "relume/brdf.h"
#include "relume/error.h"
#include "relume/stage.h"

namespace relume {

void FitOptions::Check() const {
  if (max_iterations < 1 || max_iterations > 1000) Fail("--iterations must be in [1, 1000]");
  if (min_samples < 1) Fail("--min-samples must be at least 1");
  if (!(min_alpha > 0 && min_alpha < max_alpha && max_alpha <= 1.0f)) {
    Fail("alpha bounds must satisfy 0 < min < max <= 1");
  }
}

namespace {

// The per-sample quantities the model needs, precomputed once per texel.
struct FitSample {
  float irradiance;  // E (n.l) / r^2
  float n_dot_l, n_dot_v, n_dot_h;
  glm::vec3 radiance;
  float weight;      // 1 / expected noise scale of this measurement
};

// Cauchy-robust residual: sign(r) sqrt(log(1 + r^2)), so a misregistered sample (an
// occlusion edge, a texture edge) pulls far less than a squared error would let it.
template <typename T>
T Robust(const T& r) {
  using std::log1p;
  using std::sqrt;
  if (r * r < T(1e-12)) return r;
  return r < T(0) ? -sqrt(log1p(r * r)) : sqrt(log1p(r * r));
}

// Residuals of the model over a texel's samples, then the prior's: parameters rho_d (3),
// F0 (3), log alpha.
struct TexelCost {
  static constexpr int kParams = 7;
  static constexpr int kPriorResiduals = 7;
  const std::vector<FitSample>* samples;
  bool smith_g;
  glm::vec3 diffuse_prior;
  float f0_prior, log_alpha_prior;
  float diffuse_sigma, f0_sigma, log_alpha_sigma;

  int NumResiduals() const { return int(samples->size()) * 3 + kPriorResiduals; }

  template <typename T>
  bool operator()(const T* p, T* residuals) const {
    using std::exp;
    const T alpha = exp(p[6]);
    for (size_t i = 0; i < samples->size(); ++i) {
      const FitSample& s = (*samples)[i];
      T lobe = GgxD(T(s.n_dot_h), alpha) / (T(4) * T(s.n_dot_l) * T(s.n_dot_v));
      if (smith_g) lobe *= GgxSmithG1(T(s.n_dot_l), alpha) * GgxSmithG1(T(s.n_dot_v), alpha);
      for (int c = 0; c < 3; ++c) {
        const T predicted = T(s.irradiance) * (p[c] / T(kPi) + p[3 + c] * lobe);
        residuals[3 * i + c] = Robust((predicted - T(s.radiance[c])) * T(s.weight));
      }
    }
    T* prior = residuals + 3 * samples->size();
    for (int c = 0; c < 3; ++c) {
      prior[c] = (p[c] - T(diffuse_prior[c])) / T(diffuse_sigma);
      prior[3 + c] = (p[3 + c] - T(f0_prior)) / T(f0_sigma);
    }
    prior[6] = (p[6] - T(log_alpha_prior)) / T(log_alpha_sigma);
    return true;
  }
};

float Lobe(const FitSample& s, float alpha, bool smith_g) {
  float lobe = GgxD(s.n_dot_h, alpha) / (4.0f * s.n_dot_l * s.n_dot_v);
  if (smith_g) lobe *= GgxSmithG1(s.n_dot_l, alpha) * GgxSmithG1(s.n_dot_v, alpha);
  return lobe;
}

// For a fixed alpha and rho_d, the best F0 per channel is linear least squares; used to pick a
// starting alpha from a coarse grid so LM starts in the right basin.
double GridCost(const std::vector<FitSample>& samples, const glm::vec3& rho, float alpha,
                bool smith_g, glm::vec3* f0) {
  glm::dvec3 num(0.0), den(0.0);
  for (const FitSample& s : samples) {
    const double a = s.irradiance * Lobe(s, alpha, smith_g) * s.weight;
    for (int c = 0; c < 3; ++c) {
      const double b = (s.radiance[c] - s.irradiance * rho[c] / kPi) * s.weight;
      num[c] += a * b;
      den[c] += a * a;
    }
  }
  for (int c = 0; c < 3; ++c) (*f0)[c] = den[c] > 0 ? float(std::max(0.0, num[c] / den[c])) : 0.0f;
  double cost = 0;
  for (const FitSample& s : samples) {
    const float lobe = Lobe(s, alpha, smith_g);
    for (int c = 0; c < 3; ++c) {
      const double r = (s.irradiance * (rho[c] / kPi + (*f0)[c] * lobe) - s.radiance[c]) * s.weight;
      cost += r * r;
    }
  }
  return cost;
}

}  // namespace

TexelFit FitTexel(const glm::vec3& x, const glm::vec3& n, const Observation* obs, size_t count,
                  const std::vector<PhotoGeometry>& photos, double flash_intensity,
                  const glm::vec3& diffuse_estimate, const FitOptions& options) {
  std::vector<FitSample> samples;
  samples.reserve(count);
  for (size_t i = 0; i < count; ++i) {
    const SampleGeometry g = ObservationGeometry(x, n, photos[obs[i].photo]);
    if (g.n_dot_l <= 0.02f || g.n_dot_v <= 0.02f) continue;
    const float luminance = glm::dot(obs[i].radiance, glm::vec3(0.2126f, 0.7152f, 0.0722f));
    // Noise grows with the signal (JPEG, photon noise); this keeps highlights from swamping
    // the diffuse samples while still letting them set F0 and alpha.
    samples.push_back({float(flash_intensity * g.n_dot_l / g.r2), g.n_dot_l, g.n_dot_v,
                       std::max(g.n_dot_h, 0.0f), obs[i].radiance,
                       1.0f / (options.noise_floor + options.noise_relative * luminance)});
  }
  TexelFit fit;
  fit.samples = int(samples.size());
  fit.material.diffuse_albedo = diffuse_estimate;
  fit.material.specular_f0 = glm::vec3(options.prior_f0);
  fit.material.alpha = options.prior_alpha;
  if (int(samples.size()) < options.min_samples) return fit;

  float best_alpha = options.prior_alpha;
  glm::vec3 best_f0(options.prior_f0);
  double best_cost = std::numeric_limits<double>::max();
  for (float alpha : {0.02f, 0.05f, 0.1f, 0.17f, 0.25f, 0.35f, 0.5f, 0.7f, 1.0f}) {
    glm::vec3 f0;
    const double cost = GridCost(samples, diffuse_estimate, alpha, options.smith_g, &f0);
    if (cost < best_cost) {
      best_cost = cost;
      best_alpha = alpha;
      best_f0 = f0;
    }
  }

  using Solver = ceres::TinySolver<
      ceres::TinySolverAutoDiffFunction<TexelCost, Eigen::Dynamic, TexelCost::kParams>>;
  TexelCost cost{&samples,
                 options.smith_g,
                 diffuse_estimate,
                 options.prior_f0,
                 std::log(options.prior_alpha),
                 options.prior_diffuse_sigma,
                 options.prior_f0_sigma,
                 options.prior_log_alpha_sigma};
  ceres::TinySolverAutoDiffFunction<TexelCost, Eigen::Dynamic, TexelCost::kParams> function(cost);
  Eigen::Matrix<double, TexelCost::kParams, 1> p;
  p << diffuse_estimate.x, diffuse_estimate.y, diffuse_estimate.z, best_f0.x, best_f0.y,
      best_f0.z, std::log(best_alpha);
  Solver solver;
  solver.options.max_num_iterations = options.max_iterations;
  solver.Solve(function, &p);

  Material& m = fit.material;
  const bool finite = p.allFinite();
  if (finite) {
    m.diffuse_albedo = glm::clamp(glm::vec3(p[0], p[1], p[2]), 0.0f, 1.0f);
    m.specular_f0 = glm::clamp(glm::vec3(p[3], p[4], p[5]), 0.0f, 1.0f);
    m.alpha = std::clamp(float(std::exp(p[6])), options.min_alpha, options.max_alpha);
  } else {
    m.specular_f0 = best_f0;
    m.alpha = best_alpha;
  }
  // Error: RMS of residuals relative to the mean measured radiance.
  double sum_sq = 0, sum_signal = 0;
  for (const FitSample& s : samples) {
    const float lobe = Lobe(s, m.alpha, options.smith_g);
    for (int c = 0; c < 3; ++c) {
      const double predicted = s.irradiance * (m.diffuse_albedo[c] / kPi + m.specular_f0[c] * lobe);
      sum_sq += (predicted - s.radiance[c]) * (predicted - s.radiance[c]);
      sum_signal += s.radiance[c];
    }
  }
  const double n_values = 3.0 * samples.size();
  fit.rms_error = float(std::sqrt(sum_sq / n_values) / std::max(sum_signal / n_values, 1e-4));
  fit.confidence = std::min(1.0f, float(samples.size()) / (3.0f * options.min_samples));
  return fit;
}

MaterialMaps FitMaterials(const TexelAtlas& atlas, const SampleStack& samples,
                          const std::vector<PhotoGeometry>& photos, double flash_intensity,
                          const Image& diffuse_estimate, const FitOptions& options,
                          FitSummary* summary) {
  options.Check();
  const auto start = std::chrono::steady_clock::now();
  const int res = atlas.resolution;
  MaterialMaps maps;
  maps.diffuse_albedo = Image(res, res, 3);
  maps.specular_f0 = Image(res, res, 3);
  maps.ggx_alpha = Image(res, res, 1);
  maps.normal = Image(res, res, 3);
  maps.fit_error = Image(res, res, 1);
  maps.confidence = Image(res, res, 1);
  std::vector<uint8_t> fitted(atlas.Count(), 0);
  std::vector<float> errors(atlas.Count(), 0.0f);
  Progress progress("texels fitted", atlas.Count());
  tbb::parallel_for(tbb::blocked_range<size_t>(0, atlas.Count(), 256),
                    [&](const tbb::blocked_range<size_t>& range) {
    for (size_t t = range.begin(); t != range.end(); ++t) {
      const uint32_t texel = atlas.texel_of_index[t];
      const int x = int(texel % res), y = int(texel / res);
      const TexelFit fit = FitTexel(atlas.positions[t], atlas.normals[t], samples.Begin(t),
                                    samples.CountAt(t), photos, flash_intensity,
                                    diffuse_estimate.Rgb(x, y), options);
      maps.diffuse_albedo.SetRgb(x, y, fit.material.diffuse_albedo);
      maps.specular_f0.SetRgb(x, y, fit.material.specular_f0);
      maps.ggx_alpha.At(x, y, 0) = fit.material.alpha;
      maps.normal.SetRgb(x, y, atlas.normals[t]);
      maps.fit_error.At(x, y, 0) = fit.rms_error;
      maps.confidence.At(x, y, 0) = fit.confidence;
      fitted[t] = fit.samples >= options.min_samples;
      errors[t] = fit.rms_error;
    }
    progress.Advance(range.size());
  });
  progress.Done();
  if (summary) {
    summary->texels = atlas.Count();
    summary->fitted = 0;
    double error_sum = 0;
    for (size_t t = 0; t < atlas.Count(); ++t) {
      if (!fitted[t]) continue;
      ++summary->fitted;
      error_sum += errors[t];
    }
    summary->mean_rms_error = summary->fitted ? error_sum / summary->fitted : 0.0;
    summary->seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  }
  return maps;
}

}  // namespace relume
