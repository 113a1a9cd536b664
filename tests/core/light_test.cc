// Light files: both layouts, rigs of several lights with scales, and names that stay files.
#include "relume/light.h"

#include <gtest/gtest.h>

#include <cmath>

#include "relume/brdf.h"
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

TEST(AreaLight, DiskPointsAreUniformAndHitsMeasureTheRadius) {
  Light disk;
  disk.type = LightType::kArea;
  disk.shape = AreaShape::kDisk;
  disk.center = {0, 0, 1};
  disk.normal = {0, 0, -1};
  disk.u_axis = {1, 0, 0};
  disk.size = {0.4, 0.4};
  EXPECT_NEAR(disk.Area(), kPi * 0.04, 1e-12);
  // A stratified grid through the concentric map: inside the radius, centred, and the share
  // within half the radius is the area's share, 1/4.
  const int n = 64;
  glm::dvec3 mean(0.0);
  int inner = 0;
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) {
      const glm::vec3 p = disk.AreaPoint({(i + 0.5f) / n, (j + 0.5f) / n});
      const float r = glm::length(glm::vec2(p.x, p.y));
      EXPECT_LE(r, 0.2f + 1e-6f);
      EXPECT_NEAR(p.z, 1.0f, 1e-6f);
      inner += r < 0.1f;
      mean += glm::dvec3(p);
    }
  }
  mean /= double(n * n);
  EXPECT_NEAR(mean.x, 0, 1e-4);
  EXPECT_NEAR(mean.y, 0, 1e-4);
  EXPECT_NEAR(double(inner) / (n * n), 0.25, 0.01);
  float t, edge;
  ASSERT_TRUE(disk.HitArea({0.1f, 0.1f, 0}, {0, 0, 1}, &t, &edge));
  EXPECT_NEAR(t, 1.0f, 1e-6f);
  EXPECT_NEAR(edge, std::sqrt(0.02f) / 0.2f, 1e-5f);
  EXPECT_FALSE(disk.HitArea({0, 0, 2}, {0, 0, -1}, &t, &edge));  // from behind: one-sided
}

TEST(LightSetup, DiskFromJson) {
  const std::filesystem::path file = testing::TempDir("light_disk") / "lights.json";
  WriteJsonFileAtomic(file, {{"lights",
                              {{{"name", "dish"},
                                {"type", "area"},
                                {"shape", "disk"},
                                {"center", {0, 0, 1}},
                                {"normal", {0, 0, -2}},
                                {"diameter_m", 0.5},
                                {"radiance", 3}}}}});
  const Light light = ReadLights(file).at(0);
  EXPECT_EQ(light.shape, AreaShape::kDisk);
  EXPECT_EQ(light.size, glm::dvec2(0.5, 0.5));
  EXPECT_NEAR(glm::dot(light.u_axis, light.normal), 0.0, 1e-12);
  EXPECT_NEAR(glm::length(light.u_axis), 1.0, 1e-12);
  const Json triangle = {{"name", "tri"},          {"type", "area"},
                         {"shape", "triangle"},     {"center", {0, 0, 1}},
                         {"normal", {0, 0, -1}},    {"radiance", 1}};
  EXPECT_NE(ErrorOf({{"lights", {triangle}}}).find("triangle"), std::string::npos);
}

}  // namespace
}  // namespace relume
