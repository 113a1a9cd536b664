// Equirectangular environment maps: lookup, mip pyramid (METHOD.md §5 mip-level rule),
// irradiance for the diffuse term (§5) and luminance importance sampling.
#include "relume/envmap.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <spdlog/spdlog.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "relume/brdf.h"
#include "relume/error.h"

namespace relume {
namespace {

constexpr int kMaxWidth = 16384;
constexpr int kMaxHeight = 8192;
constexpr int kIrradianceWidth = 64;  // output resolution of the irradiance map
constexpr int kIrradianceHeight = 32;
constexpr int kIrradianceSourceHeight = 64;  // source resolution of the convolution (~128x64)
// Negative values down to this fraction of the map's mean are compression noise.
constexpr double kNegativeTolerance = 0.02;

// Elevation (latitude) of a continuous row coordinate y in [0, height].
double RowElevation(double y, int height) { return kPi * (0.5 - y / height); }

// Bilinear lookup at uv with pixel centres at +0.5: horizontal wrap, vertical clamp.
glm::vec3 BilinearWrap(const Image& img, float u, float v) {
  const float x = u * img.width - 0.5f;
  const float y = std::clamp(v * img.height - 0.5f, 0.0f, float(img.height - 1));
  const float xf = std::floor(x);
  const float yf = std::floor(y);
  const float tx = x - xf;
  const float ty = y - yf;
  int x0 = int(xf) % img.width;
  if (x0 < 0) x0 += img.width;
  const int x1 = x0 + 1 == img.width ? 0 : x0 + 1;
  const int y0 = int(yf);
  const int y1 = std::min(y0 + 1, img.height - 1);
  const glm::vec3 top = glm::mix(img.Rgb(x0, y0), img.Rgb(x1, y0), tx);
  const glm::vec3 bottom = glm::mix(img.Rgb(x0, y1), img.Rgb(x1, y1), tx);
  return glm::mix(top, bottom, ty);
}

// Area-weighted box downsampling to (w, h): each output pixel averages the source pixels its
// footprint covers, with fractional weights at the edges, so odd sizes lose no energy.
Image Downsample(const Image& src, int w, int h) {
  Image dst(w, h, 3);
  const double sx = double(src.width) / w;
  const double sy = double(src.height) / h;
  tbb::parallel_for(tbb::blocked_range<int>(0, h), [&](const tbb::blocked_range<int>& rows) {
    for (int y = rows.begin(); y < rows.end(); ++y) {
      const double y0 = y * sy, y1 = (y + 1) * sy;
      for (int x = 0; x < w; ++x) {
        const double x0 = x * sx, x1 = (x + 1) * sx;
        glm::dvec3 sum(0.0);
        for (int j = int(y0); j < std::min(int(std::ceil(y1)), src.height); ++j) {
          const double wy = std::min(y1, j + 1.0) - std::max(y0, double(j));
          for (int i = int(x0); i < std::min(int(std::ceil(x1)), src.width); ++i) {
            const double wx = std::min(x1, i + 1.0) - std::max(x0, double(i));
            sum += wx * wy * glm::dvec3(src.Rgb(i, j));
          }
        }
        dst.SetRgb(x, y, glm::vec3(sum / (sx * sy)));
      }
    }
  });
  return dst;
}

// Index i with cdf[i] <= u < cdf[i + 1] in a normalised CDF of n + 1 entries.
int FindInterval(const float* cdf, int n, float u) {
  const int i = int(std::upper_bound(cdf, cdf + n + 1, u) - cdf) - 1;
  return std::clamp(i, 0, n - 1);
}

}  // namespace

EnvironmentMap EnvironmentMap::Load(const std::filesystem::path& path, float strength) {
  if (!std::isfinite(strength) || strength < 0.0f) {
    Fail("environment map {}: strength {} must be finite and non-negative", path.string(),
         strength);
  }
  // Check the header's claim before allocating what it claims.
  const glm::ivec2 size = ReadImageSize(path);
  if (size.x > kMaxWidth || size.y > kMaxHeight || size.x < 2 || size.y < 1) {
    Fail("environment map {}: {}x{} pixels is outside the supported 2x1 .. {}x{}", path.string(),
         size.x, size.y, kMaxWidth, kMaxHeight);
  }
  if (size.x != 2 * size.y) {
    spdlog::warn("environment map {}: {}x{} is not 2:1; mapping it as equirectangular anyway",
                 path.string(), size.x, size.y);
  }
  const Image img = ReadImage(path, /*assume_linear=*/true);
  if (img.channels < 1) Fail("environment map {}: no channels", path.string());
  // Grey maps (one or two channels) replicate their first channel; alpha is dropped.
  const int nc = std::min(img.channels, 3);
  const auto value_at = [&](int x, int y, int c) { return img.At(x, y, c < nc ? c : 0); };
  double mean = 0.0;
  for (int y = 0; y < img.height; ++y) {
    for (int x = 0; x < img.width; ++x) {
      for (int c = 0; c < 3; ++c) {
        const float value = value_at(x, y, c);
        if (std::isnan(value)) {
          Fail("environment map {}: pixel ({},{}) channel {} is NaN", path.string(), x, y, c);
        }
        if (std::isinf(value)) {
          Fail("environment map {}: pixel ({},{}) channel {} is infinite", path.string(), x, y, c);
        }
        mean += std::max(value, 0.0f);
      }
    }
  }
  mean /= 3.0 * img.width * img.height;
  // Lossy EXR compression (DWA, as in the maps Blender ships) leaves small negative ringing,
  // down to -0.6% of the mean in ../envmaps/: clamp that to zero, refuse anything larger.
  const double tolerance = kNegativeTolerance * mean;
  Image rgb(img.width, img.height, 3);
  size_t clamped = 0;
  for (int y = 0; y < img.height; ++y) {
    for (int x = 0; x < img.width; ++x) {
      for (int c = 0; c < 3; ++c) {
        const float value = value_at(x, y, c);
        if (value < 0.0f) {
          if (value < -tolerance) {
            Fail(
                "environment map {}: pixel ({},{}) channel {} is negative ({}), beyond "
                "compression noise (-{})",
                path.string(), x, y, c, value, tolerance);
          }
          ++clamped;
        }
        rgb.At(x, y, c) = std::max(value, 0.0f) * strength;
      }
    }
  }
  if (clamped > 0) {
    spdlog::debug("environment map {}: clamped {} slightly negative values to 0", path.string(),
                  clamped);
  }
  return EnvironmentMap(std::move(rgb));
}

EnvironmentMap::EnvironmentMap(Image radiance) {
  if (radiance.Empty() || radiance.width < 1 || radiance.height < 1 || radiance.channels < 1) {
    Fail("environment map: empty image");
  }
  if (radiance.channels != 3) {
    Image rgb(radiance.width, radiance.height, 3);
    for (int y = 0; y < radiance.height; ++y) {
      for (int x = 0; x < radiance.width; ++x) {
        for (int c = 0; c < 3; ++c) {
          rgb.At(x, y, c) = radiance.At(x, y, c < radiance.channels ? c : 0);
        }
      }
    }
    radiance = std::move(rgb);
  }
  levels_.push_back(std::move(radiance));
  BuildPyramid();
  BuildIrradiance();
  BuildSampling();
}

glm::vec2 EnvironmentMap::DirectionToUv(const glm::vec3& d) {
  float u = 0.5f - std::atan2(d.y, d.x) * float(0.5 / kPi);
  u -= std::floor(u);
  if (u >= 1.0f) u = 0.0f;  // floor can leave 1 - tiny rounding up to exactly 1
  // atan2 form of asin(d_z / |d|): exact for unnormalised d, stable near the poles.
  const float elevation = std::atan2(d.z, std::sqrt(d.x * d.x + d.y * d.y));
  return {u, 0.5f - elevation * float(1.0 / kPi)};
}

glm::vec3 EnvironmentMap::UvToDirection(const glm::vec2& uv) {
  const double phi = 2.0 * kPi * (0.5 - uv.x);
  const double elevation = kPi * (0.5 - uv.y);
  const double c = std::cos(elevation);
  return glm::vec3(float(c * std::cos(phi)), float(c * std::sin(phi)), float(std::sin(elevation)));
}

glm::vec3 EnvironmentMap::Lookup(const glm::vec3& direction, float level) const {
  const glm::vec2 uv = DirectionToUv(direction);
  const float lv = std::clamp(level, 0.0f, float(LevelCount() - 1));
  const int l0 = int(lv);
  const float t = lv - l0;
  const glm::vec3 a = BilinearWrap(levels_[l0], uv.x, uv.y);
  if (t <= 0.0f || l0 + 1 >= LevelCount()) return a;
  return glm::mix(a, BilinearWrap(levels_[l0 + 1], uv.x, uv.y), t);
}

glm::vec3 EnvironmentMap::Irradiance(const glm::vec3& normal) const {
  const glm::vec2 uv = DirectionToUv(normal);
  return BilinearWrap(irradiance_, uv.x, uv.y);
}

void EnvironmentMap::BuildPyramid() {
  // 2x2 box steps until one pixel high; the top level is then 2x1 for a 2:1 map.
  while (levels_.back().height > 1) {
    const Image& prev = levels_.back();
    Image next = Downsample(prev, std::max(1, prev.width / 2), std::max(1, prev.height / 2));
    levels_.push_back(std::move(next));
  }
}

void EnvironmentMap::BuildIrradiance() {
  // Source: the first pyramid level at most ~64 rows high (the box pyramid preserves the
  // mean, so the integral survives); irradiance is smooth, so this loses little.
  int src_level = 0;
  while (src_level + 1 < LevelCount() && levels_[src_level].height > kIrradianceSourceHeight) {
    ++src_level;
  }
  const Image& src = levels_[src_level];
  const int sw = src.width, sh = src.height;
  // Each source pixel as a direction with its exact solid angle times its radiance.
  std::vector<glm::vec3> dirs(size_t(sw) * sh);
  std::vector<glm::vec3> weighted(size_t(sw) * sh);
  for (int j = 0; j < sh; ++j) {
    const double solid_angle =
        (2.0 * kPi / sw) * (std::sin(RowElevation(j, sh)) - std::sin(RowElevation(j + 1, sh)));
    for (int i = 0; i < sw; ++i) {
      const size_t k = size_t(j) * sw + i;
      dirs[k] = UvToDirection({(i + 0.5f) / sw, (j + 0.5f) / sh});
      weighted[k] = src.Rgb(i, j) * float(solid_angle);
    }
  }
  irradiance_ = Image(kIrradianceWidth, kIrradianceHeight, 3);
  tbb::parallel_for(0, kIrradianceHeight, [&](int y) {
    for (int x = 0; x < kIrradianceWidth; ++x) {
      const glm::vec3 n =
          UvToDirection({(x + 0.5f) / kIrradianceWidth, (y + 0.5f) / kIrradianceHeight});
      glm::dvec3 sum(0.0);
      for (size_t k = 0; k < dirs.size(); ++k) {
        const float c = glm::dot(n, dirs[k]);
        if (c > 0.0f) sum += glm::dvec3(weighted[k] * c);
      }
      irradiance_.SetRgb(x, y, glm::vec3(sum));
    }
  });
}

void EnvironmentMap::BuildSampling() {
  const Image& img = levels_[0];
  const int w = img.width, h = img.height;
  // Floor: a small fraction of the mean luminance (or an absolute one for a black map), so
  // every direction keeps a nonzero pdf and MIS with BRDF samples stays unbiased.
  double mean = 0.0;
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) mean += Luminance(img.Rgb(x, y));
  }
  mean /= double(w) * h;
  const double floor_weight = mean > 0.0 ? 1e-3 * mean : 1.0;

  // Each cell's weight is the brightest luminance of its 3x3 neighbourhood: bilinear lookups
  // spread a hot pixel (a lamp at 30000x the mean) into its neighbours, and a density built
  // from the cells alone would then be far below the radiance there (fireflies).
  std::vector<float> luminance(size_t(w) * h);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) luminance[size_t(y) * w + x] = Luminance(img.Rgb(x, y));
  }
  std::vector<float> weight(size_t(w) * h);
  tbb::parallel_for(0, h, [&](int y) {
    for (int x = 0; x < w; ++x) {
      float m = 0.0f;
      for (int dy = -1; dy <= 1; ++dy) {
        const int yy = std::clamp(y + dy, 0, h - 1);
        for (int dx = -1; dx <= 1; ++dx) {
          m = std::max(m, luminance[size_t(yy) * w + (x + dx + w) % w]);
        }
      }
      weight[size_t(y) * w + x] = m;
    }
  });
  conditional_cdf_.assign(size_t(h) * (w + 1), 0.0f);
  std::vector<double> row_weight(h);
  tbb::parallel_for(0, h, [&](int y) {
    const double sin_theta = std::cos(RowElevation(y + 0.5, h));  // polar angle's sine
    float* cdf = &conditional_cdf_[size_t(y) * (w + 1)];
    double sum = 0.0;
    std::vector<double> acc(w + 1);
    for (int x = 0; x < w; ++x) {
      sum += (weight[size_t(y) * w + x] + floor_weight) * sin_theta;
      acc[x + 1] = sum;
    }
    for (int x = 1; x <= w; ++x) cdf[x] = float(acc[x] / sum);
    cdf[w] = 1.0f;
    row_weight[y] = sum;
  });
  marginal_cdf_.assign(h + 1, 0.0f);
  double total = 0.0;
  for (int y = 0; y < h; ++y) total += row_weight[y];
  double acc = 0.0;
  for (int y = 0; y < h; ++y) {
    acc += row_weight[y];
    marginal_cdf_[y + 1] = float(acc / total);
  }
  marginal_cdf_[h] = 1.0f;
  total_weight_ = float(total);
}

glm::vec3 EnvironmentMap::Sample(float u1, float u2, float* pdf) const {
  const int w = Width(), h = Height();
  // Row from the marginal, then column from that row's conditional, each with a continuous
  // offset inside the chosen cell (piecewise-constant density in uv).
  const int y = FindInterval(marginal_cdf_.data(), h, u2);
  const float py = marginal_cdf_[y + 1] - marginal_cdf_[y];
  // A cell can be empty in float precision (tiny weights near the end of a long CDF).
  const float dy = py > 0.0f ? std::clamp((u2 - marginal_cdf_[y]) / py, 0.0f, 1.0f) : 0.5f;
  const float* cdf = &conditional_cdf_[size_t(y) * (w + 1)];
  const int x = FindInterval(cdf, w, u1);
  const float px = cdf[x + 1] - cdf[x];
  const float dx = px > 0.0f ? std::clamp((u1 - cdf[x]) / px, 0.0f, 1.0f) : 0.5f;
  const glm::vec2 uv((x + dx) / w, (y + dy) / h);
  const glm::vec3 d = UvToDirection(uv);
  // d omega = 2 pi^2 sin(theta) du dv.
  const float sin_theta = std::sqrt(d.x * d.x + d.y * d.y);
  *pdf = sin_theta > 0.0f ? py * px * float(w) * float(h) / (float(2.0 * kPi * kPi) * sin_theta)
                          : 0.0f;
  return d;
}

float EnvironmentMap::Pdf(const glm::vec3& direction) const {
  const int w = Width(), h = Height();
  const glm::vec2 uv = DirectionToUv(direction);
  const int x = std::min(int(uv.x * w), w - 1);
  const int y = std::clamp(int(uv.y * h), 0, h - 1);
  const float py = marginal_cdf_[y + 1] - marginal_cdf_[y];
  const float* cdf = &conditional_cdf_[size_t(y) * (w + 1)];
  const float px = cdf[x + 1] - cdf[x];
  const float len = glm::length(direction);
  const float sin_theta =
      len > 0.0f ? std::sqrt(direction.x * direction.x + direction.y * direction.y) / len : 0.0f;
  if (sin_theta <= 0.0f) return 0.0f;
  return py * px * float(w) * float(h) / (float(2.0 * kPi * kPi) * sin_theta);
}

}  // namespace relume
