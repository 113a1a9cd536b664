#include "relume/fitting_priors.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include <Eigen/Dense>

namespace relume {

namespace {

float MaxAbs(const glm::vec3& v) { return std::max({std::abs(v.x), std::abs(v.y), std::abs(v.z)}); }

// The texels `fn(k)` visits: those of the atlas within `radius` texels of texel t, every
// (radius / 16)-th in each direction, so that a wide window costs what a 33 x 33 one does.
// With a `spacing` (TexelSpacing), only those on the same stretch of surface as t
// (SameStretchOfSurface).
template <typename Fn>
void ForEachNeighbour(const TexelAtlas& atlas, size_t t, int radius, float spacing, const Fn& fn) {
  const int res = atlas.resolution, stride = std::max(1, radius / 16);
  const uint32_t texel = atlas.texel_of_index[t];
  const int cx = int(texel % res), cy = int(texel / res);
  for (int y = cy - radius; y <= cy + radius; y += stride) {
    if (y < 0 || y >= res) continue;
    for (int x = cx - radius; x <= cx + radius; x += stride) {
      const int k = x < 0 || x >= res ? -1 : atlas.Lookup(x, y);
      if (k < 0) continue;
      if (spacing > 0 && !SameStretchOfSurface(atlas, t, size_t(k),
                                               std::hypot(float(x - cx), float(y - cy)), spacing)) {
        continue;
      }
      fn(size_t(k));
    }
  }
}

// Median F0 (per channel) and log alpha of the texels `use(k)` accepts among those
// ForEachNeighbour visits: the second pass's prior. False when fewer than `min_texels`.
template <typename Use>
bool MedianPrior(const TexelAtlas& atlas, const std::vector<TexelFit>& fits, size_t t, int radius,
                 float spacing, size_t min_texels, const FitOptions& options, const Use& use,
                 TexelPrior* prior) {
  std::vector<float> channel[4];
  ForEachNeighbour(atlas, t, radius, spacing, [&](size_t k) {
    if (!use(fits[k])) return;
    for (int c = 0; c < 3; ++c) channel[c].push_back(fits[k].material.specular_f0[c]);
    channel[3].push_back(std::log(fits[k].material.alpha));
  });
  if (channel[3].size() < min_texels) return false;
  auto median = [](std::vector<float>& v) {
    std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
    return v[v.size() / 2];
  };
  for (int c = 0; c < 3; ++c) prior->f0[c] = median(channel[c]);
  prior->log_alpha = median(channel[3]);
  prior->f0_sigma = options.neighbourhood_f0_sigma;
  prior->log_alpha_sigma = options.neighbourhood_log_alpha_sigma;
  return true;
}

// `neighbourhood_normal_radius` (texels at atlas 1024) at the atlas's resolution; 0: off.
int NormalWindowRadius(const TexelAtlas& atlas, const FitOptions& options) {
  if (options.neighbourhood_normal_radius <= 0) return 0;
  return std::max(
      1, int(std::lround(options.neighbourhood_normal_radius * atlas.resolution / 1024.0)));
}

}  // namespace

// The neighbourhood prior of texel t: the median F0 and alpha of the fitted texels within
// `neighbourhood_radius` (the base prior's where there are fewer than 3), and the normal of
// the plane fitted to the first-pass normals of those in the normal window.
TexelPrior NeighbourhoodPrior(const TexelAtlas& atlas, const std::vector<TexelFit>& fits, size_t t,
                              float spacing, const FitOptions& options, const TexelPrior& base) {
  TexelPrior prior = base;
  const auto fitted = [](const TexelFit& fit) { return fit.confidence > 0; };
  if (options.neighbourhood_radius > 0) {
    MedianPrior(atlas, fits, t, options.neighbourhood_radius, spacing, 3, options, fitted, &prior);
  }
  const int normal_radius = NormalWindowRadius(atlas, options);
  if (options.refine_normals && normal_radius > 0) {
    // Least squares of n(dx, dy) = n0 + a dx + b dy over the window: n0 is the mean where the
    // window is whole, and still the centre's normal where it is cut off on one side.
    Eigen::Matrix3d ata = Eigen::Matrix3d::Zero();
    Eigen::Matrix3d atn = Eigen::Matrix3d::Zero();
    const int res = atlas.resolution;
    const uint32_t centre = atlas.texel_of_index[t];
    ForEachNeighbour(atlas, t, normal_radius, spacing, [&](size_t k) {
      if (!fitted(fits[k])) return;
      const uint32_t texel = atlas.texel_of_index[k];
      const Eigen::Vector3d row(1.0, double(int(texel % res) - int(centre % res)),
                                double(int(texel / res) - int(centre / res)));
      const glm::vec3& n = fits[k].normal;
      ata += row * row.transpose();
      atn += row * Eigen::RowVector3d(n.x, n.y, n.z);
    });
    Eigen::Vector3d n0 = Eigen::Vector3d::Zero();
    if (ata(0, 0) >= 6 && std::abs(ata.determinant()) > 1e-3 * std::pow(ata(0, 0), 3)) {
      n0 = (ata.ldlt().solve(atn)).row(0).transpose();
    } else if (ata(0, 0) > 0) {
      n0 = atn.row(0).transpose() / ata(0, 0);
    }
    if (n0.norm() > 1e-6) {
      prior.normal = glm::normalize(glm::vec3(float(n0.x()), float(n0.y()), float(n0.z())));
      prior.normal_sigma = options.neighbourhood_normal_sigma;
    }
  }
  return prior;
}

// The region prior of a texel whose own samples missed its peak: its local prior with the
// median F0 and alpha of the well-sampled texels of its diffuse albedo within `region_radius`
// (the normal stays the neighbourhood's: a mean over so wide a window leans with the surface's
// curvature). False where it has none.
bool RegionPrior(const TexelAtlas& atlas, const std::vector<TexelFit>& fits, size_t t,
                 const FitOptions& options, const TexelPrior& local, TexelPrior* prior) {
  const TexelFit& own = fits[t];
  if (options.region_radius <= 0 || own.confidence <= 0 ||
      own.confidence >= options.region_min_confidence) {
    return false;
  }
  const glm::vec3 albedo = own.material.diffuse_albedo;
  const auto same_material_seen_better = [&](const TexelFit& fit) {
    return fit.confidence >= options.region_min_confidence &&
           MaxAbs(fit.material.diffuse_albedo - albedo) <= options.region_albedo_tolerance;
  };
  *prior = local;
  if (!MedianPrior(atlas, fits, t, options.region_radius, 0.0f, size_t(options.region_min_texels),
                   options, same_material_seen_better, prior)) {
    return false;
  }
  // A metal region: the texel as that metal, its hue free within the metal prior's width
  // (copper beside gold), its diffuse term none.
  if (MaxAbs(prior->f0) >= 0.5f) {
    prior->diffuse = glm::vec3(0.0f);
    prior->diffuse_sigma = options.metal_diffuse_sigma;
    prior->f0_sigma = options.metal_f0_sigma;
  }
  return true;
}

}  // namespace relume
