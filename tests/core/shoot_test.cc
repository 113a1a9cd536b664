// shoot.json's camera block: the sensor width that turns the EXIF focal length into pixels.
#include "relume/shoot.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "relume/error.h"
#include "test_paths.h"

namespace relume {
namespace {

namespace fs = std::filesystem;

fs::path WriteShootJson(const std::string& name, const std::string& text) {
  const fs::path path = testing::TempDir("shoot-" + name) / "shoot.json";
  std::ofstream(path) << text;
  return path;
}

TEST(ShootJson, SensorWidthIsReadOrZeroWhenAbsent) {
  EXPECT_DOUBLE_EQ(ReadSensorWidthMm(testing::SampleShoot() / "shoot" / "shoot.json"), 36.0);
  EXPECT_EQ(ReadSensorWidthMm(testing::TempDir("shoot-none") / "shoot.json"), 0.0);
  EXPECT_EQ(ReadSensorWidthMm(WriteShootJson("no-camera", R"({"flash": {}})")), 0.0);
  EXPECT_EQ(ReadSensorWidthMm(WriteShootJson("no-width", R"({"camera": {"focal_mm": 50}})")), 0.0);
}

TEST(ShootJson, ABadSensorWidthIsRefusedNamingTheFile) {
  EXPECT_TRUE(PlausibleSensorWidthMm(36));
  EXPECT_TRUE(PlausibleSensorWidthMm(5.6));
  EXPECT_FALSE(PlausibleSensorWidthMm(0.036));  // metres
  EXPECT_FALSE(PlausibleSensorWidthMm(36000));  // micrometres
  for (const char* bad :
       {R"({"camera": {"sensor_width_mm": "36"}})", R"({"camera": {"sensor_width_mm": 0.036}})",
        R"({"camera": {"sensor_width_mm": -36}})"}) {
    const fs::path path = WriteShootJson("bad", bad);
    try {
      ReadSensorWidthMm(path);
      ADD_FAILURE() << "accepted " << bad;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(path.string()), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("sensor_width_mm"), std::string::npos) << e.what();
    }
  }
}

}  // namespace
}  // namespace relume
