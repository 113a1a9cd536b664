// Environment maps: the datasets' mapping (checked against Cycles' own background pixels),
// pyramid, irradiance, importance sampling, and refusal of broken files.
#include "relume/envmap.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <tbb/parallel_for.h>
#include <nlohmann/json.hpp>

#include "relume/brdf.h"
#include "relume/error.h"
#include "relume/image.h"
#include "relume/metrics.h"
#include "relume/pixel_filter.h"
#include "relume/render.h"
#include "test_paths.h"

namespace relume {
namespace {

namespace fs = std::filesystem;

// A smooth, strongly non-uniform test map with a bright spot, so sampling has work to do.
Image TestMap(int w, int h) {
  Image img(w, h, 3);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const glm::vec3 d = EnvironmentMap::UvToDirection({(x + 0.5f) / w, (y + 0.5f) / h});
      const float spot =
          std::pow(std::max(0.0f, glm::dot(d, glm::normalize(glm::vec3(1, 1, 1)))), 40.0f);
      img.SetRgb(x, y,
                 glm::vec3(0.2f + 0.1f * d.z, 0.3f, 0.1f + 0.2f * (d.x > 0)) +
                     50.0f * spot * glm::vec3(1.0f, 0.9f, 0.7f));
    }
  }
  return img;
}

TEST(EnvironmentMap, MappingMatchesTheDatasetsConvention) {
  // u = 0.5 - atan2(y, x) / 2pi, v = 0.5 - asin(z) / pi.
  const auto uv = [](glm::vec3 d) { return EnvironmentMap::DirectionToUv(d); };
  EXPECT_NEAR(uv({1, 0, 0}).x, 0.5f, 1e-6f);
  EXPECT_NEAR(uv({1, 0, 0}).y, 0.5f, 1e-6f);
  EXPECT_NEAR(uv({0, 1, 0}).x, 0.25f, 1e-6f);
  EXPECT_NEAR(uv({0, -1, 0}).x, 0.75f, 1e-6f);
  EXPECT_NEAR(uv({-1, 1e-7f, 0}).x, 0.0f, 1e-6f);
  EXPECT_NEAR(uv({0, 0, 1}).y, 0.0f, 1e-6f);
  EXPECT_NEAR(uv({0, 0, -1}).y, 1.0f, 1e-6f);
  // -x exactly: atan2 = pi, so u = 0 (never 1).
  EXPECT_GE(uv({-1, 0, 0}).x, 0.0f);
  EXPECT_LT(uv({-1, 0, 0}).x, 1.0f);
  EXPECT_LT(uv({-1, -1e-9f, 0}).x, 1.0f);
}

TEST(EnvironmentMap, MappingRoundTrips) {
  std::mt19937 rng(5);
  std::normal_distribution<float> g;
  for (int i = 0; i < 10000; ++i) {
    const glm::vec3 d = glm::normalize(glm::vec3(g(rng), g(rng), g(rng)));
    const glm::vec2 uv = EnvironmentMap::DirectionToUv(d);
    ASSERT_GE(uv.x, 0.0f);
    ASSERT_LT(uv.x, 1.0f);
    const glm::vec3 back = EnvironmentMap::UvToDirection(uv);
    ASSERT_NEAR(glm::length(back - d), 0.0f, 1e-5f);
  }
  // Unnormalised directions map like their normalisation.
  const glm::vec2 a = EnvironmentMap::DirectionToUv({3, -2, 5});
  const glm::vec2 b = EnvironmentMap::DirectionToUv(glm::normalize(glm::vec3(3, -2, 5)));
  EXPECT_NEAR(a.x, b.x, 1e-6f);
  EXPECT_NEAR(a.y, b.y, 1e-6f);
}

TEST(EnvironmentMap, PyramidPreservesTheMeanAndClampsLevels) {
  for (glm::ivec2 size : {glm::ivec2(64, 32), glm::ivec2(7, 5), glm::ivec2(30, 11)}) {
    const EnvironmentMap env(TestMap(size.x, size.y));
    // Per-level mean radiance (area-weighted box filter keeps it for odd sizes too).
    double mean0 = 0.0;
    const Image base = TestMap(size.x, size.y);
    for (float v : base.pixels) mean0 += v;
    mean0 /= base.pixels.size();
    EXPECT_GE(env.LevelCount(), 2);
    const glm::vec3 top = env.Lookup({0, 0, 1}, float(env.LevelCount() - 1));
    EXPECT_EQ(env.Lookup({0, 0, 1}, 1000.0f), top);
    EXPECT_EQ(env.Lookup({0.3f, 0.2f, 0.1f}, -5.0f), env.Lookup({0.3f, 0.2f, 0.1f}, 0.0f));
    if (size.x == 64) {
      EXPECT_EQ(env.LevelCount(), 6);  // 64x32 ... 2x1
    }
    // The top level is one pixel high; wrapped linear interpolation along it averages to the
    // mean of its pixels, which must be the map's mean (odd sizes included).
    double top_mean = 0.0;
    constexpr int kU = 3000;
    for (int i = 0; i < kU; ++i) {
      const glm::vec3 c = env.Lookup(EnvironmentMap::UvToDirection({(i + 0.5f) / kU, 0.5f}),
                                     float(env.LevelCount() - 1));
      top_mean += (c.x + c.y + c.z) / 3.0;
    }
    EXPECT_NEAR(top_mean / kU, mean0, 1e-4 * mean0) << size.x << "x" << size.y;
    // Fractional levels blend the neighbours linearly.
    const glm::vec3 d = glm::normalize(glm::vec3(0.2f, -0.7f, 0.3f));
    const glm::vec3 mid = env.Lookup(d, 0.25f);
    const glm::vec3 expect = glm::mix(env.Lookup(d, 0.0f), env.Lookup(d, 1.0f), 0.25f);
    EXPECT_NEAR(glm::length(mid - expect), 0.0f, 1e-5f);
  }
}

TEST(EnvironmentMap, LookupIsBilinearWithHorizontalWrap) {
  Image img(8, 4, 3, 0.0f);
  img.SetRgb(0, 1, glm::vec3(1.0f));
  img.SetRgb(7, 1, glm::vec3(3.0f));
  const EnvironmentMap env(img);
  // The seam u = 0 lies halfway between column 7 and column 0 (centres at 7.5/8, 0.5/8).
  const glm::vec3 seam = env.Lookup(EnvironmentMap::UvToDirection({0.0f, 1.5f / 4}), 0.0f);
  EXPECT_NEAR(seam.x, 2.0f, 1e-4f);
  const glm::vec3 centre = env.Lookup(EnvironmentMap::UvToDirection({0.5f / 8, 1.5f / 4}));
  EXPECT_NEAR(centre.x, 1.0f, 1e-4f);
}

TEST(EnvironmentMap, IrradianceOfAConstantMapIsPiL) {
  const EnvironmentMap env(Image(256, 128, 3, 2.0f));
  std::mt19937 rng(9);
  std::normal_distribution<float> g;
  for (int i = 0; i < 200; ++i) {
    const glm::vec3 n = glm::normalize(glm::vec3(g(rng), g(rng), g(rng)));
    const glm::vec3 e = env.Irradiance(n);
    for (int c = 0; c < 3; ++c) ASSERT_NEAR(e[c], kPi * 2.0, 0.005 * kPi * 2.0);
  }
}

TEST(EnvironmentMap, IrradianceMatchesBruteForce) {
  // Upper hemisphere lit (L = 1 above the horizon): E(n) = pi (1 + n_z) / 2.
  Image img(256, 128, 3, 0.0f);
  for (int y = 0; y < 64; ++y) {
    for (int x = 0; x < 256; ++x) img.SetRgb(x, y, glm::vec3(1.0f));
  }
  const EnvironmentMap env(img);
  for (float z : {-0.9f, -0.5f, 0.0f, 0.5f, 0.9f}) {
    const glm::vec3 n(std::sqrt(1 - z * z), 0.0f, z);
    EXPECT_NEAR(env.Irradiance(n).y, kPi * (1 + z) / 2, 0.02) << "n_z " << z;
  }
}

TEST(EnvironmentMap, SampleAndPdfAreConsistent) {
  const Image img = TestMap(128, 64);
  const EnvironmentMap env(img);
  // Pdf integrates to 1 over the sphere (uniform in z and phi quadrature).
  double integral = 0.0;
  constexpr int kZ = 1000, kPhi = 2000;
  for (int i = 0; i < kZ; ++i) {
    const double z = -1.0 + 2.0 * (i + 0.5) / kZ;
    const double s = std::sqrt(1.0 - z * z);
    for (int j = 0; j < kPhi; ++j) {
      const double phi = 2.0 * kPi * (j + 0.5) / kPhi;
      integral += env.Pdf(glm::vec3(s * std::cos(phi), s * std::sin(phi), z));
    }
  }
  EXPECT_NEAR(integral * 4.0 * kPi / (double(kZ) * kPhi), 1.0, 0.01);

  // Sample's pdf equals Pdf(direction); E[f / pdf] is the map's integral (f piecewise
  // constant per pixel, whose exact integral is a sum over rows' solid angles).
  const auto pixel_value = [&](const glm::vec3& d) {
    const glm::vec2 uv = EnvironmentMap::DirectionToUv(d);
    const int x = std::min(int(uv.x * img.width), img.width - 1);
    const int y = std::min(int(uv.y * img.height), img.height - 1);
    return Luminance(img.Rgb(x, y));
  };
  double exact = 0.0;
  for (int y = 0; y < img.height; ++y) {
    const double band = std::cos(kPi * y / img.height) - std::cos(kPi * (y + 1) / img.height);
    for (int x = 0; x < img.width; ++x) {
      exact += Luminance(img.Rgb(x, y)) * band * 2.0 * kPi / img.width;
    }
  }
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> uni(0.0f, 1.0f);
  constexpr int kSamples = 200000;
  double estimate = 0.0;
  int mismatches = 0;
  for (int i = 0; i < kSamples; ++i) {
    float pdf = 0.0f;
    const glm::vec3 d = env.Sample(uni(rng), uni(rng), &pdf);
    ASSERT_NEAR(glm::length(d), 1.0f, 1e-4f);
    ASSERT_GT(pdf, 0.0f);
    // Samples on a cell edge may land in the neighbour cell in Pdf(); allow a few.
    if (std::abs(env.Pdf(d) - pdf) > 1e-3f * pdf) ++mismatches;
    estimate += pixel_value(d) / pdf;
  }
  EXPECT_LT(mismatches, kSamples / 1000);
  estimate /= kSamples;
  EXPECT_NEAR(estimate, exact, 0.01 * exact);
}

class EnvironmentMapFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = testing::TempDir(std::string("envmap-") +
                            ::testing::UnitTest::GetInstance()->current_test_info()->name());
  }
  void TearDown() override { fs::remove_all(dir_); }

  // Writes a map and expects Load() to refuse it with a message naming the file and `what`.
  void ExpectRefused(const std::string& name, const Image& img, const std::string& what) {
    const fs::path path = dir_ / name;
    WriteImage(path, img, /*full_float=*/true);
    try {
      EnvironmentMap::Load(path);
      ADD_FAILURE() << name << " was accepted";
    } catch (const Error& e) {
      const std::string message = e.what();
      EXPECT_NE(message.find(path.string()), std::string::npos) << message;
      EXPECT_NE(message.find(what), std::string::npos) << message;
    }
  }

  fs::path dir_;
};

TEST_F(EnvironmentMapFiles, RefusesBrokenMaps) {
  Image img(16, 8, 3, 1.0f);
  img.At(3, 2, 1) = std::nanf("");
  ExpectRefused("nan.exr", img, "pixel (3,2) channel 1 is NaN");
  img.At(3, 2, 1) = INFINITY;
  ExpectRefused("inf.exr", img, "infinite");
  img.At(3, 2, 1) = -0.5f;
  ExpectRefused("negative.exr", img, "negative");
  ExpectRefused("huge.exr", Image(16400, 2, 3, 1.0f), "16400x2");
  ExpectRefused("tiny.exr", Image(1, 1, 3, 1.0f), "1x1");
  try {
    EnvironmentMap::Load(dir_ / "missing.exr");
    ADD_FAILURE() << "a missing file was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("missing.exr"), std::string::npos) << e.what();
  }
}

TEST_F(EnvironmentMapFiles, LoadsRgbaWithStrength) {
  Image img(16, 8, 4, 0.5f);
  for (int y = 0; y < 8; ++y) {
    for (int x = 0; x < 16; ++x) img.At(x, y, 3) = 0.0f;  // alpha is ignored
  }
  const fs::path path = dir_ / "rgba.exr";
  WriteImage(path, img, true);
  const EnvironmentMap env = EnvironmentMap::Load(path, 2.0f);
  EXPECT_EQ(env.Width(), 16);
  EXPECT_EQ(env.Height(), 8);
  EXPECT_NEAR(env.Lookup({0.1f, 0.5f, 0.2f}).y, 1.0f, 1e-5f);
  // A 3:1 map loads too (with a warning).
  WriteImage(dir_ / "wide.exr", Image(24, 8, 3, 1.0f), true);
  EXPECT_EQ(EnvironmentMap::Load(dir_ / "wide.exr").Width(), 24);
}

// The eval views' backgrounds are the environment seen along camera rays (datasets README:
// "the map is visible behind the object, so a convention can be checked pixel by pixel").
fs::path FindEvalDir() {
  std::vector<fs::path> candidates = {testing::SampleShoot() / "truth" / "eval"};
  const fs::path shared = testing::SharedDataset("suzanne_dielectric");
  if (!shared.empty()) candidates.push_back(shared / "truth" / "eval");
  for (const fs::path& dir : candidates) {
    if (fs::exists(dir / "cameras.json") && fs::exists(dir / "view0_flash.exr") &&
        fs::exists(dir / "view0_studio.exr") && fs::exists(dir / "studio.exr")) {
      return dir;
    }
  }
  return {};
}

TEST(EnvironmentMap, ReproducesTheTruthRenderBackground) {
  const fs::path dir = FindEvalDir();
  if (dir.empty()) GTEST_SKIP() << "no eval view with an environment render";
  std::ifstream file(dir / "cameras.json");
  const nlohmann::json cams = nlohmann::json::parse(file);
  const auto& k = cams["K"];
  const double fx = k[0][0], cx = k[0][2], fy = k[1][1], cy = k[1][2];
  const auto& view = cams["views"][0];
  ASSERT_EQ(view["name"], "view0");
  glm::dmat3 rt;  // camera -> world = R^T; glm is column-major, so column i = row i of R
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) rt[r][c] = view["R"][r][c].get<double>();
  }

  const Image flash = ReadImage(dir / "view0_flash.exr");
  ASSERT_EQ(flash.width, int(cams["width"]));
  ASSERT_EQ(flash.channels, 4);

  // Background: flash alpha exactly 0 and no object pixel within 2 px.
  const int w = flash.width, h = flash.height;
  std::vector<uint8_t> mask(size_t(w) * h, 0);
  size_t object_pixels = 0;
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      bool clear = true;
      for (int dy = -2; dy <= 2 && clear; ++dy) {
        for (int dx = -2; dx <= 2 && clear; ++dx) {
          const int xx = std::clamp(x + dx, 0, w - 1), yy = std::clamp(y + dy, 0, h - 1);
          clear = flash.At(xx, yy, 3) == 0.0f;
        }
      }
      mask[size_t(y) * w + x] = clear;
      object_pixels += flash.At(x, y, 3) > 0.0f;
    }
  }
  ASSERT_GT(object_pixels, 1000u);

  // Render the background: 6x6 subpixel rays drawn from the renderer's pixel filter.
  constexpr int kSub = 6;
  const PixelFilter filter(RenderOptions().pixel_filter_radius);
  double offsets[kSub];
  for (int i = 0; i < kSub; ++i) offsets[i] = filter.Offset((i + 0.5f) / kSub);
  for (const char* light : {"studio", "courtyard", "interior"}) {
    const fs::path map = dir / (std::string(light) + ".exr");
    const fs::path render = dir / ("view0_" + std::string(light) + ".exr");
    if (!fs::exists(map) || !fs::exists(render)) continue;
    const EnvironmentMap env = EnvironmentMap::Load(map);
    const Image truth = ReadImage(render);
    Image rendered(w, h, 3);
    tbb::parallel_for(0, h, [&](int y) {
      for (int x = 0; x < w; ++x) {
        glm::dvec3 sum(0.0);
        for (int j = 0; j < kSub; ++j) {
          for (int i = 0; i < kSub; ++i) {
            const double px = x + 0.5 + offsets[i], py = y + 0.5 + offsets[j];
            const glm::dvec3 cam((px - cx) / fx, (py - cy) / fy, 1.0);
            sum += glm::dvec3(env.Lookup(glm::vec3(rt * cam)));
          }
        }
        rendered.SetRgb(x, y, glm::vec3(sum / double(kSub * kSub)));
      }
    });
    const ImageMetrics m = CompareImages(rendered, truth, mask);
    // SSIM's windows near the mask also see the object, which the lookup does not render.
    std::printf(
        "background of view0_%s: %zu pixels, PSNR-L (sRGB clipped) %.2f dB, "
        "PSNR-H (linear, peak = truth max) %.2f dB, SSIM %.4f\n",
        light, m.pixels, m.psnr_l, m.psnr_h, m.ssim);
    RecordProperty(std::string("psnr_l_") + light, std::to_string(m.psnr_l));
    RecordProperty(std::string("psnr_h_") + light, std::to_string(m.psnr_h));
    EXPECT_GT(m.pixels, size_t(w) * h / 4);
    EXPECT_GE(m.psnr_l, 40.0) << light;
  }
}

}  // namespace
}  // namespace relume
