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
// Every problem found in a bundle, empty when it is valid (`relume validate`).
std::vector<std::string> ValidateBundle(const std::filesystem::path& dir);

}  // namespace relume
