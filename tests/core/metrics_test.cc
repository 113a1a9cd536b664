// Masked PSNR-L / PSNR-H / SSIM against hand-computable cases.
#include "relume/metrics.h"

#include <cmath>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "relume/error.h"
#include "relume/image.h"

namespace relume {
namespace {

// A smooth gradient image in linear RGB, values within (0, 1).
Image Gradient(int w, int h) {
  Image img(w, h, 3);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      img.SetRgb(x, y, glm::vec3(0.1f + 0.8f * x / w, 0.2f + 0.6f * y / h, 0.5f));
    }
  }
  return img;
}

TEST(Metrics, IdenticalImagesAreCapped) {
  const Image a = Gradient(64, 48);
  const ImageMetrics m = CompareImages(a, a, std::vector<uint8_t>(64 * 48, 1));
  EXPECT_EQ(m.psnr_l, 100.0);
  EXPECT_EQ(m.psnr_h, 100.0);
  EXPECT_NEAR(m.ssim, 1.0, 1e-9);
  EXPECT_EQ(m.pixels, 64u * 48u);
  EXPECT_EQ(Psnr({1, 2, 3}, {1, 2, 3}, 1.0), 100.0);
}

TEST(Metrics, PsnrOfKnownNoise) {
  // A constant sRGB offset of d gives PSNR-L = -20 log10(d) exactly; random signs too.
  const int w = 80, h = 60;
  Image truth(w, h, 3), rendered(w, h, 3);
  std::mt19937 rng(2);
  std::bernoulli_distribution coin;
  const float d = 0.02f;
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      for (int c = 0; c < 3; ++c) {
        const float s = 0.3f + 0.4f * x / w;  // sRGB value, away from the clip
        truth.At(x, y, c) = SrgbToLinear(s);
        rendered.At(x, y, c) = SrgbToLinear(s + (coin(rng) ? d : -d));
      }
    }
  }
  const ImageMetrics m = CompareImages(rendered, truth, std::vector<uint8_t>(w * h, 1));
  EXPECT_NEAR(m.psnr_l, -20.0 * std::log10(d), 0.1);
  EXPECT_LT(m.ssim, 1.0);

  // Gaussian noise of sigma on linear values, peak = the truth's max: 20 log10(peak / sigma).
  Image lin_truth(w, h, 3, 0.0f), lin_rendered(w, h, 3);
  std::normal_distribution<float> noise(0.0f, 0.05f);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      for (int c = 0; c < 3; ++c) lin_truth.At(x, y, c) = 2.0f * x / (w - 1);  // peak 2
    }
  }
  double se = 0.0;
  for (size_t i = 0; i < lin_truth.pixels.size(); ++i) {
    const float e = noise(rng);
    lin_rendered.pixels[i] = lin_truth.pixels[i] + e;
    se += double(e) * e;
  }
  const double mse = se / lin_truth.pixels.size();
  const ImageMetrics n = CompareImages(lin_rendered, lin_truth, std::vector<uint8_t>(w * h, 1));
  EXPECT_NEAR(n.psnr_h, 10.0 * std::log10(4.0 / mse), 1e-6);
  EXPECT_NEAR(n.psnr_h, 20.0 * std::log10(2.0 / 0.05), 0.1);

  EXPECT_NEAR(Psnr({0.0, 0.0}, {0.1, -0.1}, 1.0), 20.0, 1e-9);
  EXPECT_NEAR(Psnr({0.0, 0.0}, {0.1, -0.1}, 10.0), 40.0, 1e-9);
}

TEST(Metrics, ClipsBeforeSrgb) {
  // Values above 1 are all white in sRGB: no PSNR-L difference, but a PSNR-H one.
  Image a(16, 16, 3, 1.5f), b(16, 16, 3, 3.0f);
  const ImageMetrics m = CompareImages(a, b, std::vector<uint8_t>(256, 1));
  EXPECT_EQ(m.psnr_l, 100.0);
  EXPECT_NEAR(m.psnr_h, 20.0 * std::log10(3.0 / 1.5), 1e-6);
}

TEST(Metrics, MaskIsRespected) {
  const int w = 64, h = 48;
  const Image truth = Gradient(w, h);
  Image rendered = truth;
  std::vector<uint8_t> mask(w * h, 0);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      if (x < w / 2) {
        mask[y * w + x] = 1;  // compared and equal
      } else {
        rendered.SetRgb(x, y, glm::vec3(0.0f));  // wildly wrong but outside the mask
      }
    }
  }
  const ImageMetrics m = CompareImages(rendered, truth, mask);
  EXPECT_EQ(m.pixels, size_t(w / 2 * h));
  EXPECT_EQ(m.psnr_l, 100.0);
  EXPECT_EQ(m.psnr_h, 100.0);
  // SSIM windows straddling the edge see the wrong half; far from it they see equal images.
  EXPECT_GT(m.ssim, 0.7);
  EXPECT_LT(m.ssim, 1.0);

  // Masked-out pixels change nothing; masked-in ones do.
  std::vector<uint8_t> inner(w * h, 0);
  for (int y = 10; y < 30; ++y) {
    for (int x = 5; x < 20; ++x) inner[y * w + x] = 1;
  }
  EXPECT_NEAR(CompareImages(rendered, truth, inner).ssim, 1.0, 1e-9);
  rendered.SetRgb(7, 12, glm::vec3(0.9f));
  EXPECT_LT(CompareImages(rendered, truth, inner).psnr_l, 100.0);

  const ImageMetrics none = CompareImages(rendered, truth, std::vector<uint8_t>(w * h, 0));
  EXPECT_EQ(none.pixels, 0u);
}

TEST(Metrics, SsimOfAKnownCase) {
  // Uniform images a and b (sRGB): SSIM = (2ab + C1) / (a^2 + b^2 + C1) (no variance).
  const float a = 0.4f, b = 0.5f;
  const Image ia(32, 32, 3, SrgbToLinear(a)), ib(32, 32, 3, SrgbToLinear(b));
  const double c1 = 1e-4;
  const double expected = (2.0 * a * b + c1) / (a * a + b * b + c1);
  EXPECT_NEAR(CompareImages(ia, ib, std::vector<uint8_t>(32 * 32, 1)).ssim, expected, 1e-4);
}

TEST(Metrics, RefusesMismatches) {
  const Image a(8, 8, 3), b(8, 9, 3);
  EXPECT_THROW(CompareImages(a, b, std::vector<uint8_t>(64, 1)), Error);
  EXPECT_THROW(CompareImages(a, a, std::vector<uint8_t>(63, 1)), Error);
  EXPECT_THROW(Psnr({1.0}, {1.0, 2.0}, 1.0), Error);
}

TEST(Metrics, MaskFromAlpha) {
  Image rgba(4, 2, 4, 0.0f);
  rgba.At(1, 0, 3) = 0.5f;
  rgba.At(2, 1, 3) = 1.0f;
  rgba.At(3, 1, 3) = 0.49f;
  const std::vector<uint8_t> mask = MaskFromAlpha(rgba);
  EXPECT_EQ(mask, (std::vector<uint8_t>{0, 1, 0, 0, 0, 0, 1, 0}));
  EXPECT_EQ(MaskFromAlpha(rgba, 0.4f)[7], 1);
  EXPECT_THROW(MaskFromAlpha(Image(4, 2, 3)), Error);
}

}  // namespace
}  // namespace relume
