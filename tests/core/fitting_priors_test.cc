// The fit over an atlas (FitMaterials) and its second pass's priors (NeighbourhoodPrior,
// RegionPrior), on flat quads whose texels see synthetic photos (fitting_synthetic.h).
#include "relume/fitting_priors.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "fitting_synthetic.h"
#include "quad_mesh.h"
#include "relume/brdf.h"
#include "relume/mesh.h"
#include "relume/texel_samples.h"

namespace relume {
namespace {

using testing_fit::kFlash;
using testing_fit::MakeTexel;
using testing_fit::ModelRadiance;
using testing_fit::Synthetic;

// A square of side 2 * half in the z = 0 plane, facing +z, its UVs the whole atlas.
Mesh QuadMesh(float half) {
  return testing::SquareMesh(glm::vec3(0.0f), half, {0.0f, 0.0f}, {1.0f, 1.0f});
}

TEST(FitMaterials, FillsMapsAtAtlasTexels) {
  // A flat 2x2-texel-ish quad whose every texel sees the same synthetic photos.
  const Mesh mesh = QuadMesh(0.01f);
  const TexelAtlas atlas = RasterizeAtlas(mesh, 8);
  ASSERT_EQ(atlas.Count(), 64u);
  const Material truth{
      .diffuse_albedo = {0.7f, 0.4f, 0.2f}, .specular_f0 = glm::vec3(0.04f), .alpha = 0.3f};
  const Synthetic base = MakeTexel(truth, 40);
  SampleStack stack;
  stack.offsets.push_back(0);
  for (size_t t = 0; t < atlas.Count(); ++t) {
    const size_t count = t == 5 ? 1 : base.photos.size();  // texel 5: too few
    for (size_t i = 0; i < count; ++i) {
      stack.obs.push_back({uint32_t(i), ModelRadiance(atlas.positions[t], atlas.normals[t],
                                                      base.photos[i], truth)});
    }
    stack.offsets.push_back(stack.obs.size());
  }
  const Image estimate(8, 8, 3, 0.5f);
  FitSummary summary;
  const MaterialMaps maps =
      FitMaterials(atlas, stack, base.photos, kFlash, estimate, FitOptions(), &summary);
  EXPECT_EQ(summary.texels, 64u);
  EXPECT_EQ(summary.fitted, 63u);
  EXPECT_EQ(summary.filled, 1u);
  ASSERT_EQ(maps.diffuse_albedo.width, 8);
  ASSERT_EQ(maps.ggx_alpha.channels, 1);
  for (size_t t = 0; t < atlas.Count(); ++t) {
    const int x = int(atlas.texel_of_index[t] % 8), y = int(atlas.texel_of_index[t] / 8);
    const Material m = maps.At(x, y);
    if (t == 5) {
      EXPECT_EQ(maps.confidence.At(x, y, 0), 0.0f);
      // An under-sampled texel takes its well-fitted neighbours' values, its albedo too (not
      // the separate stage's estimate of 0.5).
      EXPECT_NEAR(m.alpha, truth.alpha, 0.1f * truth.alpha);
      EXPECT_NEAR(m.diffuse_albedo.x, 0.7f, 0.014f);
      continue;
    }
    EXPECT_NEAR(m.diffuse_albedo.x, 0.7f, 0.014f) << t;
    EXPECT_NEAR(m.alpha, 0.3f, 0.03f) << t;
    EXPECT_NEAR(maps.normal.At(x, y, 2), 1.0f, 1e-5f);
  }
}

// The samples of `m` on a quad atlas of side `res` from `base`'s photos: every photo for the
// left half's texels, photos `first_tail_photo` on (those furthest off the normal) for the
// right half's.
SampleStack RightHalfSeesOnlyTheTail(const TexelAtlas& atlas, int res, const Synthetic& base,
                                     const Material& m, size_t first_tail_photo) {
  SampleStack stack;
  stack.offsets.push_back(0);
  for (size_t t = 0; t < atlas.Count(); ++t) {
    const bool tail_only = int(atlas.texel_of_index[t] % res) >= res / 2;
    for (size_t i = tail_only ? first_tail_photo : 0; i < base.photos.size(); ++i) {
      stack.obs.push_back(
          {uint32_t(i), ModelRadiance(atlas.positions[t], atlas.normals[t], base.photos[i], m)});
    }
    stack.offsets.push_back(stack.obs.size());
  }
  return stack;
}

// A 4 cm quad of 24 x 24 texels of `m`, seen by 64 photos, its right half only by photos
// `first_tail_photo` on (RightHalfSeesOnlyTheTail).
struct HalfTailQuad {
  static constexpr int kRes = 24;
  TexelAtlas atlas;
  Synthetic base;
  SampleStack stack;

  // The maps fitted with the mesh's normals kept, from a flat diffuse estimate of `albedo`.
  MaterialMaps Fit(float albedo) const {
    FitOptions options;
    options.refine_normals = false;
    return FitMaterials(atlas, stack, base.photos, kFlash, Image(kRes, kRes, 3, albedo), options,
                        nullptr);
  }
};

HalfTailQuad MakeHalfTailQuad(const Material& m, size_t first_tail_photo) {
  HalfTailQuad q;
  q.atlas = RasterizeAtlas(QuadMesh(0.02f), HalfTailQuad::kRes);
  q.base = MakeTexel(m, 64);
  q.stack = RightHalfSeesOnlyTheTail(q.atlas, HalfTailQuad::kRes, q.base, m, first_tail_photo);
  return q;
}

// A polished gold quad whose right half the photos saw only from 44 degrees off the normal and
// beyond (the lobe's tail): those texels take their prior from the well-sampled gold around them.
TEST(FitMaterials, TexelsThatMissedThePeakTakeTheirMaterialsPrior) {
  const Material gold{
      .diffuse_albedo = glm::vec3(0.0f), .specular_f0 = {0.95f, 0.8f, 0.4f}, .alpha = 0.08f};
  const HalfTailQuad quad = MakeHalfTailQuad(gold, 40);
  const TexelAtlas& atlas = quad.atlas;
  const int res = HalfTailQuad::kRes;
  const MaterialMaps maps = quad.Fit(0.02f);
  int tail_texels = 0;
  for (size_t t = 0; t < atlas.Count(); ++t) {
    const int x = int(atlas.texel_of_index[t] % res), y = int(atlas.texel_of_index[t] / res);
    const Material m = maps.At(x, y);
    if (x < res / 2) {
      EXPECT_GT(maps.confidence.At(x, y, 0), 0.5f);
      continue;
    }
    ++tail_texels;
    EXPECT_LT(maps.confidence.At(x, y, 0), 0.5f) << x << "," << y;
    for (int c = 0; c < 3; ++c) {
      EXPECT_NEAR(m.specular_f0[c], gold.specular_f0[c], 0.1f * gold.specular_f0[c])
          << x << "," << y << " F0[" << c << "]";
    }
    EXPECT_NEAR(m.alpha, gold.alpha, 0.2f * gold.alpha) << x << "," << y;
  }
  EXPECT_EQ(tail_texels, res * res / 2);
}

// A rough dielectric quad whose right half the photos saw only from 57 degrees off the normal
// and beyond, where its faint lobe leaves alpha loose: those texels take the alpha the left half
// measured, although it lies nearer the base prior's 0.25 than the neighbourhood prior's width.
TEST(FitMaterials, TexelsThatMissedThePeakTakeTheRegionsAlphaEvenNearTheirOwn) {
  const Material paint{
      .diffuse_albedo = glm::vec3(0.5f), .specular_f0 = glm::vec3(0.04f), .alpha = 0.18f};
  const HalfTailQuad quad = MakeHalfTailQuad(paint, 52);
  const TexelAtlas& atlas = quad.atlas;
  const int res = HalfTailQuad::kRes;
  const FitOptions defaults;
  ASSERT_LT(std::abs(std::log(defaults.prior_alpha / paint.alpha)),
            defaults.neighbourhood_log_alpha_sigma);
  const MaterialMaps maps = quad.Fit(0.5f);
  for (size_t t = 0; t < atlas.Count(); ++t) {
    const int x = int(atlas.texel_of_index[t] % res), y = int(atlas.texel_of_index[t] / res);
    EXPECT_EQ(maps.confidence.At(x, y, 0) > 0.5f, x < res / 2) << x << "," << y;
    EXPECT_NEAR(maps.ggx_alpha.At(x, y, 0), paint.alpha, 0.1f * paint.alpha) << x << "," << y;
  }
}

// Two charts packed side by side in a 1024 atlas, at 0.5 mm a texel: chart A a cylinder of
// radius 2 cm about the y axis (x = 0..7, its normal turning 1.4 degrees a texel), chart B
// (x = 9..15) a flat patch 30 cm away facing +y. A's texels at its edge must take their
// normal prior from A alone, and not lean towards where the window reaches further.
TEST(NeighbourhoodPrior, StaysOnItsChartAndFollowsItsCurvature) {
  constexpr int kRes = 1024, kRows = 16;
  constexpr float kTexel = 0.0005f, kRadius = 0.02f;
  TexelAtlas atlas;
  atlas.resolution = kRes;
  atlas.index_of_texel.assign(size_t(kRes) * kRes, -1);
  std::vector<TexelFit> fits;
  auto add = [&](int x, int y, const glm::vec3& p, const glm::vec3& n, float f0) {
    atlas.index_of_texel[size_t(y) * kRes + x] = int32_t(atlas.Count());
    atlas.texel_of_index.push_back(uint32_t(y * kRes + x));
    atlas.positions.push_back(p);
    atlas.normals.push_back(n);
    atlas.inside.push_back(1);
    TexelFit fit;
    fit.normal = n;
    fit.material.specular_f0 = glm::vec3(f0);
    fit.material.alpha = 0.2f;
    fit.confidence = 1.0f;
    fits.push_back(fit);
  };
  auto cylinder_normal = [&](int x) {
    const float theta = float(x - 4) * kTexel / kRadius;
    return glm::vec3(std::sin(theta), 0.0f, std::cos(theta));
  };
  for (int y = 0; y < kRows; ++y) {
    for (int x = 0; x < 8; ++x) {
      const glm::vec3 n = cylinder_normal(x);
      add(x, y, kRadius * n + glm::vec3(0, float(y) * kTexel, 0), n, 0.04f);
    }
    for (int x = 9; x < 16; ++x) {
      add(x, y, glm::vec3(0.3f + float(x) * kTexel, 0.1f, float(y) * kTexel), {0, 1, 0}, 0.9f);
    }
  }
  const float spacing = TexelSpacing(atlas);
  EXPECT_NEAR(spacing, kTexel, 0.05f * kTexel);

  FitOptions options;
  const TexelPrior base = DielectricPrior(glm::vec3(0.5f), options);
  auto angle_deg = [](const glm::vec3& a, const glm::vec3& b) {
    return glm::degrees(std::acos(std::clamp(glm::dot(glm::normalize(a), b), -1.0f, 1.0f)));
  };
  for (int x : {0, 4, 7}) {
    const size_t t = size_t(atlas.Lookup(x, kRows / 2));
    const TexelPrior prior = NeighbourhoodPrior(atlas, fits, t, spacing, options, base);
    // A plane through the normals (the window reaches 6 texels, 8.6 degrees of turn, one way
    // at the edges): within a few tenths of a degree, where their plain mean leans by degrees.
    EXPECT_LT(angle_deg(prior.normal, cylinder_normal(x)), 0.3f) << "x = " << x;
    EXPECT_FLOAT_EQ(prior.normal_sigma, options.neighbourhood_normal_sigma);
    EXPECT_NEAR(prior.f0.x, 0.04f, 1e-6f) << "x = " << x;
  }
  // Without refinement the prior has no normal of its own (the mesh's is used).
  options.refine_normals = false;
  const size_t edge = size_t(atlas.Lookup(7, kRows / 2));
  EXPECT_EQ(glm::length(NeighbourhoodPrior(atlas, fits, edge, spacing, options, base).normal),
            0.0f);
}

// A strip of 40 x 8 texels: a polished copper seen near its peak at x < 20, seen only off it
// (confidence 0.2, fitted as black paint) beyond, with a bright dielectric's texels among
// the well-seen ones. The unconfident dark texels take the copper's lobe as a metal prior;
// a bright unconfident texel finds no material like its own; a confident one keeps its own.
TEST(RegionPrior, ADarkTexelTakesTheLobeOfTheMetalSeenBetterBesideIt) {
  constexpr int kRes = 64, kColumns = 40, kRows = 8;
  TexelAtlas atlas;
  atlas.resolution = kRes;
  atlas.index_of_texel.assign(size_t(kRes) * kRes, -1);
  std::vector<TexelFit> fits;
  const glm::vec3 copper(0.95f, 0.64f, 0.54f);
  for (int y = 0; y < kRows; ++y) {
    for (int x = 0; x < kColumns; ++x) {
      atlas.index_of_texel[size_t(y) * kRes + x] = int32_t(atlas.Count());
      atlas.texel_of_index.push_back(uint32_t(y * kRes + x));
      atlas.positions.push_back(glm::vec3(float(x), float(y), 0.0f) * 0.001f);
      atlas.normals.push_back({0, 0, 1});
      atlas.inside.push_back(1);
      TexelFit fit;
      fit.samples = 20;
      if (x < 20 && (x + y) % 5 != 0) {  // the copper, seen near its peak
        fit.material = {glm::vec3(0.0f), copper, 0.05f};
        fit.confidence = 0.9f;
      } else if (x < 20) {  // a bright dielectric among it, also well seen
        fit.material = {glm::vec3(0.6f), glm::vec3(0.04f), 0.3f};
        fit.confidence = 0.9f;
      } else {  // the copper seen off its peak: black paint to its own samples
        fit.material = {glm::vec3(0.01f), glm::vec3(0.04f), 0.25f};
        fit.confidence = 0.2f;
      }
      fits.push_back(fit);
    }
  }
  FitOptions options;
  const size_t dark = size_t(atlas.Lookup(30, 4));
  const TexelPrior local = DielectricPrior(fits[dark].material.diffuse_albedo, options);
  TexelPrior region;
  ASSERT_TRUE(RegionPrior(atlas, fits, dark, options, local, &region));
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(region.f0[c], copper[c], 1e-6f) << "channel " << c;
  EXPECT_NEAR(region.log_alpha, std::log(0.05f), 1e-5f);
  EXPECT_EQ(region.diffuse, glm::vec3(0.0f));  // as a metal: no diffuse term, held there
  EXPECT_FLOAT_EQ(region.diffuse_sigma, options.metal_diffuse_sigma);
  EXPECT_FLOAT_EQ(region.f0_sigma, options.metal_f0_sigma);

  // An unconfident bright texel: no well-seen texel of its albedo (the dielectric's 0.6 is
  // more than the tolerance away).
  TexelFit& bright = fits[size_t(atlas.Lookup(35, 4))];
  bright.material.diffuse_albedo = glm::vec3(0.3f);
  EXPECT_FALSE(RegionPrior(atlas, fits, size_t(atlas.Lookup(35, 4)), options, local, &region));
  // A confident texel keeps its own fit; and with the region prior off, none has one.
  EXPECT_FALSE(RegionPrior(atlas, fits, size_t(atlas.Lookup(3, 4)), options, local, &region));
  options.region_radius = 0;
  EXPECT_FALSE(RegionPrior(atlas, fits, dark, options, local, &region));
}

}  // namespace
}  // namespace relume
