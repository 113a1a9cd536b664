// The whole atlas's fit: every texel by FitTexel, then again under its neighbourhood's and its
// region's priors (fitting_priors.h), and the maps, with the texels no photo saw filled in.
#include <chrono>
#include <functional>

#include <tbb/parallel_for.h>

#include "relume/fitting.h"
#include "relume/fitting_priors.h"
#include "relume/image.h"
#include "relume/stage.h"
#include "relume/texel_fill.h"
#include "relume/texel_samples.h"

namespace relume {

MaterialMaps FitMaterials(const TexelAtlas& atlas, const SampleStack& samples,
                          const std::vector<PhotoGeometry>& photos, double flash_intensity,
                          const Image& diffuse_estimate, const FitOptions& options,
                          FitSummary* summary, const std::vector<glm::vec3>* indirect,
                          const std::vector<glm::vec3>* reflected) {
  options.Check();
  const auto start = std::chrono::steady_clock::now();
  const int res = atlas.resolution;
  auto base_prior = [&](size_t t) {
    const uint32_t texel = atlas.texel_of_index[t];
    return DielectricPrior(diffuse_estimate.Rgb(int(texel % res), int(texel / res)), options);
  };
  // One pass over every texel, `fit_of(t)` giving its fit.
  std::vector<TexelFit> fits(atlas.Count());
  auto fit_pass = [&](const char* label, const std::function<TexelFit(size_t)>& fit_of) {
    Progress progress(label, atlas.Count());
    tbb::parallel_for(tbb::blocked_range<size_t>(0, atlas.Count(), 256),
                      [&](const tbb::blocked_range<size_t>& range) {
                        for (size_t t = range.begin(); t != range.end(); ++t) fits[t] = fit_of(t);
                        progress.Advance(range.size());
                      });
    progress.Done();
  };
  auto fit_with = [&](size_t t, const TexelPrior& prior) {
    return FitTexel(atlas.positions[t], atlas.normals[t], samples.Begin(t), samples.CountAt(t),
                    photos, flash_intensity, prior, options,
                    indirect ? indirect->data() + samples.offsets[t] : nullptr,
                    reflected ? reflected->data() + samples.offsets[t] : nullptr);
  };
  fit_pass("texels fitted (pass 1: per texel)",
           [&](size_t t) { return fit_with(t, base_prior(t)); });
  const bool normal_neighbourhood =
      options.refine_normals && options.neighbourhood_normal_radius > 0;
  if (options.neighbourhood_radius > 0 || normal_neighbourhood || options.region_radius > 0) {
    const std::vector<TexelFit> first = fits;
    const float spacing = TexelSpacing(atlas);
    fit_pass("texels fitted (pass 2: neighbourhood prior)", [&](size_t t) {
      TexelPrior local = NeighbourhoodPrior(atlas, first, t, spacing, options, base_prior(t));
      local.reflection_f0 = Luminance(first[t].material.specular_f0);
      TexelFit fit = fit_with(t, local);
      // The tail alone cannot tell a polished metal from black paint: the region's material
      // wins when it explains the samples about as well (a dark dielectric's flat tail it
      // explains worse). Tried even where the region's prior lies near the local one: samples
      // that leave alpha loose end at whichever prior they are given.
      TexelPrior region;
      if (RegionPrior(atlas, first, t, options, local, &region)) {
        TexelFit alternative = fit_with(t, region);
        if (alternative.rms_error <= fit.rms_error * (1.0f + options.region_max_extra_error)) {
          fit = alternative;
        }
      }
      return fit;
    });
  }

  MaterialMaps maps;
  maps.diffuse_albedo = Image(res, res, 3);
  maps.specular_f0 = Image(res, res, 3);
  maps.ggx_alpha = Image(res, res, 1);
  maps.normal = Image(res, res, 3);
  maps.fit_error = Image(res, res, 1);
  maps.confidence = Image(res, res, 1);
  size_t fitted = 0;
  double error_sum = 0;
  std::vector<uint8_t> has_data(atlas.Count());
  for (size_t t = 0; t < atlas.Count(); ++t) {
    const uint32_t texel = atlas.texel_of_index[t];
    const int x = int(texel % res), y = int(texel / res);
    const TexelFit& fit = fits[t];
    maps.diffuse_albedo.SetRgb(x, y, fit.material.diffuse_albedo);
    maps.specular_f0.SetRgb(x, y, fit.material.specular_f0);
    maps.ggx_alpha.At(x, y, 0) = fit.material.alpha;
    maps.normal.SetRgb(x, y, fit.normal);
    maps.fit_error.At(x, y, 0) = fit.rms_error;
    maps.confidence.At(x, y, 0) = fit.confidence;
    if (fit.samples >= options.min_samples) {
      ++fitted;
      error_sum += fit.rms_error;
    }
    has_data[t] = fit.confidence > 0 ? 1 : 0;
  }
  const size_t filled = FillFromNearestTexels(atlas, has_data, options.fill_neighbours, &maps);
  if (summary) {
    summary->texels = atlas.Count();
    summary->fitted = fitted;
    summary->filled = filled;
    summary->mean_rms_error = fitted ? error_sum / double(fitted) : 0.0;
    summary->seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  }
  return maps;
}

}  // namespace relume
