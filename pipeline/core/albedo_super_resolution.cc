#include "relume/albedo_super_resolution.h"

#include <algorithm>
#include <cmath>

#include <spdlog/spdlog.h>
#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include "relume/albedo_deblur.h"
#include "relume/error.h"
#include "relume/stage.h"
#include "relume/statistics.h"

namespace relume {

void AlbedoSuperResolutionOptions::Check() const {
  if (!(sigma_pixels > 0.0f && sigma_pixels <= 4.0f)) {
    Fail("albedo super-resolution: blur {} px not in (0, 4]", sigma_pixels);
  }
  if (iterations < 1 || iterations > 200) {
    Fail("albedo super-resolution: {} iterations not in [1, 200]", iterations);
  }
  if (!(prior_weight > 0.0f)) Fail("albedo super-resolution: the prior's weight must be positive");
  if (!(reach_texels >= 1.0f && reach_texels <= 8.0f)) {
    Fail("albedo super-resolution: reach {} texels not in [1, 8]", reach_texels);
  }
}

namespace {

constexpr size_t kMaxFootprint = 64;
// A texel fitted with more F0 than any dielectric has is metal (or a glint the fit took for
// one): its diffuse albedo is held, not read.
constexpr float kMaxDielectricF0 = 0.2f;
// The prior's weight on a metal texel, times the others': it keeps its value as fitted.
constexpr float kHeld = 1e4f;

// A photo's projection to first order about a surface point: the rows of d(pixel)/d(world).
struct ProjectionRows {
  glm::vec3 du{0.0f}, dv{0.0f};
};

ProjectionRows ProjectionJacobian(const Camera& camera, const glm::vec3& x) {
  const glm::dvec3 c = camera.ToCamera(glm::dvec3(x));
  ProjectionRows rows;
  if (!(c.z > 0)) return rows;
  // glm is column-major: row i of R is (R[0][i], R[1][i], R[2][i]).
  auto row = [&](int i) { return glm::dvec3(camera.R[0][i], camera.R[1][i], camera.R[2][i]); };
  rows.du = glm::vec3(camera.intrinsics.fx / c.z * (row(0) - c.x / c.z * row(2)));
  rows.dv = glm::vec3(camera.intrinsics.fy / c.z * (row(1) - c.y / c.z * row(2)));
  return rows;
}

// The readings of every texel (compressed rows) with each one's camera Jacobian.
struct ReadingStack {
  std::vector<uint64_t> offsets;
  std::vector<DiffuseReading> readings;
  std::vector<ProjectionRows> projections;
};

// What one footprint (reading r of texel t) does: its normalised weights over t's neighbours.
size_t FootprintWeights(const TexelAtlas& atlas, const std::vector<SurfaceNeighbour>& neighbours,
                        size_t t, const ProjectionRows& p, float sigma_pixels, float* weights) {
  const float inv = 1.0f / (2.0f * sigma_pixels * sigma_pixels);
  const glm::vec3 x = atlas.positions[t];
  float sum = 0.0f;
  const size_t n = std::min(neighbours.size(), kMaxFootprint);
  for (size_t k = 0; k < n; ++k) {
    const glm::vec3 d = atlas.positions[neighbours[k].texel] - x;
    const float du = glm::dot(p.du, d), dv = glm::dot(p.dv, d);
    const float q = (du * du + dv * dv) * inv;
    weights[k] = q < 9.0f ? std::exp(-q) : 0.0f;
    sum += weights[k];
  }
  if (sum > 0.0f) {
    for (size_t k = 0; k < n; ++k) weights[k] /= sum;
  }
  return n;
}

}  // namespace

void SuperResolveAlbedo(const TexelAtlas& atlas, const SampleStack& samples,
                        const CameraSet& cameras, const std::vector<PhotoGeometry>& photos,
                        double flash_intensity, const MaterialMaps& maps,
                        const FitOptions& fit_options, const std::vector<glm::vec3>* indirect,
                        const std::vector<glm::vec3>* reflected,
                        const AlbedoSuperResolutionOptions& options, Image* albedo) {
  options.Check();
  const int res = atlas.resolution;
  if (albedo->width != res || albedo->height != res || albedo->channels < 3) {
    Fail("albedo super-resolution: a {}x{} map for a {} atlas", albedo->width, albedo->height, res);
  }
  if (photos.size() != cameras.cameras.size()) {
    Fail("albedo super-resolution: {} photos' geometry for {} cameras", photos.size(),
         cameras.cameras.size());
  }
  // Footprints reach any texel of the atlas: the samples must cover them all.
  if (samples.TexelCount() != atlas.Count()) {
    Fail("albedo super-resolution: samples of {} texels for an atlas of {}", samples.TexelCount(),
         atlas.Count());
  }
  const size_t count = atlas.Count();
  const float spacing = TexelSpacing(atlas);
  if (count == 0 || !(spacing > 0.0f)) return;
  auto pixel_of = [&](size_t t) {
    const uint32_t texel = atlas.texel_of_index[t];
    return glm::ivec2(int(texel % res), int(texel / res));
  };

  // The readings of the texels the fit saw, inside triangles (a gutter texel saw the seam).
  std::vector<std::vector<DiffuseReading>> per_texel(count);
  std::vector<uint8_t> metal(count, 0);
  tbb::parallel_for(size_t(0), count, [&](size_t t) {
    const glm::ivec2 p = pixel_of(t);
    if (!atlas.inside[t] || !(maps.confidence.At(p.x, p.y, 0) > 0.0f)) return;
    Material m = maps.At(p.x, p.y);
    m.diffuse_albedo = albedo->Rgb(p.x, p.y);
    const glm::vec3 normal = maps.normal.Rgb(p.x, p.y);
    // A metal's diffuse term is what its lobe's fit left over: nothing to read. It stays.
    if (std::max({m.specular_f0.x, m.specular_f0.y, m.specular_f0.z}) > kMaxDielectricF0) {
      metal[t] = 1;
      return;
    }
    per_texel[t] = DiffuseReadings(atlas.positions[t], glm::normalize(normal), samples.Begin(t),
                                   samples.CountAt(t), photos, flash_intensity, m, fit_options,
                                   indirect ? indirect->data() + samples.offsets[t] : nullptr,
                                   reflected ? reflected->data() + samples.offsets[t] : nullptr);
    // A highlight's reading is what is left after the fitted lobe: its error, mostly.
    std::erase_if(per_texel[t], [&](const DiffuseReading& r) {
      return r.specular_share > options.max_specular_share;
    });
  });
  ReadingStack stack;
  stack.offsets.assign(count + 1, 0);
  for (size_t t = 0; t < count; ++t) stack.offsets[t + 1] = stack.offsets[t] + per_texel[t].size();
  stack.readings.resize(stack.offsets[count]);
  stack.projections.resize(stack.offsets[count]);
  tbb::parallel_for(size_t(0), count, [&](size_t t) {
    for (size_t i = 0; i < per_texel[t].size(); ++i) {
      DiffuseReading r = per_texel[t][i];
      // A channel with no finite reading is left out as a clipped one is.
      for (int c = 0; c < 3; ++c) {
        if (!std::isfinite(r.albedo[c])) {
          r.albedo[c] = 0.0f;
          r.censored |= 1u << c;
        }
      }
      stack.readings[stack.offsets[t] + i] = r;
      stack.projections[stack.offsets[t] + i] =
          ProjectionJacobian(cameras.cameras[r.photo], atlas.positions[t]);
    }
    std::vector<DiffuseReading>().swap(per_texel[t]);
  });
  const std::vector<std::vector<SurfaceNeighbour>> neighbours =
      SurfaceNeighbours(atlas, options.reach_texels * spacing, kMaxFootprint);

  // Normal equations of sum_r w_r |b_r - F_r rho|^2 + sum_t lambda W_t |rho_t - rho0_t|^2, F_r
  // the footprint of reading r: apply(x) accumulates F^T W F x, per thread (footprints overlap).
  using Field = std::vector<glm::vec3>;
  tbb::enumerable_thread_specific<Field> buffers([&] { return Field(count, glm::vec3(0.0f)); });
  // For every reading: visit(t, r, weights, n) scatters into the thread's buffer.
  auto accumulate = [&](const auto& visit) {
    for (Field& b : buffers) std::fill(b.begin(), b.end(), glm::vec3(0.0f));
    tbb::parallel_for(
        tbb::blocked_range<size_t>(0, count, 512), [&](const tbb::blocked_range<size_t>& range) {
          Field& out = buffers.local();
          float weights[kMaxFootprint];
          for (size_t t = range.begin(); t != range.end(); ++t) {
            for (uint64_t r = stack.offsets[t]; r < stack.offsets[t + 1]; ++r) {
              const size_t n = FootprintWeights(atlas, neighbours[t], t, stack.projections[r],
                                                options.sigma_pixels, weights);
              visit(t, stack.readings[r], weights, n, &out);
            }
          }
        });
    Field total(count, glm::vec3(0.0f));
    for (const Field& b : buffers) {
      for (size_t t = 0; t < count; ++t) total[t] += b[t];
    }
    return total;
  };
  auto channel_weights = [](const DiffuseReading& r) {
    glm::vec3 w(r.weight * r.weight);
    for (int c = 0; c < 3; ++c) {
      if (((r.censored >> c) & 1u) != 0) w[c] = 0.0f;
    }
    return w;
  };

  // Each texel's own readings' weight, and the prior's (a floor for texels with none).
  std::vector<float> own(count, 0.0f);
  std::vector<float> seen;
  for (size_t t = 0; t < count; ++t) {
    for (uint64_t r = stack.offsets[t]; r < stack.offsets[t + 1]; ++r) {
      own[t] += stack.readings[r].weight * stack.readings[r].weight;
    }
    if (own[t] > 0.0f) seen.push_back(own[t]);
  }
  if (seen.empty()) return;
  const float weight_floor = 0.1f * float(Median(std::vector<double>(seen.begin(), seen.end())));
  std::vector<float> prior(count);
  Field start(count);
  for (size_t t = 0; t < count; ++t) {
    prior[t] = options.prior_weight * std::max(own[t], weight_floor) * (metal[t] ? kHeld : 1.0f);
    const glm::ivec2 p = pixel_of(t);
    start[t] = albedo->Rgb(p.x, p.y);
  }

  const Field diagonal =
      accumulate([&](size_t t, const DiffuseReading& r, const float* w, size_t n, Field* out) {
        const glm::vec3 cw = channel_weights(r);
        for (size_t k = 0; k < n; ++k) (*out)[neighbours[t][k].texel] += cw * (w[k] * w[k]);
      });
  Field rhs =
      accumulate([&](size_t t, const DiffuseReading& r, const float* w, size_t n, Field* out) {
        const glm::vec3 cwb = channel_weights(r) * r.albedo;
        for (size_t k = 0; k < n; ++k) (*out)[neighbours[t][k].texel] += cwb * w[k];
      });
  for (size_t t = 0; t < count; ++t) rhs[t] += prior[t] * start[t];
  auto apply = [&](const Field& x) {
    Field y =
        accumulate([&](size_t t, const DiffuseReading& r, const float* w, size_t n, Field* out) {
          glm::vec3 blurred(0.0f);
          for (size_t k = 0; k < n; ++k) blurred += w[k] * x[neighbours[t][k].texel];
          const glm::vec3 cwb = channel_weights(r) * blurred;
          for (size_t k = 0; k < n; ++k) (*out)[neighbours[t][k].texel] += cwb * w[k];
        });
    for (size_t t = 0; t < count; ++t) y[t] += prior[t] * x[t];
    return y;
  };

  // Preconditioned conjugate gradients from the map as fitted, per channel at once.
  Field x = start;
  Field residual = apply(x);
  for (size_t t = 0; t < count; ++t) residual[t] = rhs[t] - residual[t];
  auto precondition = [&](const Field& r) {
    Field z(count);
    for (size_t t = 0; t < count; ++t) z[t] = r[t] / (diagonal[t] + prior[t]);
    return z;
  };
  Field z = precondition(residual);
  Field direction = z;
  glm::dvec3 rz(0.0);
  for (size_t t = 0; t < count; ++t) rz += glm::dvec3(residual[t] * z[t]);
  const glm::dvec3 rz0 = rz;
  Progress progress("albedo super-resolution (conjugate-gradient steps)",
                    size_t(options.iterations));
  for (int it = 0; it < options.iterations; ++it) {
    const Field ad = apply(direction);
    glm::dvec3 dad(0.0);
    for (size_t t = 0; t < count; ++t) dad += glm::dvec3(direction[t] * ad[t]);
    glm::vec3 step(0.0f);
    for (int c = 0; c < 3; ++c) step[c] = dad[c] > 0 ? float(rz[c] / dad[c]) : 0.0f;
    for (size_t t = 0; t < count; ++t) {
      x[t] += step * direction[t];
      residual[t] -= step * ad[t];
    }
    z = precondition(residual);
    glm::dvec3 rz_next(0.0);
    for (size_t t = 0; t < count; ++t) rz_next += glm::dvec3(residual[t] * z[t]);
    glm::vec3 beta(0.0f);
    for (int c = 0; c < 3; ++c) beta[c] = rz[c] > 0 ? float(rz_next[c] / rz[c]) : 0.0f;
    for (size_t t = 0; t < count; ++t) direction[t] = z[t] + beta * direction[t];
    rz = rz_next;
    progress.Advance();
  }
  progress.Done();
  spdlog::info(
      "albedo super-resolution: {} readings, preconditioned residual {:.3g} of the start's",
      stack.readings.size(),
      std::sqrt((rz.x + rz.y + rz.z) / std::max(rz0.x + rz0.y + rz0.z, 1e-30)));
  // Within the range of its neighbours within a texel and a half on the surface in the map as
  // fitted (as the deblur keeps it): an edge steepens, the fit's texel noise does not grow.
  const ValueRanges bounds = NeighbourRanges(neighbours, start, spacing);
  for (size_t t = 0; t < count; ++t) {
    if (!atlas.inside[t]) continue;
    const glm::ivec2 p = pixel_of(t);
    albedo->SetRgb(p.x, p.y, glm::clamp(x[t], bounds.low[t], bounds.high[t]));
  }
}

}  // namespace relume
