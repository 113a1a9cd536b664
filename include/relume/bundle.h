// The relightable bundle: a versioned, self-describing folder with manifest.json listing every
// file with its role, size and SHA-256. Readers verify it before trusting any byte.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "relume/camera.h"
#include "relume/json_io.h"
#include "relume/material_maps.h"
#include "relume/mesh.h"
#include "relume/shoot.h"
#include "relume/similarity.h"
#include "relume/texel_samples.h"

namespace relume {

constexpr int kBundleSchemaVersion = 1;

struct Bundle {
  Mesh mesh;
  CameraSet cameras;  // the photos' cameras, indexed by Observation::photo
  FlashCalibration flash;
  TexelAtlas atlas;
  MaterialMaps maps;
  SampleStack ibr_samples;  // per texel: photo index and microfacet sample M_i (METHOD §3)
  Json provenance;          // what made it: stages, parameters, versions
};

// Writes every file into `dir` (which must be empty or new) and the manifest last.
void WriteBundle(const std::filesystem::path& dir, const Bundle& bundle);
// Verifies the manifest (schema, safe relative paths, sizes, checksums) and reads the bundle.
Bundle ReadBundle(const std::filesystem::path& dir);
// Makes the bundle as if only `count` of its photos, spread evenly over the shoot's order, had
// been taken (all of them when it has no more): their cameras and image-based samples,
// renumbered, in place. The maps stay as fitted from every photo. For timing the image-based
// renderer, whose cost grows with the samples per texel, at a photo count the shoot lacks.
void KeepPhotoSubset(Bundle* bundle, size_t count);
// The bundle seen from the frame x' = S(x): mesh, texel positions and normals, the normal map
// (world-space), the photos' cameras and the flash's offset (metres in the camera frame) move
// with it; the other maps and the samples (radiance per texel) are unchanged.
void TransformBundle(Bundle* bundle, const Similarity& s);

// Every problem found in a bundle, empty when it is valid (`relume validate`).
std::vector<std::string> ValidateBundle(const std::filesystem::path& dir);

}  // namespace relume
