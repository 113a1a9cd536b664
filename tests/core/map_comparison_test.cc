// The fitted maps against truth maps: the figures issue targets are read from.
#include "relume/map_comparison.h"

#include <gtest/gtest.h>

#include <cmath>

#include "quad_mesh.h"
#include "test_paths.h"

namespace relume {
namespace {

constexpr int kRes = 32;

// One quad covering most of UV space, every texel seen by 4 photos; fitted maps constant.
Bundle QuadBundle() {
  Bundle b;
  b.mesh = testing::SquareMesh({0.5f, 0.5f, 0.0f}, 0.5f, {0.05f, 0.05f}, {0.95f, 0.95f});
  b.atlas = RasterizeAtlas(b.mesh, kRes);
  b.maps.diffuse_albedo = Image(kRes, kRes, 3, 0.51f);  // truth 0.5: 40 dB
  b.maps.specular_f0 = Image(kRes, kRes, 3, 0.04f);
  b.maps.ggx_alpha = Image(kRes, kRes, 1, 0.3f);
  b.maps.normal = Image(kRes, kRes, 3, 0.0f);
  b.maps.fit_error = Image(kRes, kRes, 1, 0.0f);
  b.maps.confidence = Image(kRes, kRes, 1, 1.0f);
  b.ibr_samples.offsets.resize(b.atlas.Count() + 1);
  for (size_t t = 0; t <= b.atlas.Count(); ++t) b.ibr_samples.offsets[t] = 4 * t;
  b.ibr_samples.obs.resize(4 * b.atlas.Count());
  return b;
}

// Truth maps: albedo 0.5, alpha 0.3, dielectric F0 0.04 on the left half of UV space and
// metal F0 0.9 on the right half.
std::filesystem::path WriteTruthMaps(const std::string& name) {
  const std::filesystem::path dir = testing::TempDir(name);
  Image f0(kRes, kRes, 3, 0.04f), metallic(kRes, kRes, 3, 0.0f);
  for (int y = 0; y < kRes; ++y) {
    for (int x = kRes / 2; x < kRes; ++x) {
      f0.SetRgb(x, y, glm::vec3(0.9f));
      metallic.SetRgb(x, y, glm::vec3(1.0f));
    }
  }
  WriteImage(dir / "diffuse_albedo.exr", Image(kRes, kRes, 3, 0.5f), true);
  WriteImage(dir / "specular_f0.exr", f0, true);
  WriteImage(dir / "ggx_alpha.exr", Image(kRes, kRes, 3, 0.3f), true);
  WriteImage(dir / "metallic.png", metallic);
  return dir;
}

TEST(MapComparison, MeasuresEachMapAndSplitsByConfidence) {
  const std::filesystem::path truth = WriteTruthMaps("map_comparison");
  Bundle b = QuadBundle();
  // Right half: F0 0.45 (50 % low); its upper rows unconfident with alpha 0.1 too high.
  for (int y = 0; y < kRes; ++y) {
    for (int x = kRes / 2; x < kRes; ++x) {
      b.maps.specular_f0.SetRgb(x, y, glm::vec3(0.45f));
      if (y < kRes / 2) {
        b.maps.confidence.At(x, y, 0) = 0.2f;
        b.maps.ggx_alpha.At(x, y, 0) = 0.4f;
      }
    }
  }
  const Json m = CompareWithTruthMaps(b, truth, CorrespondToTruth(b, b.mesh), 3);
  EXPECT_NEAR(m.at("diffuse_albedo_psnr").get<double>(), 40.0, 0.01);
  EXPECT_NEAR(m.at("f0_metal_median_relative_error").get<double>(), 0.5, 1e-3);
  EXPECT_NEAR(m.at("f0_dielectric_median_abs_deviation").get<double>(), 0.0, 1e-6);
  EXPECT_GT(m.at("metal_texels").get<size_t>(), 100u);
  EXPECT_GT(m.at("dielectric_texels").get<size_t>(), 100u);
  const Json& split = m.at("by_confidence");
  EXPECT_NEAR(split.at("confident").at("ggx_alpha_median_abs_error").get<double>(), 0.0, 1e-6);
  EXPECT_NEAR(split.at("unconfident").at("ggx_alpha_median_abs_error").get<double>(), 0.1, 1e-6);
  EXPECT_EQ(split.at("confident").at("texels").get<size_t>() +
                split.at("unconfident").at("texels").get<size_t>(),
            m.at("texels").get<size_t>());
  // A quarter of the texels is unconfident and 0.1 off: the 90th percentile sees them.
  EXPECT_NEAR(m.at("ggx_alpha_p90_abs_error").get<double>(), 0.1, 1e-6);
  EXPECT_NEAR(m.at("ggx_alpha_median_abs_error").get<double>(), 0.0, 1e-6);
}

// A truth albedo with detail at the scale of one texel (a 0.4 / 0.6 checkerboard) against a
// fitted map that has none (0.5): texel by texel 20 dB, at the scale of 3 x 3 texels above 30,
// and the truth's own 3 x 3 means as far from it as the fitted map. One photo 2 m above the
// quad with a focal length of 100 px: a pixel is 2 cm, the texels 1 / (0.9 * 32) m apart.
TEST(MapComparison, SaysWhatDetailTheTruthHasBelowThreeTexels) {
  const std::filesystem::path truth = WriteTruthMaps("map_comparison_detail");
  Image checker(kRes, kRes, 3);
  for (int y = 0; y < kRes; ++y) {
    for (int x = 0; x < kRes; ++x) checker.SetRgb(x, y, glm::vec3((x + y) % 2 ? 0.6f : 0.4f));
  }
  WriteImage(truth / "diffuse_albedo.exr", checker, true);
  Bundle b = QuadBundle();
  b.maps.diffuse_albedo = Image(kRes, kRes, 3, 0.5f);
  Camera above;
  above.intrinsics = {64, 64, 100, 100, 32, 32};
  above.R = glm::dmat3(1, 0, 0, 0, -1, 0, 0, 0, -1);  // looking down -z
  above.t = -above.R * glm::dvec3(0.5, 0.5, 2.0);
  b.cameras.cameras = {above};
  const Json m = CompareWithTruthMaps(b, truth, CorrespondToTruth(b, b.mesh), 3);
  EXPECT_NEAR(m.at("diffuse_albedo_psnr").get<double>(), 20.0, 0.01);
  EXPECT_GT(m.at("diffuse_albedo_psnr_3x3").get<double>(), 30.0);
  EXPECT_LT(m.at("truth_albedo_3x3_psnr").get<double>(), 22.0);
  EXPECT_NEAR(m.at("photo_pixel_texels").get<double>(), 0.02 * 0.9 * kRes, 0.02);
}

TEST(MapComparison, TexelsSeenByTooFewPhotosAreRefused) {
  const std::filesystem::path truth = WriteTruthMaps("map_comparison_few");
  Bundle b = QuadBundle();
  EXPECT_ANY_THROW(CompareWithTruthMaps(b, truth, CorrespondToTruth(b, b.mesh), 5));
}

TEST(MapComparison, TruthMapsReplaceOnlyTheRolesAskedFor) {
  const std::filesystem::path truth = WriteTruthMaps("map_comparison_roles");
  const Bundle b = QuadBundle();
  const uint32_t left = b.atlas.texel_of_index.front();
  const int x = int(left % kRes), y = int(left / kRes);
  ASSERT_LT(x, kRes / 2);  // a dielectric texel of the truth
  const TruthCorrespondence same = CorrespondToTruth(b, b.mesh);
  ASSERT_TRUE(same.same_layout);

  const MaterialMaps alpha_only = TruthMapsOnAtlas(b, truth, same, {"ggx_alpha"});
  EXPECT_NEAR(alpha_only.ggx_alpha.At(x, y, 0), 0.3f, 1e-6f);
  EXPECT_NEAR(alpha_only.diffuse_albedo.Rgb(x, y).x, 0.51f, 1e-6f);  // fitted, kept

  const MaterialMaps all = TruthMapsOnAtlas(b, truth, same);
  EXPECT_NEAR(all.diffuse_albedo.Rgb(x, y).y, 0.5f, 1e-6f);
  EXPECT_NEAR(all.specular_f0.Rgb(x, y).z, 0.04f, 1e-6f);
  // The metal half's F0 comes through on the right.
  const uint32_t right = b.atlas.texel_of_index.back();
  EXPECT_NEAR(all.specular_f0.Rgb(int(right % kRes), int(right / kRes)).x, 0.9f, 1e-6f);

  EXPECT_ANY_THROW(TruthMapsOnAtlas(b, truth, same, {"normal"}));
}

// A bundle reconstructed from photos has its own mesh and atlas: the truth quad seen by a mesh
// of the same square whose UVs are mirrored (u -> 1 - u) and which lies 1 mm above it. Its
// texels must find the truth maps at their closest truth point, not at their own UV: the
// metal half of the truth is at x > 0.5 in space, which is u < 0.5 in the bundle's atlas.
TEST(MapComparison, AReconstructedMeshFindsTheTruthByItsSurface) {
  const std::filesystem::path truth_dir = WriteTruthMaps("map_comparison_surface");
  const Bundle truth = QuadBundle();
  Bundle b = QuadBundle();
  for (glm::vec3& p : b.mesh.positions) p.z += 0.001f;
  for (glm::vec2& uv : b.mesh.corner_uvs) uv.x = 1.0f - uv.x;
  b.mesh.ComputeNormals();
  b.atlas = RasterizeAtlas(b.mesh, kRes);
  // The fitted F0: 0.9 where the bundle's own atlas has u < 0.5, i.e. over the truth's metal.
  for (int y = 0; y < kRes; ++y) {
    for (int x = 0; x < kRes / 2; ++x) b.maps.specular_f0.SetRgb(x, y, glm::vec3(0.9f));
  }
  const TruthCorrespondence by_surface = CorrespondToTruth(b, truth.mesh);
  EXPECT_FALSE(by_surface.same_layout);
  for (float d : by_surface.distance) EXPECT_NEAR(d, 0.001f, 1e-5f);
  const Json m = CompareWithTruthMaps(b, truth_dir, by_surface, 3);
  EXPECT_NEAR(m.at("f0_metal_median_relative_error").get<double>(), 0.0, 1e-3);
  EXPECT_NEAR(m.at("f0_dielectric_median_abs_deviation").get<double>(), 0.0, 1e-6);
  // Taken at their own UVs, the halves would swap: every F0 wrong.
  const Json wrong = CompareWithTruthMaps(b, truth_dir, CorrespondToTruth(b, b.mesh), 3);
  EXPECT_GT(wrong.at("f0_metal_median_relative_error").get<double>(), 0.9);
  const Json normals = CompareNormals(b, by_surface, 3);
  EXPECT_LT(normals.at("mesh_mean_deg").get<double>(), 0.01);
}

}  // namespace
}  // namespace relume
