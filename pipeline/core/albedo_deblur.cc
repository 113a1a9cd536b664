#include "relume/albedo_deblur.h"

#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

#include <tbb/parallel_for.h>

#include "relume/error.h"
#include "relume/point_grid.h"
#include "relume/statistics.h"
#include "relume/texel_fill.h"

namespace relume {

double PhotoPixelInTexels(const TexelAtlas& atlas, const SampleStack& samples,
                          const CameraSet& cameras) {
  const float spacing = TexelSpacing(atlas);
  std::vector<double> sizes;
  // Every 97th texel: the median is settled long before, and the atlas holds millions.
  for (size_t t = 0; t < atlas.Count() && t < samples.TexelCount(); t += 97) {
    const Observation* obs = samples.Begin(t);
    for (size_t i = 0; i < samples.CountAt(t); ++i) {
      if (obs[i].photo >= cameras.cameras.size()) continue;
      const Camera& camera = cameras.cameras[obs[i].photo];
      const glm::dvec3 to_camera = camera.Center() - glm::dvec3(atlas.positions[t]);
      const double distance = glm::length(to_camera);
      const double n_dot_v =
          std::max(0.1, glm::dot(glm::dvec3(atlas.normals[t]), to_camera) / distance);
      sizes.push_back(distance / camera.intrinsics.fx / std::sqrt(n_dot_v));
    }
  }
  return sizes.empty() || !(spacing > 0) ? 0.0 : Median(std::move(sizes)) / spacing;
}

namespace {

// Texels within `band` of a chart's edge (an atlas neighbour that is empty or elsewhere on the
// surface: SameStretchOfSurface), their distance to it in texel steps (0 on the edge); -1
// farther in.
std::vector<int> SeamDepth(const TexelAtlas& atlas, float spacing, int band) {
  const int res = atlas.resolution;
  std::vector<int> depth(atlas.Count(), -1);
  std::vector<size_t> front;
  for (size_t t = 0; t < atlas.Count(); ++t) {
    const uint32_t texel = atlas.texel_of_index[t];
    const int cx = int(texel % res), cy = int(texel / res);
    bool edge = false;
    for (int dy = -1; dy <= 1 && !edge; ++dy) {
      for (int dx = -1; dx <= 1 && !edge; ++dx) {
        const int k = atlas.Lookup(cx + dx, cy + dy);
        edge = k < 0 || !SameStretchOfSurface(atlas, t, size_t(k), std::hypot(float(dx), float(dy)),
                                              spacing);
      }
    }
    if (edge) {
      depth[t] = 0;
      front.push_back(t);
    }
  }
  // Every neighbour of a texel off the edge is on its stretch of surface: a plain flood fill.
  for (int d = 1; d < band && !front.empty(); ++d) {
    std::vector<size_t> next;
    for (size_t t : front) {
      const uint32_t texel = atlas.texel_of_index[t];
      const int cx = int(texel % res), cy = int(texel / res);
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dx = -1; dx <= 1; ++dx) {
          const int k = atlas.Lookup(cx + dx, cy + dy);
          if (k >= 0 && depth[size_t(k)] < 0) {
            depth[size_t(k)] = d;
            next.push_back(size_t(k));
          }
        }
      }
    }
    front = std::move(next);
  }
  return depth;
}

}  // namespace

void ReplaceSeamBand(const TexelAtlas& atlas, int band, Image* map) {
  if (band <= 0 || atlas.Count() == 0) return;
  const int res = atlas.resolution;
  if (map->width != res || map->height != res || map->channels > 4) {
    Fail("seam band: a {}x{}x{} map for a {} atlas", map->width, map->height, map->channels, res);
  }
  const std::vector<int> depth = SeamDepth(atlas, TexelSpacing(atlas), band);
  // Inwards out: each ring takes the mean of its neighbours one ring further in, already final.
  // A pass writes only its own ring and reads only deeper ones: no copy of the map is needed.
  for (int d = band - 1; d >= 0; --d) {
    tbb::parallel_for(size_t(0), atlas.Count(), [&](size_t t) {
      if (depth[t] != d) return;
      // A neighbour elsewhere on the surface is on an edge itself (depth 0): left out. A chart
      // too thin to have an inside keeps its values.
      SetToMeanOfAtlasNeighbours(
          atlas, t, [&](size_t k, int, int) { return depth[k] < 0 || depth[k] > d; }, map);
    });
  }
}

std::vector<std::vector<SurfaceNeighbour>> SurfaceNeighbours(const TexelAtlas& atlas, float reach,
                                                             size_t max_count) {
  const PointGrid grid(atlas.positions, reach);
  std::vector<std::vector<SurfaceNeighbour>> neighbours(atlas.Count());
  tbb::parallel_for(size_t(0), atlas.Count(), [&](size_t t) {
    const glm::vec3 n = atlas.normals[t];
    const std::vector<uint32_t> near = grid.Nearest(
        atlas.positions[t], max_count, reach,
        [&](uint32_t k) { return atlas.inside[k] != 0 && glm::dot(atlas.normals[k], n) >= 0.5f; });
    neighbours[t].reserve(near.size());
    for (uint32_t k : near) {
      neighbours[t].push_back({k, glm::distance(atlas.positions[k], atlas.positions[t])});
    }
  });
  return neighbours;
}

ValueRanges NeighbourRanges(const std::vector<std::vector<SurfaceNeighbour>>& neighbours,
                            const std::vector<glm::vec3>& values, float spacing) {
  if (values.size() != neighbours.size()) {
    Fail("neighbour ranges: {} values for {} texels", values.size(), neighbours.size());
  }
  const float reach = kBoundsReachTexels * spacing;
  ValueRanges ranges{std::vector<glm::vec3>(values.size()), std::vector<glm::vec3>(values.size())};
  tbb::parallel_for(size_t(0), values.size(), [&](size_t t) {
    glm::vec3 lo = values[t], hi = lo;
    for (const SurfaceNeighbour& k : neighbours[t]) {
      if (k.distance > reach) break;  // nearest first
      lo = glm::min(lo, values[k.texel]);
      hi = glm::max(hi, values[k.texel]);
    }
    ranges.low[t] = glm::clamp(lo, 0.0f, 1.0f);
    ranges.high[t] = glm::clamp(hi, 0.0f, 1.0f);
  });
  return ranges;
}

void DeblurAlbedo(const TexelAtlas& atlas, float sigma, int iterations, Image* albedo) {
  if (!(sigma >= 0.0f && sigma <= 8.0f)) {
    Fail("albedo deblur: width {} texels not in [0, 8]", sigma);
  }
  if (iterations < 0 || iterations > 16) {
    Fail("albedo deblur: {} iterations not in [0, 16]", iterations);
  }
  if (sigma == 0.0f || iterations == 0 || atlas.Count() == 0) return;
  const int res = atlas.resolution;
  if (albedo->width != res || albedo->height != res || albedo->channels < 3) {
    Fail("albedo deblur: a {}x{} map for a {} atlas", albedo->width, albedo->height, res);
  }
  const float spacing = TexelSpacing(atlas);
  if (!(spacing > 0.0f)) return;  // a degenerate atlas: every texel at one point
  // The photos blurred the surface, not the atlas: a pixel on a seam saw both charts' paint.
  // So the Gaussian reaches every texel within 2.5 sigma on the surface, in whatever chart.
  // At most kMaxNeighbours of them (the nearest; up to sigma ~2 texels on one chart, 1.5 where
  // two meet) keeps memory bounded at wide blurs, which are then cut shorter.
  constexpr size_t kMaxNeighbours = 96;
  const float sigma_3d = sigma * spacing;
  const std::vector<std::vector<SurfaceNeighbour>> neighbours = SurfaceNeighbours(
      atlas, std::max(2.5f * sigma, kBoundsReachTexels) * spacing, kMaxNeighbours);
  auto rgb = [&](const Image& map, uint32_t k) {
    const uint32_t texel = atlas.texel_of_index[k];
    return map.Rgb(int(texel % res), int(texel / res));
  };
  // The Gaussian of `map` at texel t; 0 weight where t has no neighbour inside a triangle.
  auto blurred = [&](const Image& map, size_t t, float* weight_sum) {
    glm::vec3 sum(0.0f);
    *weight_sum = 0.0f;
    for (const SurfaceNeighbour& k : neighbours[t]) {
      const float w = std::exp(-k.distance * k.distance / (2.0f * sigma_3d * sigma_3d));
      sum += w * rgb(map, k.texel);
      *weight_sum += w;
    }
    return *weight_sum > 0.0f ? sum / *weight_sum : glm::vec3(0.0f);
  };
  // Each texel's bounds: the range of its neighbours within a texel and a half on the surface
  // (its 3 x 3 neighbours, and across a seam the other chart's), in the map as the photos saw
  // it. A blurred edge steepens within them, while a texel the fit got wrong, brighter or
  // darker than all around it, is not made more so (unbounded, one step triples the variance
  // of the fit's texel-to-texel noise).
  const Image observed = *albedo;
  std::vector<glm::vec3> observed_values(atlas.Count());
  for (size_t t = 0; t < atlas.Count(); ++t) observed_values[t] = rgb(observed, uint32_t(t));
  const ValueRanges bounds = NeighbourRanges(neighbours, observed_values, spacing);
  // Van Cittert's iteration over the texels inside triangles, each step projected onto the
  // bounds: rho_{k+1} = rho_k + (rho_0 - G * rho_k). Its first step is rho_0 + (rho_0 - G *
  // rho_0), which cancels the blur to second order; the later ones to higher orders, where the
  // bounds keep the noise from growing.
  Image current = observed;
  for (int k = 0; k < iterations; ++k) {
    const Image previous = current;
    tbb::parallel_for(size_t(0), atlas.Count(), [&](size_t t) {
      if (!atlas.inside[t]) return;
      float weight = 0.0f;
      const glm::vec3 g = blurred(previous, t, &weight);
      if (weight <= 0.0f) return;
      const uint32_t texel = atlas.texel_of_index[t];
      const int cx = int(texel % res), cy = int(texel / res);
      const glm::vec3 step = previous.Rgb(cx, cy) + observed.Rgb(cx, cy) - g;
      current.SetRgb(cx, cy, glm::clamp(step, bounds.low[t], bounds.high[t]));
    });
  }
  // Gutter texels, which a render reads only along their chart's edge, take its paint as
  // deblurred.
  FillGutterFromInside(atlas, &current);
  *albedo = std::move(current);  // texels off the atlas as they were
}

}  // namespace relume
