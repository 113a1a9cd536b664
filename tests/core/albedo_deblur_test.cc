// Deblurring the diffuse albedo: a blurred edge between two paints comes back sharper, flat
// paint stays as it is, and no chart borrows from another packed beside it in the atlas; the
// rings along a chart's edge, which saw beyond it, take the paint from inside; a paint edge along
// a seam sharpens from both charts, as the photos blurred it on the surface.
#include "relume/albedo_deblur.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "quad_mesh.h"
#include "relume/error.h"

namespace relume {
namespace {

constexpr int kRes = 64;

// `count` 2 cm squares facing +z, 50 cm apart along z, side by side in the atlas (square i
// fills the i-th vertical strip), so that neighbouring strips are atlas neighbours only.
Mesh SquaresSideBySide(int count) {
  Mesh mesh;
  for (int i = 0; i < count; ++i) {
    testing::AppendQuad(&mesh, testing::SquareCorners({0, 0, 0.5f * float(i)}, 0.01f),
                        {float(i) / float(count), 0}, {float(i + 1) / float(count), 1});
  }
  mesh.ComputeNormals();
  return mesh;
}

// A standard normal's CDF.
double Phi(double x) { return 0.5 * std::erfc(-x / std::sqrt(2.0)); }

TEST(AlbedoDeblur, SharpensABlurredEdgeAndLeavesFlatPaint) {
  const TexelAtlas atlas = RasterizeAtlas(SquaresSideBySide(1), kRes);
  const double edge = 32.0, sigma = 1.0;
  const glm::vec3 dark(0.1f, 0.2f, 0.1f), light(0.7f, 0.5f, 0.3f);
  Image albedo(kRes, kRes, 3, 0.0f);
  for (size_t t = 0; t < atlas.Count(); ++t) {
    const uint32_t texel = atlas.texel_of_index[t];
    const int x = int(texel % kRes), y = int(texel / kRes);
    // The edge as the photos saw it: the paints' step through a Gaussian of sigma texels.
    const float share = float(Phi((x + 0.5 - edge) / sigma));
    albedo.SetRgb(x, y, dark + share * (light - dark));
  }
  // The squared error to the paints' step (as PSNR counts it) after `iterations` steps.
  auto error_after = [&](int iterations) {
    Image deblurred = albedo;
    DeblurAlbedo(atlas, float(sigma), iterations, &deblurred);
    double error = 0.0;
    for (int y = 8; y < 56; ++y) {
      for (int x = 8; x < 56; ++x) {
        const glm::vec3 step = x + 0.5 < edge ? dark : light;
        if (std::abs(x + 0.5 - edge) > 6) {  // flat paint, the kernel's reach away from the edge
          EXPECT_NEAR(deblurred.At(x, y, 0), step.x, 1e-4f) << x;
          continue;
        }
        error += std::pow(deblurred.At(x, y, 0) - step.x, 2);
      }
    }
    return error;
  };
  const double before = error_after(0), one = error_after(1), three = error_after(3);
  EXPECT_LT(one, 0.75 * before) << one / before;  // 0.65: one step of the series
  // Each further step takes out more of the blur (0.38 of the error is left after three).
  EXPECT_LT(three, 0.8 * one) << three / one;
}

// A texel the fit got wrong, brighter than all around it, stays as bright, not brighter; its
// neighbours do not ring below the paint.
TEST(AlbedoDeblur, DoesNotAmplifyAnOutlier) {
  const TexelAtlas atlas = RasterizeAtlas(SquaresSideBySide(1), kRes);
  Image albedo(kRes, kRes, 3, 0.0f);
  for (size_t t = 0; t < atlas.Count(); ++t) {
    const uint32_t texel = atlas.texel_of_index[t];
    albedo.SetRgb(int(texel % kRes), int(texel / kRes), glm::vec3(0.3f));
  }
  albedo.SetRgb(20, 20, glm::vec3(0.6f));
  DeblurAlbedo(atlas, 1.0f, 3, &albedo);
  EXPECT_NEAR(albedo.At(20, 20, 0), 0.6f, 1e-6f);
  for (int dy = -3; dy <= 3; ++dy) {
    for (int dx = -3; dx <= 3; ++dx) {
      if (dx != 0 || dy != 0) {
        EXPECT_NEAR(albedo.At(20 + dx, 20 + dy, 1), 0.3f, 1e-6f);
      }
    }
  }
}

const glm::vec3 kRed(0.8f, 0.1f, 0.1f), kBlue(0.1f, 0.1f, 0.8f);

// Of SquaresSideBySide(2): red on the first square, blue on the second.
glm::vec3 ChartPaint(const TexelAtlas& atlas, size_t t) {
  return atlas.positions[t].z < 0.25f ? kRed : kBlue;
}

void ExpectChartPaint(const TexelAtlas& atlas, const Image& map) {
  for (size_t t = 0; t < atlas.Count(); ++t) {
    const uint32_t texel = atlas.texel_of_index[t];
    const glm::vec3 got = map.Rgb(int(texel % kRes), int(texel / kRes));
    EXPECT_NEAR(glm::distance(got, ChartPaint(atlas, t)), 0.0f, 1e-5f) << texel % kRes;
  }
}

TEST(AlbedoDeblur, KeepsToItsOwnChart) {
  const TexelAtlas atlas = RasterizeAtlas(SquaresSideBySide(2), kRes);
  Image albedo(kRes, kRes, 3, 0.0f);
  for (size_t t = 0; t < atlas.Count(); ++t) {
    const uint32_t texel = atlas.texel_of_index[t];
    albedo.SetRgb(int(texel % kRes), int(texel / kRes), ChartPaint(atlas, t));
  }
  DeblurAlbedo(atlas, 1.5f, 3, &albedo);
  ExpectChartPaint(atlas, albedo);
}

// A 2 cm square cut along x = 0 into two charts 16 texels apart in the atlas: red paint on the
// left half, blue on the right, so that the paints' edge is the seam (a map painted in UV
// space). The photos blurred the surface, not the atlas: near the seam each chart saw the
// other's paint, as a Gaussian of `sigma` texels across x = 0.
TEST(AlbedoDeblur, SharpensAPaintEdgeAlongASeam) {
  const TexelAtlas atlas = RasterizeAtlas(testing::TwoChartsAlongASeam(0.01f), kRes);
  const float spacing = TexelSpacing(atlas);
  const double sigma = 1.0;
  Image albedo(kRes, kRes, 3, 0.0f);
  for (size_t t = 0; t < atlas.Count(); ++t) {
    const uint32_t texel = atlas.texel_of_index[t];
    const float share = float(Phi(atlas.positions[t].x / (sigma * spacing)));
    albedo.SetRgb(int(texel % kRes), int(texel / kRes), kRed + share * (kBlue - kRed));
  }
  // The squared error to the paints over the texels inside triangles within 3 texels of the
  // seam, each chart's own paint.
  auto seam_error = [&](const Image& map) {
    double error = 0.0;
    for (size_t t = 0; t < atlas.Count(); ++t) {
      if (!atlas.inside[t] || std::abs(atlas.positions[t].x) > 3.0f * spacing) continue;
      const uint32_t texel = atlas.texel_of_index[t];
      const glm::vec3 paint = atlas.positions[t].x < 0 ? kRed : kBlue;
      const glm::vec3 d = map.Rgb(int(texel % kRes), int(texel / kRes)) - paint;
      error += glm::dot(d, d);
    }
    return error;
  };
  Image deblurred = albedo;
  DeblurAlbedo(atlas, float(sigma), 3, &deblurred);
  const double before = seam_error(albedo), after = seam_error(deblurred);
  ASSERT_GT(before, 0.0);
  EXPECT_LT(after, 0.5 * before) << after / before;
  // A gutter texel takes its own chart's paint, which a render's bilinear lookup along the
  // edge blends in, not the other chart's that lies beyond it on the surface.
  for (size_t t = 0; t < atlas.Count(); ++t) {
    if (atlas.inside[t]) continue;
    const uint32_t texel = atlas.texel_of_index[t];
    const bool left_chart = texel % kRes < 24;  // the gap between the charts: columns 16-31
    const glm::vec3 got = deblurred.Rgb(int(texel % kRes), int(texel / kRes));
    EXPECT_LT(glm::distance(got, left_chart ? kRed : kBlue),
              glm::distance(got, left_chart ? kBlue : kRed))
        << texel % kRes << ", " << texel / kRes;
  }
}

TEST(ReplaceSeamBand, OuterRingsTakeThePaintFromInside) {
  const TexelAtlas atlas = RasterizeAtlas(SquaresSideBySide(1), kRes);
  const glm::vec3 beyond(0.9f, 0.9f, 0.2f);
  auto paint = [](int x) { return x < 32 ? kRed : kBlue; };
  auto ring = [](int x, int y) { return std::min({x, y, kRes - 1 - x, kRes - 1 - y}); };
  Image albedo(kRes, kRes, 3, 0.0f);
  for (size_t t = 0; t < atlas.Count(); ++t) {
    const uint32_t texel = atlas.texel_of_index[t];
    const int x = int(texel % kRes), y = int(texel / kRes);
    albedo.SetRgb(x, y, ring(x, y) < 2 ? 0.5f * (paint(x) + beyond) : paint(x));
  }
  const Image before = albedo;
  ReplaceSeamBand(atlas, 0, &albedo);
  EXPECT_EQ(albedo.pixels, before.pixels);
  ReplaceSeamBand(atlas, 2, &albedo);
  for (int y = 0; y < kRes; ++y) {
    for (int x = 0; x < kRes; ++x) {
      if (std::abs(x + 0.5 - 32.0) < 4) continue;  // the paints' edge blends as it goes out
      EXPECT_NEAR(glm::distance(albedo.Rgb(x, y), paint(x)), 0.0f, 1e-5f) << x << ", " << y;
    }
  }
}

// Two charts side by side in the atlas, elsewhere on the surface: each one's edge is a seam.
TEST(ReplaceSeamBand, AChartPackedAlongsideIsAnEdge) {
  const TexelAtlas atlas = RasterizeAtlas(SquaresSideBySide(2), kRes);
  Image albedo(kRes, kRes, 3, 0.0f);
  for (size_t t = 0; t < atlas.Count(); ++t) {
    const uint32_t texel = atlas.texel_of_index[t];
    const int x = int(texel % kRes), y = int(texel / kRes);
    // The columns along the charts' shared atlas edge saw a mix of both.
    albedo.SetRgb(x, y, x == 31 || x == 32 ? 0.5f * (kRed + kBlue) : ChartPaint(atlas, t));
  }
  ReplaceSeamBand(atlas, 2, &albedo);
  ExpectChartPaint(atlas, albedo);
}

TEST(AlbedoDeblur, ZeroWidthIsANoOpAndBadInputIsRefused) {
  const TexelAtlas atlas = RasterizeAtlas(SquaresSideBySide(1), kRes);
  Image albedo(kRes, kRes, 3, 0.3f);
  albedo.SetRgb(10, 10, glm::vec3(0.9f));
  Image same = albedo;
  DeblurAlbedo(atlas, 0.0f, 3, &same);
  EXPECT_EQ(same.pixels, albedo.pixels);
  DeblurAlbedo(atlas, 1.0f, 0, &same);
  EXPECT_EQ(same.pixels, albedo.pixels);
  EXPECT_THROW(DeblurAlbedo(atlas, -1.0f, 1, &same), Error);
  EXPECT_THROW(DeblurAlbedo(atlas, 1.0f, -1, &same), Error);
  EXPECT_THROW(DeblurAlbedo(atlas, std::nanf(""), 1, &same), Error);
  Image small(kRes / 2, kRes / 2, 3, 0.3f);
  EXPECT_THROW(DeblurAlbedo(atlas, 1.0f, 1, &small), Error);
}

// A camera 1 m in front of a 2 cm square, looking at it head on with fx 500: a pixel spans
// 2 mm of it, and a texel of the 64-texel atlas 0.3125 mm.
TEST(AlbedoDeblur, PhotoPixelInTexelsFromTheSamplesCameras) {
  const TexelAtlas atlas = RasterizeAtlas(SquaresSideBySide(1), kRes);
  Camera camera;
  camera.intrinsics = {100, 100, 500, 500, 50, 50};
  camera.R = glm::dmat3(glm::dvec3(1, 0, 0), glm::dvec3(0, -1, 0), glm::dvec3(0, 0, -1));
  camera.t = -camera.R * glm::dvec3(0, 0, 1);  // its centre 1 m above the square
  CameraSet cameras;
  cameras.cameras = {camera};
  SampleStack samples;
  samples.offsets.resize(atlas.Count() + 1);
  for (size_t t = 0; t <= atlas.Count(); ++t) samples.offsets[t] = t;
  samples.obs.resize(atlas.Count());
  const double expected = (1.0 / 500.0) / TexelSpacing(atlas);
  EXPECT_NEAR(PhotoPixelInTexels(atlas, samples, cameras), expected, 0.02 * expected);
  EXPECT_EQ(PhotoPixelInTexels(atlas, SampleStack{{0}, {}}, cameras), 0.0);
}

}  // namespace
}  // namespace relume
