// Fitted maps against a synthetic shoot's truth/maps/ (same UV layout), over the texels seen
// by at least `min_photos` photos.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "relume/bundle.h"
#include "relume/json_io.h"

namespace relume {

// Returns {diffuse_albedo_psnr, f0_metal_median_relative_error, f0_dielectric_median_abs_dev,
// ggx_alpha_median_abs_error, texels} as JSON; refuses truth maps that are missing.
Json CompareWithTruthMaps(const Bundle& bundle, const std::filesystem::path& truth_maps,
                          int min_photos = 3);

// Mean and median angle (degrees) between the truth mesh's normals and, per texel seen by
// `min_photos` photos, the bundle mesh's normals and the fitted normal map; the truth mesh
// must share the bundle's UV layout (e.g. the bundle was made from a perturbed copy of it).
Json CompareNormals(const Bundle& bundle, const Mesh& truth_mesh, int min_photos = 3);

// The material roles truth/maps/ can stand in for, in the bundle manifest's names.
const std::vector<std::string>& TruthMapRoles();

// The bundle's maps with those of `roles` (a subset of TruthMapRoles()) replaced by the truth
// maps resampled onto its atlas; the fitted normal and error maps are kept. `evaluate --maps
// truth` separates the fit's error from the renderer's, and a subset says which map costs it.
MaterialMaps TruthMapsOnAtlas(const Bundle& bundle, const std::filesystem::path& truth_maps,
                              const std::vector<std::string>& roles = TruthMapRoles());

}  // namespace relume
