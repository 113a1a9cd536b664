// Fitted maps against a synthetic shoot's truth/maps/ (same UV layout), over the texels seen
// by at least `min_photos` photos.
#pragma once

#include <filesystem>

#include "relume/bundle.h"
#include "relume/json_io.h"

namespace relume {

// Returns {diffuse_albedo_psnr, f0_metal_median_relative_error, f0_dielectric_median_abs_dev,
// ggx_alpha_median_abs_error, texels} as JSON; refuses truth maps that are missing.
Json CompareWithTruthMaps(const Bundle& bundle, const std::filesystem::path& truth_maps,
                          int min_photos = 3);

// The truth maps resampled onto the bundle's atlas (the fitted normal and error maps are kept),
// so `evaluate --maps truth` separates the fit's error from the renderer's.
MaterialMaps TruthMapsOnAtlas(const Bundle& bundle, const std::filesystem::path& truth_maps);

}  // namespace relume
