#include "relume/fitting.h"

#include <algorithm>
#include <cmath>
#include <type_traits>

#include <ceres/tiny_solver.h>
#include <ceres/tiny_solver_autodiff_function.h>

#include "relume/brdf.h"
#include "relume/error.h"
#include "relume/image.h"

namespace relume {

void FitOptions::Check() const {
  if (max_iterations < 1 || max_iterations > 1000) Fail("--iterations must be in [1, 1000]");
  if (min_samples < 1) Fail("--min-samples must be at least 1");
  if (fill_neighbours < 0 || fill_neighbours > 64) Fail("--fill-neighbours must be in [0, 64]");
  if (!(min_alpha > 0 && min_alpha < max_alpha && max_alpha <= 1.0f)) {
    Fail("alpha bounds must satisfy 0 < min < max <= 1");
  }
  if (!(normal_prior_sigma > 0) || !(neighbourhood_normal_sigma > 0)) {
    Fail("the normal priors' widths must be positive");
  }
  if (!(noise_floor > 0)) Fail("--noise-floor must be positive");
  if (!(noise_relative >= 0)) Fail("--noise-relative must not be negative");
  if (!(robust_scale > 0)) Fail("--robust-scale must be positive");
  if (!(grazing_diffuse_noise >= 0)) Fail("--grazing-diffuse-noise must not be negative");
  if (!(reflection_noise >= 0)) Fail("--reflection-noise must not be negative");
  if (!(view_weight_exponent >= 0 && view_weight_exponent <= 16)) {
    Fail("--view-weight-exponent must be in [0, 16]");
  }
  if (neighbourhood_radius < 0 || neighbourhood_radius > 32) {
    Fail("--neighbourhood-radius must be in [0, 32]");
  }
  if (neighbourhood_normal_radius < 0 || neighbourhood_normal_radius > 32) {
    Fail("--neighbourhood-normal-radius must be in [0, 32]");
  }
  if (!(prior_f0_sigma > 0)) Fail("--dielectric-f0-prior must be positive");
  if (!(prior_log_alpha_sigma > 0)) Fail("--dielectric-alpha-prior must be positive");
  if (!(neighbourhood_f0_sigma > 0)) Fail("--neighbourhood-f0-prior must be positive");
  if (!(neighbourhood_log_alpha_sigma > 0)) Fail("--neighbourhood-alpha-prior must be positive");
  if (region_radius < 0 || region_radius > 64) Fail("--region-radius must be in [0, 64]");
  if (!(region_min_confidence >= 0 && region_min_confidence <= 1)) {
    Fail("--region-min-confidence must be in [0, 1]");
  }
  if (!(region_albedo_tolerance >= 0)) Fail("--region-albedo-tolerance must not be negative");
  if (region_min_texels < 1) Fail("the region prior needs at least one texel");
  if (!(region_max_extra_error >= 0)) Fail("the region prior's error margin must not be negative");
  if (!(metal_f0 > 0 && metal_f0 <= 1)) Fail("--metal-f0 must be in (0, 1]");
  if (!(metal_max_diffuse >= 0 && metal_max_diffuse <= 1)) {
    Fail("--metal-max-diffuse must be in [0, 1]");
  }
  if (!(metal_f0_sigma > 0) || !(metal_diffuse_sigma > 0)) {
    Fail("the metal prior's widths must be positive");
  }
}

namespace {

// The metal hypothesis is given up when its best alpha-grid start costs this many times the
// dielectric's best start.
constexpr double kHopelessStartRatio = 4.0;
// The F0 prior's width under which a metal's hue is taken from a refit with F0 this free.
constexpr float kHueF0Sigma = 0.2f;
// LogAlphaSpread where the samples do not fix alpha at all.
constexpr double kUnconstrainedSpread = 10.0;
// The confidence measures the peak's coverage against alpha * exp(-this * LogAlphaSpread).
// Half a spread: on suzanne_dielectric the texels it calls confident then have alpha's median
// error 0.020 (0.029 against the fitted alpha alone), on torus_metal the confident metal
// texels facing down have F0 wrong by half at 1.9 % (5.5 %). A whole spread would take a
// quarter more of suzanne's texels out of the region prior's donors.
constexpr double kCoverageSpreads = 0.5;

// The per-sample quantities the model needs, precomputed once per texel.
struct FitSample {
  uint32_t photo;    // the observation's photo
  float irradiance;  // E (n.l) / r^2
  float n_dot_l, n_dot_v, n_dot_h;
  glm::vec3 radiance;
  float weight;         // 1 / expected noise scale of this measurement
  uint32_t censored;    // bit c: channel c clipped, only a prediction below it is an error
  glm::vec3 l, v, h;    // unit directions to the flash and camera, and their halfway vector
  float e_over_r2;      // E / r^2
  glm::vec3 indirect;   // flash irradiance off the rest of the object (lights the diffuse term)
  glm::vec3 reflected;  // radiance of the flash-lit object in the mirror direction (times F0)
};

// The cosines of every sample against normal `n` (after the fit moved it).
void Reshade(const glm::vec3& n, std::vector<FitSample>* samples) {
  for (FitSample& s : *samples) {
    s.n_dot_l = std::max(glm::dot(n, s.l), 1e-3f);
    s.n_dot_v = std::max(glm::dot(n, s.v), 1e-3f);
    s.n_dot_h = std::max(glm::dot(n, s.h), 0.0f);
    s.irradiance = s.e_over_r2 * s.n_dot_l;
  }
}

// An orthonormal tangent frame of `n`: the normal correction's two degrees of freedom.
void TangentFrame(const glm::vec3& n, glm::vec3* t1, glm::vec3* t2) {
  const glm::vec3 a = std::abs(n.x) < 0.9f ? glm::vec3(1, 0, 0) : glm::vec3(0, 1, 0);
  *t1 = glm::normalize(glm::cross(n, a));
  *t2 = glm::cross(n, *t1);
}

template <typename T>
T Residual(const T& predicted, const FitSample& s, int c) {
  T diff = predicted - T(s.radiance[c]);
  if (((s.censored >> c) & 1u) != 0 && diff > T(0)) diff = T(0);
  return diff * T(s.weight);
}

// Cauchy-robust residual: sign(r) sqrt(log(1 + r^2)), so a misregistered sample (an
// occlusion edge, a texture edge) pulls far less than a squared error would let it.
template <typename T>
T Robust(const T& r) {
  using std::log1p;
  using std::sqrt;
  if (r * r < T(1e-12)) return r;
  return r < T(0) ? -sqrt(log1p(r * r)) : sqrt(log1p(r * r));
}

// F0's factor in the model at a sample's fixed geometry: D(h) [G1(l) G1(v)] / (4 (n.l)(n.v)).
template <typename T>
T Lobe(const FitSample& s, const T& alpha, bool smith_g) {
  T lobe = GgxD(T(s.n_dot_h), alpha) / (T(4) * T(s.n_dot_l) * T(s.n_dot_v));
  if (smith_g) lobe *= GgxSmithG1(T(s.n_dot_l), alpha) * GgxSmithG1(T(s.n_dot_v), alpha);
  return lobe;
}

// Residuals of the model over a texel's samples, then the prior's: parameters rho_d (3),
// F0 (3), log alpha and, with kRefineNormal, the normal's offsets along its tangent frame
// (a, b: n' = normalize(n + a t1 + b t2), pulled towards 0 by the prior). The flash moves
// with the camera, so the diffuse shading (n'.l_i) of many photos pins the normal down the way
// photometric stereo does.
template <bool kRefineNormal>
struct TexelCost {
  static constexpr int kParams = kRefineNormal ? 9 : 7;
  static constexpr int kPriorResiduals = kParams;
  const std::vector<FitSample>* samples;
  bool smith_g;
  float robust_scale;
  TexelPrior prior;
  glm::vec3 n{0.0f}, t1{0.0f}, t2{0.0f};
  float normal_sigma = 1.0f;

  int NumResiduals() const { return int(samples->size()) * 3 + kPriorResiduals; }

  // With the normal fixed the lobe depends on log alpha alone: differentiate it in one
  // dimension and place the derivative in the full jet (the fit's hot loop; a 7-wide jet
  // through D and G costs several times more).
  template <typename T>
  T LobeOfLogAlpha(const FitSample& s, const T& log_alpha) const {
    if constexpr (std::is_same_v<T, double>) {
      return Lobe(s, std::exp(log_alpha), smith_g);
    } else {
      using Jet1 = ceres::Jet<double, 1>;
      const Jet1 lobe = Lobe(s, ceres::exp(Jet1(log_alpha.a, 0)), smith_g);
      T out(lobe.a);
      out.v = log_alpha.v * lobe.v[0];  // chain rule through log alpha's own jet
      return out;
    }
  }

  template <typename T>
  bool operator()(const T* p, T* residuals) const {
    using std::exp;
    using std::sqrt;
    const T alpha = exp(p[6]);
    T nx = T(n.x), ny = T(n.y), nz = T(n.z);
    if constexpr (kRefineNormal) {
      nx += p[7] * T(t1.x) + p[8] * T(t2.x);
      ny += p[7] * T(t1.y) + p[8] * T(t2.y);
      nz += p[7] * T(t1.z) + p[8] * T(t2.z);
      const T norm = sqrt(nx * nx + ny * ny + nz * nz);
      nx /= norm, ny /= norm, nz /= norm;
    }
    auto cosine = [&](const glm::vec3& d, const T& floor) {
      const T c = nx * T(d.x) + ny * T(d.y) + nz * T(d.z);
      return c < floor ? floor : c;
    };
    for (size_t i = 0; i < samples->size(); ++i) {
      const FitSample& s = (*samples)[i];
      T n_dot_l = T(s.n_dot_l), n_dot_v = T(s.n_dot_v), n_dot_h = T(s.n_dot_h);
      T irradiance = T(s.irradiance);
      if constexpr (kRefineNormal) {
        n_dot_l = cosine(s.l, T(1e-3));
        n_dot_v = cosine(s.v, T(1e-3));
        n_dot_h = cosine(s.h, T(0));
        irradiance = T(s.e_over_r2) * n_dot_l;
      }
      T lobe;
      if constexpr (kRefineNormal) {
        lobe = GgxD(n_dot_h, alpha) / (T(4) * n_dot_l * n_dot_v);
        if (smith_g) lobe *= GgxSmithG1(n_dot_l, alpha) * GgxSmithG1(n_dot_v, alpha);
      } else {
        lobe = LobeOfLogAlpha(s, p[6]);
      }
      for (int c = 0; c < 3; ++c) {
        const T predicted = (irradiance + T(s.indirect[c])) * p[c] / T(kPi) +
                            p[3 + c] * (irradiance * lobe + T(s.reflected[c]));
        residuals[3 * i + c] =
            T(robust_scale) * Robust(Residual(predicted, s, c) / T(robust_scale));
      }
    }
    T* r = residuals + 3 * samples->size();
    for (int c = 0; c < 3; ++c) {
      r[c] = (p[c] - T(prior.diffuse[c])) / T(prior.diffuse_sigma);
      r[3 + c] = (p[3 + c] - T(prior.f0[c])) / T(prior.f0_sigma);
    }
    r[6] = (p[6] - T(prior.log_alpha)) / T(prior.log_alpha_sigma);
    if constexpr (kRefineNormal) {
      r[7] = p[7] / T(normal_sigma);
      r[8] = p[8] / T(normal_sigma);
    }
    return true;
  }
};

// How narrowly the samples fix log alpha at the solution `p`: its marginal standard deviation
// under the Gauss–Newton approximation, with alpha's own prior left out (those on rho_d and F0
// stay: seen only in its tail, where the data fix F0 alpha^2 alone, a lobe could otherwise
// trade width for brightness without bound).
template <typename Function, typename Params>
double LogAlphaSpread(const Function& function, const Params& p, const TexelPrior& prior) {
  constexpr int kParams = Params::RowsAtCompileTime;
  Eigen::VectorXd residuals(function.NumResiduals());
  Eigen::Matrix<double, Eigen::Dynamic, kParams> jacobian(function.NumResiduals(), kParams);
  if (!function(p.data(), residuals.data(), jacobian.data())) return kUnconstrainedSpread;
  Eigen::Matrix<double, kParams, kParams> information = jacobian.transpose() * jacobian;
  information(6, 6) -= 1.0 / (double(prior.log_alpha_sigma) * prior.log_alpha_sigma);
  information.diagonal().array() += 1e-9;
  const Eigen::LDLT<Eigen::Matrix<double, kParams, kParams>> ldlt(information);
  if (ldlt.info() != Eigen::Success) return kUnconstrainedSpread;
  const Params unit = Params::Unit(6);
  const double variance = unit.dot(ldlt.solve(unit));
  return variance > 0 && std::isfinite(variance)
             ? std::min(std::sqrt(variance), kUnconstrainedSpread)
             : kUnconstrainedSpread;
}

// One hypothesis's solution: rho_d, F0, log alpha and the normal offsets (zero without
// refinement), and its cost (prior included; infinite where it was not solved).
struct TexelSolution {
  Eigen::Matrix<double, 9, 1> params = Eigen::Matrix<double, 9, 1>::Zero();
  double cost = std::numeric_limits<double>::max();
  bool Solved() const { return cost < std::numeric_limits<double>::max(); }
};

// TinySolver's autodiff wrapper keeps a reference to the functor: the cost must outlive it.
template <bool kRefineNormal>
using TexelFunction = ceres::TinySolverAutoDiffFunction<TexelCost<kRefineNormal>, Eigen::Dynamic,
                                                        TexelCost<kRefineNormal>::kParams>;

// The residuals of `samples` under `prior` about normal `n`, as the LM sees them.
template <bool kRefineNormal>
TexelCost<kRefineNormal> MakeTexelCost(const std::vector<FitSample>& samples,
                                       const TexelPrior& prior, const glm::vec3& n,
                                       const FitOptions& options) {
  TexelCost<kRefineNormal> cost{&samples, options.smith_g, options.robust_scale, prior};
  cost.n = n;
  TangentFrame(n, &cost.t1, &cost.t2);
  cost.normal_sigma = prior.normal_sigma;
  return cost;
}

// LogAlphaSpread of a solved hypothesis.
template <bool kRefineNormal>
double SolutionSpread(const std::vector<FitSample>& samples, const TexelPrior& prior,
                      const glm::vec3& n, const FitOptions& options,
                      const TexelSolution& solution) {
  const Eigen::Matrix<double, TexelCost<kRefineNormal>::kParams, 1> p =
      solution.params.template head<TexelCost<kRefineNormal>::kParams>();
  const TexelCost<kRefineNormal> cost = MakeTexelCost<kRefineNormal>(samples, prior, n, options);
  return LogAlphaSpread(TexelFunction<kRefineNormal>(cost), p, prior);
}

// Levenberg–Marquardt from `start` (rho_d, F0, log alpha).
template <bool kRefineNormal>
TexelSolution SolveTexel(const std::vector<FitSample>& samples, const TexelPrior& prior,
                         const glm::vec3& n, const Eigen::Matrix<double, 7, 1>& start,
                         const FitOptions& options) {
  using Cost = TexelCost<kRefineNormal>;
  const Cost cost = MakeTexelCost<kRefineNormal>(samples, prior, n, options);
  TexelFunction<kRefineNormal> function(cost);
  Eigen::Matrix<double, Cost::kParams, 1> p;
  p.template head<7>() = start;
  if constexpr (kRefineNormal) p.template tail<2>().setZero();
  ceres::TinySolver<TexelFunction<kRefineNormal>> solver;
  solver.options.max_num_iterations = options.max_iterations;
  solver.Solve(function, &p);
  TexelSolution out;
  out.params.template head<Cost::kParams>() = p;
  out.cost = solver.summary.final_cost;
  return out;
}

// For a fixed alpha and rho_d, the best F0 per channel is linear least squares; used to pick a
// starting alpha from a coarse grid (prior included) so LM starts in the right basin.
double GridCost(const std::vector<FitSample>& samples, const TexelPrior& prior, float alpha,
                bool smith_g, glm::vec3* f0) {
  thread_local std::vector<float> lobes;
  lobes.resize(samples.size());
  glm::dvec3 num(0.0), den(0.0);
  for (size_t i = 0; i < samples.size(); ++i) {
    const FitSample& s = samples[i];
    lobes[i] = Lobe(s, alpha, smith_g);
    for (int c = 0; c < 3; ++c) {
      if (((s.censored >> c) & 1u) != 0) continue;
      const double a = (s.irradiance * lobes[i] + s.reflected[c]) * s.weight;
      const double b =
          (s.radiance[c] - (s.irradiance + s.indirect[c]) * prior.diffuse[c] / kPi) * s.weight;
      num[c] += a * b;
      den[c] += a * a;
    }
  }
  const double f0_weight = 1.0 / (double(prior.f0_sigma) * prior.f0_sigma);
  for (int c = 0; c < 3; ++c) {
    (*f0)[c] = float(std::max(0.0, (num[c] + f0_weight * prior.f0[c]) / (den[c] + f0_weight)));
  }
  double cost = 0;
  for (size_t i = 0; i < samples.size(); ++i) {
    const FitSample& s = samples[i];
    for (int c = 0; c < 3; ++c) {
      const double r = Residual(double((s.irradiance + s.indirect[c]) * prior.diffuse[c] / kPi +
                                       (*f0)[c] * (s.irradiance * lobes[i] + s.reflected[c])),
                                s, c);
      cost += r * r;
    }
  }
  const double da = (std::log(alpha) - prior.log_alpha) / prior.log_alpha_sigma;
  cost += da * da;
  for (int c = 0; c < 3; ++c) {
    const double df = ((*f0)[c] - prior.f0[c]) / prior.f0_sigma;
    cost += df * df;
  }
  return cost;
}

// How much of the specular peak the samples saw: 1 when a halfway vector lies within
// tan(theta_h) <= alpha of the normal (where D is still a quarter of its peak), falling to 0 at
// 3 alpha (a hundredth): beyond it only the lobe's tail was measured, which fixes F0 alpha^2
// but neither alone.
float LobeCoverage(const std::vector<FitSample>& samples, float alpha) {
  float min_tan = std::numeric_limits<float>::max();
  for (const FitSample& s : samples) {
    const float c = std::max(s.n_dot_h, 1e-3f);
    min_tan = std::min(min_tan, std::sqrt(std::max(0.0f, 1.0f - c * c)) / c);
  }
  return std::clamp((3.0f - min_tan / alpha) / 2.0f, 0.0f, 1.0f);
}

// The samples of a texel at x with normal n as the model sees them: geometry, radiance and
// weight (1 / the measurement's expected noise, times n.v to the view-weight exponent).
// Grazing samples (either cosine at most 0.02) are left out.
std::vector<FitSample> MakeFitSamples(const glm::vec3& x, const glm::vec3& n,
                                      const Observation* obs, size_t count,
                                      const std::vector<PhotoGeometry>& photos,
                                      double flash_intensity, const TexelPrior& prior,
                                      const FitOptions& options, const glm::vec3* indirect,
                                      const glm::vec3* reflected) {
  std::vector<FitSample> samples;
  samples.reserve(count);
  const float prior_diffuse_luminance = Luminance(prior.diffuse);
  for (size_t i = 0; i < count; ++i) {
    const SampleGeometry g = ObservationGeometry(x, n, photos[obs[i].photo]);
    if (g.n_dot_l <= 0.02f || g.n_dot_v <= 0.02f) continue;
    const float luminance = Luminance(obs[i].radiance);
    const float irradiance = float(flash_intensity * g.n_dot_l / g.r2);
    const float diffuse = irradiance * prior_diffuse_luminance / float(kPi);
    // Noise grows with the signal (JPEG, photon noise); this keeps highlights from swamping
    // the diffuse samples while still letting them set F0 and alpha.
    const float noise =
        options.noise_floor + options.noise_relative * luminance +
        options.grazing_diffuse_noise * (1.0f / g.n_dot_v - 1.0f) * diffuse +
        (reflected ? options.reflection_noise * prior.reflection_f0 * Luminance(reflected[i])
                   : 0.0f);
    samples.push_back({obs[i].photo, irradiance, g.n_dot_l, g.n_dot_v, std::max(g.n_dot_h, 0.0f),
                       obs[i].radiance, std::pow(g.n_dot_v, options.view_weight_exponent) / noise,
                       obs[i].saturated, g.l, g.v, g.h, float(flash_intensity / g.r2),
                       indirect ? indirect[i] : glm::vec3(0.0f),
                       reflected ? reflected[i] : glm::vec3(0.0f)});
  }
  return samples;
}

}  // namespace

TexelFit FitTexel(const glm::vec3& x, const glm::vec3& n, const Observation* obs, size_t count,
                  const std::vector<PhotoGeometry>& photos, double flash_intensity,
                  const glm::vec3& diffuse_estimate, const FitOptions& options) {
  return FitTexel(x, n, obs, count, photos, flash_intensity,
                  DielectricPrior(diffuse_estimate, options), options);
}

TexelPrior DielectricPrior(const glm::vec3& diffuse, const FitOptions& options) {
  TexelPrior prior;
  prior.diffuse = diffuse;
  prior.f0 = glm::vec3(options.prior_f0);
  prior.log_alpha = std::log(options.prior_alpha);
  prior.diffuse_sigma = options.prior_diffuse_sigma;
  prior.f0_sigma = options.prior_f0_sigma;
  prior.log_alpha_sigma = options.prior_log_alpha_sigma;
  prior.normal_sigma = options.normal_prior_sigma;
  return prior;
}

TexelPrior MetalPrior(const TexelPrior& base, const glm::vec3& f0_colour,
                      const FitOptions& options) {
  TexelPrior prior = base;
  prior.diffuse = glm::vec3(0.0f);
  prior.diffuse_sigma = options.metal_diffuse_sigma;
  const float peak = std::max({f0_colour.x, f0_colour.y, f0_colour.z, 1e-3f});
  prior.f0 = glm::clamp(f0_colour * (options.metal_f0 / peak), 0.0f, 1.0f);
  prior.f0_sigma = options.metal_f0_sigma;
  return prior;
}

TexelFit FitTexel(const glm::vec3& x, const glm::vec3& mesh_normal, const Observation* obs,
                  size_t count, const std::vector<PhotoGeometry>& photos, double flash_intensity,
                  const TexelPrior& prior, const FitOptions& options, const glm::vec3* indirect,
                  const glm::vec3* reflected) {
  const glm::vec3 n = options.refine_normals && glm::dot(prior.normal, prior.normal) > 0.5f
                          ? prior.normal
                          : mesh_normal;
  std::vector<FitSample> samples = MakeFitSamples(x, n, obs, count, photos, flash_intensity, prior,
                                                  options, indirect, reflected);
  TexelFit fit;
  fit.samples = int(samples.size());
  fit.normal = n;
  fit.material.diffuse_albedo = prior.diffuse;
  fit.material.specular_f0 = prior.f0;
  fit.material.alpha = std::exp(prior.log_alpha);
  if (int(samples.size()) < options.min_samples) return fit;

  // A start in the right basin (a coarse alpha grid), then LM, under `hypothesis`'s prior.
  // `grid_cost` (when given) receives the start's cost; above `give_up_above` the LM is not run.
  // Unsolved (given up, or the LM diverged), it returns the start at infinite cost.
  auto solve = [&](const TexelPrior& hypothesis, double* grid_cost,
                   double give_up_above = std::numeric_limits<double>::max()) {
    float best_alpha = std::exp(hypothesis.log_alpha);
    glm::vec3 best_f0 = hypothesis.f0;
    double best_cost = std::numeric_limits<double>::max();
    for (float alpha : {0.02f, 0.05f, 0.1f, 0.17f, 0.25f, 0.35f, 0.5f, 0.7f, 1.0f}) {
      glm::vec3 f0;
      const double c = GridCost(samples, hypothesis, alpha, options.smith_g, &f0);
      if (c < best_cost) {
        best_cost = c;
        best_alpha = alpha;
        best_f0 = f0;
      }
    }
    Eigen::Matrix<double, 7, 1> start;
    start << hypothesis.diffuse.x, hypothesis.diffuse.y, hypothesis.diffuse.z, best_f0.x, best_f0.y,
        best_f0.z, std::log(best_alpha);
    if (grid_cost != nullptr) *grid_cost = best_cost;
    if (best_cost <= give_up_above) {
      TexelSolution solved = options.refine_normals
                                 ? SolveTexel<true>(samples, hypothesis, n, start, options)
                                 : SolveTexel<false>(samples, hypothesis, n, start, options);
      if (solved.params.allFinite()) return solved;
    }
    TexelSolution unsolved;
    unsolved.params.head<7>() = start;
    return unsolved;
  };
  double grid_cost = 0;
  TexelSolution best = solve(prior, &grid_cost);
  const Eigen::Matrix<double, 9, 1> dielectric = best.params;
  TexelPrior best_prior = prior;
  // A texel with (almost) no diffuse reflection may be metal, whose clipped highlight leaves
  // only the lobe's tails, where D ~ alpha^2 / sin^4: F0 alpha^2 is then all the data fix, and
  // the dielectric prior would pick a dim, wide lobe. Fit the metal hypothesis as well and keep
  // whichever explains the samples with less cost, its own prior included (MAP).
  if (options.metal_hypothesis &&
      std::max({dielectric[0], dielectric[1], dielectric[2]}) < options.metal_max_diffuse) {
    // The metal's hue: what a dielectric fit split between its lobe and a diffuse term that
    // may be the metal's own wide lobe, with F0 free to take the metal's colour: a prior that
    // holds a dielectric's F0 near its 4 % would grey it.
    Eigen::Matrix<double, 9, 1> hue = dielectric;
    if (prior.f0_sigma < kHueF0Sigma &&
        std::max({prior.f0.x, prior.f0.y, prior.f0.z}) < options.metal_f0 / 2) {
      TexelPrior free_f0 = prior;
      free_f0.f0_sigma = kHueF0Sigma;
      hue = solve(free_f0, nullptr).params;
    }
    const TexelPrior metal =
        MetalPrior(prior, glm::vec3(hue[0] + hue[3], hue[1] + hue[4], hue[2] + hue[5]), options);
    // A metal whose best start explains the samples several times worse than the dielectric's
    // start (a texel with a real diffuse term) is not worth its LM: half the fit's time.
    TexelSolution as_metal = solve(metal, nullptr, kHopelessStartRatio * grid_cost);
    if (as_metal.cost < best.cost) {
      best = std::move(as_metal);
      best_prior = metal;
    }
  }
  const Eigen::Matrix<double, 9, 1>& p = best.params;
  // Only the hypothesis kept needs it: one more Jacobian of its residuals.
  double spread = kUnconstrainedSpread;
  if (best.Solved()) {
    spread = options.refine_normals ? SolutionSpread<true>(samples, best_prior, n, options, best)
                                    : SolutionSpread<false>(samples, best_prior, n, options, best);
  }

  Material& m = fit.material;
  m.diffuse_albedo = glm::clamp(glm::vec3(p[0], p[1], p[2]), 0.0f, 1.0f);
  m.specular_f0 = glm::clamp(glm::vec3(p[3], p[4], p[5]), 0.0f, 1.0f);
  m.alpha = std::clamp(float(std::exp(p[6])), options.min_alpha, options.max_alpha);
  if (options.refine_normals) {
    glm::vec3 t1, t2;
    TangentFrame(n, &t1, &t2);
    fit.normal = glm::normalize(n + float(p[7]) * t1 + float(p[8]) * t2);
    Reshade(fit.normal, &samples);
  }
  // Error: RMS of residuals relative to the mean measured radiance.
  double sum_sq = 0, sum_signal = 0;
  for (const FitSample& s : samples) {
    const float lobe = Lobe(s, m.alpha, options.smith_g);
    for (int c = 0; c < 3; ++c) {
      const double predicted = (s.irradiance + s.indirect[c]) * m.diffuse_albedo[c] / kPi +
                               m.specular_f0[c] * (s.irradiance * lobe + s.reflected[c]);
      const double r = Residual(predicted, s, c) / s.weight;
      sum_sq += r * r;
      sum_signal += s.radiance[c];
    }
  }
  const double n_values = 3.0 * double(samples.size());
  fit.rms_error = float(std::sqrt(sum_sq / n_values) / std::max(sum_signal / n_values, 1e-4));
  // Measured against a narrower alpha than the fit's when the samples leave it loose: a lobe
  // fitted wide because nothing near its peak was seen would otherwise count its own tail as
  // the peak.
  fit.lobe_coverage = LobeCoverage(samples, m.alpha * float(std::exp(-kCoverageSpreads * spread)));
  fit.confidence = std::min(1.0f, float(samples.size()) / (3.0f * float(options.min_samples))) *
                   (0.1f + 0.9f * fit.lobe_coverage);
  return fit;
}

std::vector<DiffuseReading> DiffuseReadings(const glm::vec3& x, const glm::vec3& normal,
                                            const Observation* obs, size_t count,
                                            const std::vector<PhotoGeometry>& photos,
                                            double flash_intensity, const Material& material,
                                            const FitOptions& options, const glm::vec3* indirect,
                                            const glm::vec3* reflected) {
  // The noise model as the fit's second pass saw it: around the texel's own fitted values.
  TexelPrior around = DielectricPrior(material.diffuse_albedo, options);
  around.reflection_f0 = Luminance(material.specular_f0);
  const std::vector<FitSample> samples = MakeFitSamples(
      x, normal, obs, count, photos, flash_intensity, around, options, indirect, reflected);
  std::vector<DiffuseReading> readings;
  readings.reserve(samples.size());
  for (const FitSample& s : samples) {
    const float lobe = Lobe(s, material.alpha, options.smith_g);
    DiffuseReading reading;
    reading.photo = s.photo;
    reading.censored = s.censored;
    double robust = 0;  // the squared residual over the Cauchy loss's scale, all channels
    glm::vec3 specular_rgb(0.0f);
    for (int c = 0; c < 3; ++c) {
      const float shading = (s.irradiance + s.indirect[c]) / float(kPi);
      const float specular = material.specular_f0[c] * (s.irradiance * lobe + s.reflected[c]);
      reading.albedo[c] = (s.radiance[c] - specular) / std::max(shading, 1e-12f);
      specular_rgb[c] = specular;
      const double r = Residual(double(shading * material.diffuse_albedo[c] + specular), s, c) /
                       options.robust_scale;
      robust += r * r;
    }
    reading.specular_share = Luminance(specular_rgb) / std::max(Luminance(s.radiance), 1e-6f);
    // Cauchy's weight at the fitted values (iteratively reweighted least squares' first
    // step): a misregistered sample weighs as little here as it pulled in the fit.
    const float shading = (s.irradiance + Luminance(s.indirect)) / float(kPi);
    reading.weight = s.weight * shading / float(std::sqrt(1.0 + robust / 3.0));
    readings.push_back(reading);
  }
  return readings;
}

}  // namespace relume
