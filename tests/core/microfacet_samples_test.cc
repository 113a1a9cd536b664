// The microfacet samples the image-based renderer blends (METHOD §3): what stays of a photo's
// radiance once the fitted diffuse term, under the flash and its interreflection, is taken out.
#include <gtest/gtest.h>

#include <cmath>

#include "relume/brdf.h"
#include "relume/error.h"
#include "relume/separation.h"

namespace relume {
namespace {

class MicrofacetSamplesTest : public ::testing::Test {
 protected:
  void SetUp() override {
    atlas_.resolution = 1;
    atlas_.index_of_texel = {0};
    atlas_.texel_of_index = {0};
    atlas_.positions = {glm::vec3(0.0f)};
    atlas_.normals = {glm::vec3(0, 0, 1)};
    atlas_.inside = {1};
    // Two photos, flash beside the lens, 0.5 m and 0.8 m away at different angles.
    photos_ = {{{0.0f, 0.1f, 0.5f}, {0.0f, 0.12f, 0.5f}},
               {{0.4f, 0.0f, 0.7f}, {0.42f, 0.0f, 0.7f}}};
    albedo_ = Image(1, 1, 3);
    albedo_.SetRgb(0, 0, kAlbedo);
    samples_.offsets = {0, 2};
    for (uint32_t p = 0; p < 2; ++p) {
      const SampleGeometry g = ObservationGeometry(glm::vec3(0.0f), atlas_.normals[0], photos_[p]);
      const glm::vec3 indirect = kIndirect * float(p + 1);
      // A purely diffuse surface lit by the flash and by light off the rest of the object.
      const glm::vec3 radiance =
          kAlbedo / float(kPi) * (float(kFlash) * g.n_dot_l / g.r2 + indirect);
      samples_.obs.push_back({p, radiance, 0u});
      indirect_.push_back(indirect);
    }
  }

  static constexpr double kFlash = 2.0;
  const glm::vec3 kAlbedo{0.6f, 0.4f, 0.2f};
  const glm::vec3 kIndirect{0.3f, 0.2f, 0.1f};
  TexelAtlas atlas_;
  std::vector<PhotoGeometry> photos_;
  Image albedo_;
  SampleStack samples_;
  std::vector<glm::vec3> indirect_;
};

TEST_F(MicrofacetSamplesTest, DiffuseUnderFlashAndInterreflectionLeavesNoSpecular) {
  const SampleStack m = MicrofacetSamples(atlas_, samples_, photos_, kFlash, albedo_, &indirect_);
  ASSERT_EQ(m.obs.size(), 2u);
  for (const Observation& o : m.obs) {
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(o.radiance[c], 0.0f, 1e-5f) << "photo " << o.photo;
  }
}

TEST_F(MicrofacetSamplesTest, WithoutInterreflectionTheBounceReadsAsSpecular) {
  const SampleStack m = MicrofacetSamples(atlas_, samples_, photos_, kFlash, albedo_);
  for (const Observation& o : m.obs) {
    const SampleGeometry g =
        ObservationGeometry(glm::vec3(0.0f), atlas_.normals[0], photos_[o.photo]);
    // M = 4 S r^2 (n.v) / E with S the bounce's diffuse radiance.
    const glm::vec3 bounce = kAlbedo / float(kPi) * indirect_[o.photo];
    const glm::vec3 expected = 4.0f * bounce * g.r2 * g.n_dot_v / float(kFlash);
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(o.radiance[c], expected[c], 1e-5f);
    EXPECT_GT(o.radiance.x, 0.0f);
  }
}

TEST_F(MicrofacetSamplesTest, RefusesInterreflectionOfAnotherLength) {
  indirect_.pop_back();
  EXPECT_THROW(MicrofacetSamples(atlas_, samples_, photos_, kFlash, albedo_, &indirect_), Error);
}

// A glossy texel's photos also show the lit walls in its mirror direction, F0 times their
// radiance: the fit explained that light, and it is no part of the lobe's response to the flash.
TEST_F(MicrofacetSamplesTest, TheLitWallsSeenInReflectionAreTakenOut) {
  const glm::vec3 f0(0.9f, 0.6f, 0.3f);
  Image f0_map(1, 1, 3);
  f0_map.SetRgb(0, 0, f0);
  std::vector<glm::vec3> reflected;
  for (Observation& o : samples_.obs) {
    reflected.push_back(glm::vec3(0.05f, 0.04f, 0.02f) * float(o.photo + 1));
    o.radiance += f0 * reflected.back();
  }
  const SampleStack m = MicrofacetSamples(atlas_, samples_, photos_, kFlash, albedo_, &indirect_,
                                          &reflected, &f0_map);
  for (const Observation& o : m.obs) {
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(o.radiance[c], 0.0f, 1e-5f) << "photo " << o.photo;
  }
  // Left in, it reads as specular.
  const SampleStack left_in =
      MicrofacetSamples(atlas_, samples_, photos_, kFlash, albedo_, &indirect_);
  EXPECT_GT(left_in.obs[1].radiance.x, 0.01f);
  EXPECT_THROW(MicrofacetSamples(atlas_, samples_, photos_, kFlash, albedo_, &indirect_, &reflected,
                                 nullptr),
               Error);
  reflected.pop_back();
  EXPECT_THROW(MicrofacetSamples(atlas_, samples_, photos_, kFlash, albedo_, &indirect_, &reflected,
                                 &f0_map),
               Error);
}

// Where the fit refined the texel's normal, the renderer shades about it, and the diffuse term
// taken out of the photos must be the one about it: a diffuse surface whose true normal is
// tilted 10 degrees leaves no specular about that normal, and reads as specular about the
// atlas' own.
TEST_F(MicrofacetSamplesTest, TheDiffuseTermIsTakenOutAboutTheShadingNormals) {
  const float tilt = glm::radians(10.0f);
  const std::vector<glm::vec3> normals = {glm::vec3(std::sin(tilt), 0.0f, std::cos(tilt))};
  for (Observation& o : samples_.obs) {
    const SampleGeometry g = ObservationGeometry(glm::vec3(0.0f), normals[0], photos_[o.photo]);
    o.radiance = kAlbedo / float(kPi) * float(kFlash) * g.n_dot_l / g.r2;
  }
  const SampleStack about_refined = MicrofacetSamples(atlas_, samples_, photos_, kFlash, albedo_,
                                                      nullptr, nullptr, nullptr, &normals);
  for (const Observation& o : about_refined.obs) {
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(o.radiance[c], 0.0f, 1e-5f) << "photo " << o.photo;
  }
  const SampleStack about_mesh = MicrofacetSamples(atlas_, samples_, photos_, kFlash, albedo_);
  EXPECT_GT(std::abs(about_mesh.obs[1].radiance.x), 0.01f);
  const std::vector<glm::vec3> none;
  EXPECT_THROW(MicrofacetSamples(atlas_, samples_, photos_, kFlash, albedo_, nullptr, nullptr,
                                 nullptr, &none),
               Error);
}

}  // namespace
}  // namespace relume
