// The diffuse albedo fitted from all the photos' samples at once. A texel-by-texel fit takes
// each sample as the texel's own, yet a photo pixel integrates the surface over its footprint,
// which spans more than a texel and differs from photo to photo (its distance, its angle to
// the surface). Read through every photo's own footprint, the samples of many photos fix the
// map finer than any one of them: least squares over all texels together.
#pragma once

#include <vector>

#include <glm/glm.hpp>

#include "relume/camera.h"
#include "relume/fitting.h"
#include "relume/material_maps.h"
#include "relume/separation.h"
#include "relume/texel_samples.h"

namespace relume {

struct AlbedoSuperResolutionOptions {
  // The photos' blur (standard deviation of a Gaussian) in photo pixels: the pixel filter, the
  // lens, demosaicing and the separate stage's bilinear lookup together.
  float sigma_pixels = 0.6f;
  // Conjugate-gradient steps: the solve stops short of fitting the photos' noise.
  int iterations = 20;
  // How strongly each texel is held to the map as fitted, relative to its own samples' weight
  // (Tikhonov): where the footprints leave a pattern undetermined, it keeps the fit's.
  float prior_weight = 0.05f;
  // How far a footprint reaches on the surface, in texel spacings (TexelSpacing): beyond it a
  // footprint is cut (an oblique photo's), at most 64 texels.
  float reach_texels = 3.0f;
  // Readings whose fitted specular terms are more than this share of the radiance are left
  // out: what is left of a highlight after its lobe is that lobe's error more than albedo.
  float max_specular_share = 0.5f;

  void Check() const;
};

// Replaces `albedo` (the atlas's map as fitted, texel by texel, from the same samples) by the
// map that, blurred through each photo's footprint (a Gaussian of `sigma_pixels` in that
// photo's pixels, carried onto the surface by its projection), best explains every sample's
// diffuse reading (DiffuseReadings, under `maps`' fitted F0, alpha and normal), each value then
// kept within the range of its 3 x 3 neighbours on the surface in the map as fitted. Texels
// with confidence 0 give no readings, metal ones (F0 above 0.2) none either and keep their
// value, as do texels no footprint reaches. Gutter texels are left as they are (the caller
// fills them from inside). `photos` and `cameras` are the same photos in the same order.
void SuperResolveAlbedo(const TexelAtlas& atlas, const SampleStack& samples,
                        const CameraSet& cameras, const std::vector<PhotoGeometry>& photos,
                        double flash_intensity, const MaterialMaps& maps,
                        const FitOptions& fit_options, const std::vector<glm::vec3>* indirect,
                        const std::vector<glm::vec3>* reflected,
                        const AlbedoSuperResolutionOptions& options, Image* albedo);

}  // namespace relume
