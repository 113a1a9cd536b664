#include "relume/image.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <OpenImageIO/imageio.h>
#include <tbb/parallel_for.h>

#include "relume/error.h"
#include "test_paths.h"

namespace relume {
namespace {

namespace fs = std::filesystem;

class ImageTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = relume::testing::TempDir(
        std::string("image-") + ::testing::UnitTest::GetInstance()->current_test_info()->name());
  }
  void TearDown() override { fs::remove_all(dir_); }

  // Expects ReadImage to throw relume::Error whose message names `path`.
  static void ExpectReadError(const fs::path& path) {
    try {
      ReadImage(path);
      FAIL() << "no error for " << path;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(path.filename().string()), std::string::npos)
          << e.what();
    }
  }

  fs::path dir_;
};

Image Gradient(int w, int h, int c) {
  Image image(w, h, c);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      for (int k = 0; k < c; ++k) image.At(x, y, k) = float(x + 2 * y + k) / float(w + 2 * h + c);
    }
  }
  return image;
}

TEST(SrgbTest, RoundTripAndKnownValues) {
  for (int i = 0; i <= 1000; ++i) {
    const float v = i / 1000.0f;
    EXPECT_NEAR(LinearToSrgb(SrgbToLinear(v)), v, 1e-5f);
    EXPECT_NEAR(SrgbToLinear(LinearToSrgb(v)), v, 1e-5f);
  }
  EXPECT_FLOAT_EQ(SrgbToLinear(0.0f), 0.0f);
  EXPECT_FLOAT_EQ(SrgbToLinear(1.0f), 1.0f);
  EXPECT_NEAR(SrgbToLinear(0.5f), 0.214041f, 1e-5f);
  EXPECT_NEAR(SrgbToLinear(0.04f), 0.04f / 12.92f, 1e-7f);  // linear segment
}

TEST_F(ImageTest, ExrRoundTripKeepsLinearValues) {
  Image image = Gradient(13, 7, 4);
  image.At(3, 2, 1) = 7.5f;  // HDR values survive
  for (bool full_float : {false, true}) {
    const fs::path path = dir_ / (full_float ? "float.exr" : "half.exr");
    WriteImage(path, image, full_float);
    const Image back = ReadImage(path);
    ASSERT_EQ(back.width, 13);
    ASSERT_EQ(back.height, 7);
    ASSERT_EQ(back.channels, 4);
    for (size_t i = 0; i < image.pixels.size(); ++i) {
      EXPECT_NEAR(back.pixels[i], image.pixels[i], full_float ? 0.0f : 4e-3f);
    }
    EXPECT_EQ(ReadImageSize(path), glm::ivec2(13, 7));
  }
  // No temporary files left beside the results.
  for (const auto& entry : fs::directory_iterator(dir_)) {
    EXPECT_EQ(entry.path().string().find(".tmp"), std::string::npos) << entry.path();
  }
}

TEST_F(ImageTest, PngRoundTripThroughSrgbWithLinearAlpha) {
  const Image image = Gradient(9, 5, 4);
  const fs::path path = dir_ / "rgba.png";
  WriteImage(path, image);
  // The file holds sRGB colour and linear alpha.
  OIIO::ImageSpec config;
  config.attribute("oiio:UnassociatedAlpha", 1);
  auto input = OIIO::ImageInput::open(path.string(), &config);
  ASSERT_TRUE(input);
  std::vector<uint8_t> bytes(9 * 5 * 4);
  ASSERT_TRUE(input->read_image(0, 0, 0, 4, OIIO::TypeDesc::UINT8, bytes.data()));
  EXPECT_NEAR(bytes[4 * (2 * 9 + 3) + 0] / 255.0f, LinearToSrgb(image.At(3, 2, 0)), 1.0f / 255);
  EXPECT_NEAR(bytes[4 * (2 * 9 + 3) + 3] / 255.0f, image.At(3, 2, 3), 1.0f / 255);
  const Image back = ReadImage(path);
  ASSERT_EQ(back.channels, 4);
  for (size_t i = 0; i < image.pixels.size(); ++i) {
    EXPECT_NEAR(back.pixels[i], image.pixels[i], 0.01f) << i;
  }
  // Out-of-range values clip.
  Image hot(2, 1, 3, 3.0f);
  hot.At(1, 0, 0) = -1.0f;
  WriteImage(dir_ / "hot.png", hot);
  const Image hot_back = ReadImage(dir_ / "hot.png");
  EXPECT_FLOAT_EQ(hot_back.At(0, 0, 0), 1.0f);
  EXPECT_FLOAT_EQ(hot_back.At(1, 0, 0), 0.0f);
}

TEST_F(ImageTest, JpegWriteAndGreyImages) {
  const Image image = Gradient(16, 16, 3);
  WriteImage(dir_ / "a.jpg", image);
  const Image back = ReadImage(dir_ / "a.jpg");
  ASSERT_EQ(back.channels, 3);
  EXPECT_NEAR(back.At(8, 8, 1), image.At(8, 8, 1), 0.03f);

  const Image grey = Gradient(6, 4, 1);
  WriteImage(dir_ / "grey.png", grey);
  const Image grey_back = ReadImage(dir_ / "grey.png");
  EXPECT_EQ(grey_back.channels, 1);
  const Photo photo = ReadPhoto(dir_ / "grey.png");
  ASSERT_EQ(photo.linear.channels, 3);
  EXPECT_FLOAT_EQ(photo.linear.At(2, 1, 0), grey_back.At(2, 1, 0));
  EXPECT_FLOAT_EQ(photo.linear.At(2, 1, 2), grey_back.At(2, 1, 0));
}

TEST_F(ImageTest, BadFilesFailNamingTheFile) {
  ExpectReadError(dir_ / "missing.jpg");
  { std::ofstream(dir_ / "empty.jpg"); }
  ExpectReadError(dir_ / "empty.jpg");
  { std::ofstream(dir_ / "text.jpg") << "this is not a JPEG, just some text\n"; }
  ExpectReadError(dir_ / "text.jpg");

  // A real JPEG cut in half.
  WriteImage(dir_ / "whole.jpg", Gradient(256, 256, 3));
  const auto size = fs::file_size(dir_ / "whole.jpg");
  fs::copy_file(dir_ / "whole.jpg", dir_ / "truncated.jpg");
  fs::resize_file(dir_ / "truncated.jpg", size / 2);
  ExpectReadError(dir_ / "truncated.jpg");
  EXPECT_THROW(ReadPhoto(dir_ / "truncated.jpg"), Error);
  EXPECT_THROW(ReadImageSize(dir_ / "empty.jpg"), Error);
  EXPECT_THROW(WriteImage(dir_ / "x.bmp", Gradient(2, 2, 3)), Error);
}

TEST_F(ImageTest, SaturatedMaskFromEncodedValues) {
  // 8-bit RGB written directly so the encoded values are exact.
  const int w = 4, h = 2;
  std::vector<uint8_t> bytes(w * h * 3, 100);
  bytes[(0 * w + 1) * 3 + 2] = 254;  // pixel (1,0): blue at 254 -> saturated
  bytes[(1 * w + 2) * 3 + 0] = 255;  // pixel (2,1): red at 255 -> saturated
  bytes[(1 * w + 3) * 3 + 1] = 253;  // pixel (3,1): 253 -> not saturated
  const fs::path path = dir_ / "sat.png";
  {
    auto out = OIIO::ImageOutput::create(path.string());
    ASSERT_TRUE(out);
    ASSERT_TRUE(out->open(path.string(), OIIO::ImageSpec(w, h, 3, OIIO::TypeDesc::UINT8)));
    ASSERT_TRUE(out->write_image(OIIO::TypeDesc::UINT8, bytes.data()));
    ASSERT_TRUE(out->close());
  }
  const Photo photo = ReadPhoto(path);
  ASSERT_EQ(photo.saturated.size(), size_t(w * h));
  // One bit per clipped channel: blue is bit 2, red bit 0.
  const std::vector<uint8_t> expected = {0, 4, 0, 0, 0, 0, 1, 0};
  EXPECT_EQ(photo.saturated, expected);
  EXPECT_NEAR(photo.linear.At(0, 0, 0), SrgbToLinear(100 / 255.0f), 1e-6f);
  EXPECT_FLOAT_EQ(photo.linear.At(2, 1, 0), 1.0f);
  // assume_linear skips the sRGB curve.
  EXPECT_NEAR(ReadImage(path, true).At(0, 0, 0), 100 / 255.0f, 1e-6f);
}

TEST(ImageMethodsTest, BilinearUsesPixelCentresAndClamps) {
  Image image(2, 2, 3);
  image.SetRgb(0, 0, glm::vec3(0.0f));
  image.SetRgb(1, 0, glm::vec3(1.0f));
  image.SetRgb(0, 1, glm::vec3(2.0f));
  image.SetRgb(1, 1, glm::vec3(3.0f));
  EXPECT_FLOAT_EQ(image.BilinearRgb(0.5, 0.5).x, 0.0f);   // centre of pixel (0,0)
  EXPECT_FLOAT_EQ(image.BilinearRgb(1.0, 0.5).y, 0.5f);   // between (0,0) and (1,0)
  EXPECT_FLOAT_EQ(image.BilinearRgb(1.0, 1.0).z, 1.5f);   // middle of all four
  EXPECT_FLOAT_EQ(image.BilinearRgb(-5.0, 9.0).x, 2.0f);  // clamped to (0,1)
  EXPECT_FLOAT_EQ(image.Bilinear(1.5, 1.5, 1), 3.0f);
  EXPECT_EQ(image.Rgb(1, 1), glm::vec3(3.0f));
}

// OpenImageIO 2.4 crashes when threads open JPEGs with ICC profiles together (issue #3756): the
// report's contact sheet of the Rodin's 400 photos crashed in one run of four. A race, so this
// reading of all of them in parallel catches it only now and then; it guards OpenImageInput.
TEST(ImageThreadsTest, OpensJpegsWithIccProfilesFromManyThreads) {
  const auto rodin = testing::SharedDataset("rodin");
  if (rodin.empty()) GTEST_SKIP() << "../shared/datasets/rodin is not beside the checkout";
  std::vector<std::filesystem::path> paths;
  for (const auto& entry : std::filesystem::directory_iterator(rodin / "images")) {
    paths.push_back(entry);
  }
  ASSERT_GE(paths.size(), 100u);
  ASSERT_NE(OIIO::ImageInput::open(paths[0].string())->spec().find_attribute("ICCProfile"),
            nullptr);
  std::vector<int> longest(paths.size());
  tbb::parallel_for(size_t(0), paths.size(), [&](size_t i) {
    const Image photo = ReadImage(paths[i]);
    longest[i] = std::max(photo.width, photo.height);
  });
  for (int side : longest) EXPECT_EQ(side, 1086);
}

}  // namespace
}  // namespace relume
