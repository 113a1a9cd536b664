// Light files: both layouts, rigs of several lights with scales, and names that stay files.
#include "relume/light.h"

#include <gtest/gtest.h>

#include "relume/error.h"
#include "relume/json_io.h"
#include "test_paths.h"

namespace relume {
namespace {

const Json kKey = {{"name", "key"}, {"type", "point"}, {"position", {0, 0, 1}}, {"intensity", 2}};
const Json kFill = {{"name", "fill"}, {"type", "point"}, {"position", {1, 0, 1}}, {"intensity", 1}};

std::string ErrorOf(const Json& json) {
  const std::filesystem::path file = testing::TempDir("light_file") / "lights.json";
  WriteJsonFileAtomic(file, json);
  try {
    ReadLightSetup(file);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(LightSetup, RigsReferToLightsWithScales) {
  const std::filesystem::path file = testing::TempDir("light_rigs") / "lights.json";
  WriteJsonFileAtomic(
      file,
      {{"lights", {kKey, kFill}},
       {"rigs",
        {{{"name", "two_point"}, {"lights", {"key", {{"light", "fill"}, {"scale", 0.25}}}}}}}});
  const LightSetup setup = ReadLightSetup(file);
  ASSERT_EQ(setup.lights.size(), 2u);
  ASSERT_EQ(setup.rigs.size(), 1u);
  const LightRig& rig = setup.rigs[0];
  EXPECT_EQ(rig.name, "two_point");
  ASSERT_EQ(rig.members.size(), 2u);
  EXPECT_EQ(rig.members[0].light, 0u);
  EXPECT_EQ(rig.members[0].scale, 1.0);
  EXPECT_EQ(rig.members[1].light, 1u);
  EXPECT_EQ(rig.members[1].scale, 0.25);
  EXPECT_EQ(ReadLights(file).size(), 2u);
}

TEST(LightSetup, BadRigsAndNamesAreRefused) {
  EXPECT_NE(ErrorOf({{"lights", {kKey}}, {"rigs", {{{"name", "r"}, {"lights", {"gone"}}}}}})
                .find("no light named \"gone\""),
            std::string::npos);
  EXPECT_NE(ErrorOf({{"lights", {kKey}}, {"rigs", {{{"name", "r"}, {"lights", Json::array()}}}}})
                .find("rig \"r\""),
            std::string::npos);
  EXPECT_NE(ErrorOf({{"lights", {kKey}},
                     {"rigs", {{{"name", "r"}, {"lights", {{{"light", "key"}, {"scale", -1}}}}}}}})
                .find("scale"),
            std::string::npos);
  EXPECT_NE(ErrorOf({{"lights", {kKey}}, {"rigs", {{{"name", "key"}, {"lights", {"key"}}}}}})
                .find("used twice"),
            std::string::npos);
  Json escape = kKey;
  escape["name"] = "../key";
  EXPECT_NE(ErrorOf({{"lights", {escape}}}).find("cannot be a file name"), std::string::npos);
}

}  // namespace
}  // namespace relume
