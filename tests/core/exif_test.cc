#include "relume/exif.h"

#include <fstream>

#include <gtest/gtest.h>

#include "relume/error.h"
#include "test_paths.h"

namespace relume {
namespace {

TEST(Exif, ReadsTheSamplePhotosLensAndFocusDistance) {
  const PhotoExif e = ReadPhotoExif(testing::SampleShoot() / "shoot" / "images" / "IMG_0001.jpg");
  EXPECT_EQ(e.width, 800);
  EXPECT_EQ(e.height, 600);
  EXPECT_EQ(e.focal_mm, 50.0);
  EXPECT_EQ(e.focal_35mm, 50.0);
  EXPECT_NEAR(e.subject_distance_m, 0.6237, 1e-4);
  EXPECT_EQ(e.iso, 100.0);
}

TEST(Exif, NotAPhotoIsAClearError) {
  const auto dir = testing::TempDir("exif");
  std::ofstream(dir / "notes.jpg") << "not a photo";
  try {
    ReadPhotoExif(dir / "notes.jpg");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("notes.jpg"), std::string::npos) << e.what();
  }
}

TEST(Exif, FlashExposureIsNormalisedToTheShootsUsualSetting) {
  PhotoExif usual;
  usual.iso = 100;
  usual.f_number = 8;
  usual.exposure_s = 1.0 / 125;
  PhotoExif brighter = usual;
  brighter.iso = 200;              // twice the gain: halve its values
  brighter.exposure_s = 1.0 / 60;  // the shutter does not change a flash exposure
  PhotoExif stopped_down = usual;
  stopped_down.f_number = 16;  // a quarter of the light: four times its values
  PhotoExif unknown;           // no EXIF: left alone
  const std::vector<double> f =
      ExposureNormalisation({usual, brighter, usual, stopped_down, unknown, usual});
  ASSERT_EQ(f.size(), 6u);
  EXPECT_DOUBLE_EQ(f[0], 1.0);
  EXPECT_DOUBLE_EQ(f[1], 0.5);
  EXPECT_DOUBLE_EQ(f[3], 4.0);
  EXPECT_DOUBLE_EQ(f[4], 1.0);
}

}  // namespace
}  // namespace relume
