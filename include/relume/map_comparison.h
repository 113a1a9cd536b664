// Fitted maps against a synthetic shoot's truth/maps/, over the texels seen by at least
// `min_photos` photos. Texels find their place in the truth through a TruthCorrespondence:
// a bundle made on the truth mesh shares its UVs, one reconstructed from photos does not.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "relume/bundle.h"
#include "relume/json_io.h"

namespace relume {

// Where each atlas texel of a bundle lies on the truth mesh: its UV in the truth's maps and
// the truth's normal there. When the bundle's mesh has the truth's UV layout (its faces with
// the same corner UVs) a texel is at its own UV; otherwise at the closest point of the truth
// surface (the bundle already in the truth's frame: `evaluate --align mesh`).
struct TruthCorrespondence {
  bool same_layout = false;
  std::vector<glm::vec2> uv;      // per atlas texel index
  std::vector<glm::vec3> normal;  // unit; zero where the truth has none (same layout only)
  std::vector<float> distance;    // to the truth surface (m); 0 with the same layout
};
TruthCorrespondence CorrespondToTruth(const Bundle& bundle, const Mesh& truth_mesh);
// Without a truth mesh: the bundle is taken to share the truth maps' UV layout (no normals).
TruthCorrespondence AssumeSameLayout(const Bundle& bundle);

// Returns {diffuse_albedo_psnr, f0_metal_median_relative_error, f0_dielectric_median_abs_dev,
// ggx_alpha_median_abs_error, texels} as JSON; refuses truth maps that are missing.
Json CompareWithTruthMaps(const Bundle& bundle, const std::filesystem::path& truth_maps,
                          const TruthCorrespondence& truth, int min_photos = 3);

// Mean and median angle (degrees) between the truth mesh's normals and, per texel seen by
// `min_photos` photos, the bundle mesh's normals and the fitted normal map.
Json CompareNormals(const Bundle& bundle, const TruthCorrespondence& truth, int min_photos = 3);

// The material roles truth/maps/ can stand in for, in the bundle manifest's names.
const std::vector<std::string>& TruthMapRoles();

// The bundle's maps with those of `roles` (a subset of TruthMapRoles()) replaced by the truth
// maps resampled onto its atlas; the fitted normal and error maps are kept. `evaluate --maps
// truth` separates the fit's error from the renderer's, and a subset says which map costs it.
MaterialMaps TruthMapsOnAtlas(const Bundle& bundle, const std::filesystem::path& truth_maps,
                              const TruthCorrespondence& truth,
                              const std::vector<std::string>& roles = TruthMapRoles());

}  // namespace relume
