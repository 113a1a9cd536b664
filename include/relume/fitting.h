// The `fit` stage's core (METHOD §2): per texel, Levenberg–Marquardt (Ceres' TinySolver with
// automatic derivatives) of the diffuse albedo, F0 (RGB) and GGX alpha so that
//   I_i ≈ E (n.l_i) / r_i^2 [ rho_d / pi + F0 D(h_i; alpha) G / (4 (n.l_i)(n.v_i)) ].
#pragma once

#include <vector>

#include "relume/material_maps.h"
#include "relume/separation.h"
#include "relume/texel_samples.h"

namespace relume {

struct FitOptions {
  int max_iterations = 40;
  int min_samples = 3;  // fewer: the texel keeps the prior and confidence 0
  bool smith_g = true;  // separable Smith shadowing-masking in the model
  float min_alpha = 0.005f;
  float max_alpha = 1.0f;
  // Prior material for texels the photos do not constrain.
  float prior_f0 = 0.04f;
  float prior_alpha = 0.25f;
  // Prior widths: weak enough that well-sampled texels follow their data, strong enough that
  // an under-constrained specular lobe stays near a plausible dielectric. F0 is held near a
  // dielectric's (0.02–0.06 for refractive indices 1.33–1.65; 0.2 before): where the photos
  // missed the peak, the tail's level then says how narrow the lobe is, which a free F0 would
  // absorb. Metals are the metal hypothesis's, whose hue comes from a refit with F0 free.
  float prior_diffuse_sigma = 0.2f;
  float prior_f0_sigma = 0.02f;
  float prior_log_alpha_sigma = 1.5f;
  // Expected measurement noise: floor + relative * radiance (JPEG, sensor, registration).
  // The floor is near a dark sample's own noise (an 8-bit sRGB step is 3e-4 there): wider, a
  // polished metal's dim tail sits inside it and the priors, not its shape, pick the lobe.
  float noise_floor = 0.001f;
  float noise_relative = 0.05f;
  // Residuals beyond this many noise widths count less and less (Cauchy loss).
  float robust_scale = 1.0f;
  // Residuals are weighted by (n.v)^exponent: a pixel's registration error spans 1/(n.v) more
  // surface at grazing. Steeper (3, before), the grazing views that tell a polished metal's
  // rising tail from a dim paint's counted a hundredth as much, and the priors chose the paint.
  float view_weight_exponent = 1.0f;
  // A grazing view also blurs the diffuse texture (its pixel takes in the paint beyond an edge)
  // and strays from Lambert's law: its noise gains this share of the diffuse estimate's
  // radiance times (1/(n.v) - 1). A dark texel's grazing views, a metal's tail, keep their
  // weight; a bright paint's count about as little as under (n.v)^3.
  float grazing_diffuse_noise = 0.2f;
  // A sample's noise also gains this share of the light its reflection shows of the object
  // (FlashReflection), an estimate that takes every surface for a diffuse one: around a metal
  // it is often several times too bright at grazing views. Times the texel's F0 as the first
  // pass fitted it (1 in that pass), since that is all of the estimate's error that reaches
  // the reading: a dielectric's 4 % keeps its samples their weight.
  float reflection_noise = 1.0f;
  // Second pass: each texel refitted with its neighbours' median F0 and alpha as prior, so
  // a lobe glimpsed by one photo cannot turn into a sparkle (0: the base prior). Neighbours
  // are texels near in the atlas whose surface points are near in 3D too: the atlas packs
  // other charts, from elsewhere on the object, a few texels away.
  int neighbourhood_radius = 4;
  // F0's width: 0.05 left a dielectric's F0 as noisy as its own samples made it (suzanne's
  // p90 deviation 0.0125, against 0.0108 at 0.02); a metal's own highlight outweighs it.
  float neighbourhood_f0_sigma = 0.02f;
  float neighbourhood_log_alpha_sigma = 0.5f;
  // A texel whose own samples missed its specular peak (confidence below
  // `region_min_confidence`) looks further, up to `region_radius` texels each side, and takes
  // its prior from the well-sampled texels there whose diffuse albedo is within
  // `region_albedo_tolerance` of its own: the same material, seen better. Off its peak a
  // polished metal is as dark as black paint; its neighbours say which it may be (0: off).
  // 64, not 48: on torus_metal the copper the flash caught least then finds well-seen copper
  // (its unconfident metal texels' F0 error, 90th percentile, 94 % -> 41 %).
  int region_radius = 64;
  float region_min_confidence = 0.5f;
  float region_albedo_tolerance = 0.05f;
  int region_min_texels = 8;
  // The region's fit is kept when its relative RMS error exceeds the neighbourhood's by at most
  // this share.
  float region_max_extra_error = 0.1f;
  // Normal correction (two degrees of freedom in the tangent plane) fitted with the material,
  // its prior a Gaussian of this width on the tangent offset (0.15 ≈ 8.5°) about the mesh's.
  bool refine_normals = true;
  float normal_prior_sigma = 0.15f;
  // In the second pass a texel's normal starts from, and is pulled towards, its neighbours'
  // first-pass normals: the noise of one texel's estimate averages out, while a mesh's
  // error, which spans many texels, stays corrected. The window's radius is
  // `neighbourhood_normal_radius` texels at atlas 1024, in proportion at other resolutions (a
  // patch of surface, not a count of texels); its normal is the centre of a plane fitted to
  // the neighbours' normals, since a plain mean leans towards wherever the window reaches
  // further on a curved surface (a chart's edge, a fold). Wider, the surface's curvature
  // shows; narrower, the noise does.
  float neighbourhood_normal_sigma = 0.05f;
  int neighbourhood_normal_radius = 6;
  // Metal hypothesis: a texel whose fitted diffuse albedo stays below `metal_max_diffuse` is
  // refitted with no diffuse term and F0 of its fitted colour scaled to `metal_f0` (metals
  // reflect 55–100 % at normal incidence; polished gold, silver, copper and brass 91–100 %); the
  // lower total cost, prior included, wins. A rough metal's wide lobe reads as a diffuse albedo
  // of 0.3 and more to a dielectric fit (GGX alpha 0.3, F0 0.9: rho ~ 0.27 at 30 degrees off
  // the peak), hence 0.5.
  bool metal_hypothesis = true;
  float metal_max_diffuse = 0.5f;
  float metal_f0 = 0.95f;
  float metal_f0_sigma = 0.15f;
  float metal_diffuse_sigma = 0.01f;
  // Texels left with no data (fewer than `min_samples`: the underside, a deep fold) take the
  // median material of this many nearest fitted texels in 3D (0: they keep the prior, whose
  // diffuse albedo is the separate stage's estimate: black where no photo saw them).
  int fill_neighbours = 8;

  void Check() const;
};

// What a texel's fit is pulled towards where its samples say little: the first pass uses the
// options' dielectric prior, the second its neighbourhood's fitted values.
struct TexelPrior {
  glm::vec3 diffuse{0.0f};
  glm::vec3 f0{0.04f};
  float log_alpha = -1.386f;  // log 0.25
  // FitOptions' dielectric prior widths.
  float diffuse_sigma = 0.2f, f0_sigma = 0.02f, log_alpha_sigma = 1.5f;
  // The normal to refine about; zero: the mesh's. Its prior's width (tangent offset).
  glm::vec3 normal{0.0f};
  float normal_sigma = 0.15f;
  // The F0 that scales the mirror-direction estimate's noise (its error is F0 times the
  // estimate's): 1 until a first pass has fitted the texel's own.
  float reflection_f0 = 1.0f;
};

// The options' dielectric prior around a diffuse estimate (the first pass's prior).
TexelPrior DielectricPrior(const glm::vec3& diffuse, const FitOptions& options);
// `base` as a metal: no diffuse, F0 of `f0_colour`'s hue at the options' metal reflectance.
TexelPrior MetalPrior(const TexelPrior& base, const glm::vec3& f0_colour,
                      const FitOptions& options);

struct TexelFit {
  Material material;
  glm::vec3 normal{0.0f, 0.0f, 1.0f};  // the refined normal (the mesh's without refinement)
  float rms_error = 0;                 // RMS of residuals relative to the measured radiance scale
  // 0..1: the sample count's share times how much of the specular peak they saw (floor 0.1);
  // 0 only where the texel kept its prior.
  float confidence = 0;
  float lobe_coverage = 0;  // 1: a halfway vector within tan = alpha of the normal; 0: tail only
  int samples = 0;
};

// Fits one texel from its observations; clipped samples are censored (lower bounds).
// `indirect`, when given, holds per observation the flash light that reached the texel off
// the rest of the object (FlashInterreflection): it lights the diffuse term besides the flash.
// `reflected`, when given, holds per observation the radiance of the flash-lit object in the
// texel's mirror direction (FlashReflection): F0 reflects it besides the flash's own lobe.
TexelFit FitTexel(const glm::vec3& x, const glm::vec3& n, const Observation* obs, size_t count,
                  const std::vector<PhotoGeometry>& photos, double flash_intensity,
                  const TexelPrior& prior, const FitOptions& options,
                  const glm::vec3* indirect = nullptr, const glm::vec3* reflected = nullptr);
// The same with the options' dielectric prior around `diffuse_estimate`.
TexelFit FitTexel(const glm::vec3& x, const glm::vec3& n, const Observation* obs, size_t count,
                  const std::vector<PhotoGeometry>& photos, double flash_intensity,
                  const glm::vec3& diffuse_estimate, const FitOptions& options);

// One sample's reading of a texel's diffuse albedo under its fitted material: the radiance
// with the fitted specular and mirror terms taken off, over the diffuse shading,
// (L - F0 (E D G / (4 n.l n.v) + R)) pi / (E + I), and the weight that reading has in the fit
// (1 / its noise, times the shading; Cauchy's weight at the fitted values).
struct DiffuseReading {
  uint32_t photo = 0;
  glm::vec3 albedo{0.0f};
  float weight = 0.0f;
  uint32_t censored = 0;        // bit c: channel c clipped, its reading a lower bound
  float specular_share = 0.0f;  // of the radiance's luminance, the fitted specular terms'
};
// The readings of the samples FitTexel keeps (not the grazing ones) about `normal`, the fit's.
std::vector<DiffuseReading> DiffuseReadings(const glm::vec3& x, const glm::vec3& normal,
                                            const Observation* obs, size_t count,
                                            const std::vector<PhotoGeometry>& photos,
                                            double flash_intensity, const Material& material,
                                            const FitOptions& options,
                                            const glm::vec3* indirect = nullptr,
                                            const glm::vec3* reflected = nullptr);

struct FitSummary {
  size_t texels = 0;
  size_t fitted = 0;  // texels with enough samples
  size_t filled = 0;  // texels without data that took their nearest fitted texels' material
  double mean_rms_error = 0;
  double seconds = 0;
};

// Fits every texel in parallel and returns the maps at atlas resolution.
MaterialMaps FitMaterials(const TexelAtlas& atlas, const SampleStack& samples,
                          const std::vector<PhotoGeometry>& photos, double flash_intensity,
                          const Image& diffuse_estimate, const FitOptions& options,
                          FitSummary* summary, const std::vector<glm::vec3>* indirect = nullptr,
                          const std::vector<glm::vec3>* reflected = nullptr);

}  // namespace relume
