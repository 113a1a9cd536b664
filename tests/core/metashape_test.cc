#include "relume/metashape.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <string>

#include <gtest/gtest.h>

#include "relume/error.h"
#include "test_paths.h"

namespace relume {
namespace {

namespace fs = std::filesystem;

// Chunk: world = 2 * Rz(90) * chunk + (1, 2, 3). Camera a (sensor 0) sits at chunk (0, 0, -5)
// looking down +z; camera b (sensor 1, component 0 shifted by +1 in x) sits at chunk
// (1, 0, 10), turned 180 degrees about x; camera c is not aligned.
constexpr const char* kXml = R"(<?xml version="1.0" encoding="UTF-8"?>
<document version="2.0.0">
  <chunk label="Chunk &amp; test" enabled="true">
    <sensors next_id="2">
      <sensor id="0" label="lens A" type="frame">
        <resolution width="4000" height="3000"/>
        <property name="focal_length" value="24"/>
        <calibration type="frame" class="initial">
          <resolution width="4000" height="3000"/>
          <f>1</f>
        </calibration>
        <calibration type="frame" class="adjusted">
          <resolution width="4000" height="3000"/>
          <f>3000</f>
          <cx>10</cx>
          <cy>-20</cy>
          <b1>5</b1>
          <k1>0.1</k1>
          <k2>-0.01</k2>
          <k3>0.001</k3>
          <p1>0.001</p1>
          <p2>0.002</p2>
        </calibration>
      </sensor>
      <sensor id="1" label="lens B" type="frame">
        <resolution width="2000" height="1000"/>
        <calibration type="frame" class="adjusted">
          <resolution width="2000" height="1000"/>
          <f>1500</f>
        </calibration>
      </sensor>
    </sensors>
    <components next_id="1" active_id="0">
      <component id="0" label="Component 1">
        <transform>
          <translation>1 0 0</translation>
        </transform>
      </component>
    </components>
    <cameras next_id="3" next_group_id="0">
      <camera id="0" sensor_id="0" label="a">
        <transform>1 0 0 0  0 1 0 0  0 0 1 -5  0 0 0 1</transform>
      </camera>
      <!-- a comment -->
      <camera id="1" sensor_id="1" component_id="0" label="b">
        <transform>1 0 0 0 0 -1 0 0 0 0 -1 10 0 0 0 1</transform>
      </camera>
      <camera id="2" sensor_id="1" label="c"/>
    </cameras>
    <transform>
      <rotation locked="false">0 -1 0 1 0 0 0 0 1</rotation>
      <translation locked="false">1 2 3</translation>
      <scale locked="true">2</scale>
    </transform>
    <region><center>0 0 0</center></region>
  </chunk>
</document>
)";

fs::path WriteXml(const std::string& name, const std::string& text) {
  const fs::path path = testing::TempDir("metashape-" + name) / "cameras.xml";
  std::ofstream(path) << text;
  return path;
}

glm::dvec3 ChunkToWorld(glm::dvec3 chunk) {
  return 2.0 * glm::dvec3(-chunk.y, chunk.x, chunk.z) + glm::dvec3(1, 2, 3);
}

// Pinhole projection, without distortion.
glm::dvec2 Pixel(const Camera& cam, glm::dvec3 world, double* depth) {
  const glm::dvec3 c = cam.ToCamera(world);
  *depth = c.z;
  return {cam.intrinsics.fx * c.x / c.z + cam.intrinsics.cx,
          cam.intrinsics.fy * c.y / c.z + cam.intrinsics.cy};
}

const Camera* Find(const CameraSet& set, const std::string& name) {
  for (const auto& c : set.cameras) {
    if (c.image_name == name) return &c;
  }
  return nullptr;
}

TEST(Metashape, ReadsCalibrationAndPoses) {
  const CameraSet set = ReadMetashapeXml(WriteXml("basic", kXml));
  ASSERT_EQ(set.cameras.size(), 2u);  // c is not aligned
  EXPECT_EQ(Find(set, "c"), nullptr);

  const Camera* a = Find(set, "a");
  ASSERT_NE(a, nullptr);
  const Intrinsics& ia = a->intrinsics;
  EXPECT_EQ(ia.width, 4000);
  EXPECT_EQ(ia.height, 3000);
  EXPECT_EQ(ia.fx, 3005);  // f + b1: the adjusted calibration, not the initial one
  EXPECT_EQ(ia.fy, 3000);
  EXPECT_EQ(ia.cx, 2010);  // offsets from the image centre
  EXPECT_EQ(ia.cy, 1480);
  EXPECT_EQ(ia.k1, 0.1);
  EXPECT_EQ(ia.k2, -0.01);
  EXPECT_EQ(ia.k3, 0.001);
  EXPECT_EQ(ia.p1, 0.002);  // OpenCV p1 = Metashape p2
  EXPECT_EQ(ia.p2, 0.001);

  // A chunk point 5 units in front of a, off-axis.
  double depth = 0;
  glm::dvec2 px = Pixel(*a, ChunkToWorld({0.5, 0.25, 0}), &depth);
  EXPECT_NEAR(depth, 10, 1e-12);  // world units: the chunk scale doubles distances
  EXPECT_NEAR(px.x, 3005 * 0.1 + 2010, 1e-9);
  EXPECT_NEAR(px.y, 3000 * 0.05 + 1480, 1e-9);
  EXPECT_NEAR(glm::length(a->Center() - ChunkToWorld({0, 0, -5})), 0, 1e-12);

  const Camera* b = Find(set, "b");
  ASSERT_NE(b, nullptr);
  EXPECT_EQ(b->intrinsics.width, 2000);
  EXPECT_EQ(b->intrinsics.cx, 1000);
  EXPECT_EQ(b->intrinsics.cy, 500);
  EXPECT_EQ(b->intrinsics.p1, 0);
  EXPECT_NEAR(glm::length(b->Center() - ChunkToWorld({1, 0, 10})), 0, 1e-12);
  // Camera b: chunk (0.5, 0.25, 0) is at camera (-0.5, -0.25, 10) in chunk units.
  px = Pixel(*b, ChunkToWorld({0.5, 0.25, 0}), &depth);
  EXPECT_NEAR(depth, 20, 1e-12);
  EXPECT_NEAR(px.x, 1500 * -0.05 + 1000, 1e-9);
  EXPECT_NEAR(px.y, 1500 * -0.025 + 500, 1e-9);
  // Rotations stay orthonormal despite the scale.
  EXPECT_NEAR(glm::determinant(b->R), 1, 1e-12);
}

TEST(Metashape, MalformedXmlNamesFileAndLine) {
  std::string broken = kXml;
  broken.replace(broken.find("</sensors>"), 10, "</sensor>");
  const fs::path path = WriteXml("broken", broken);
  try {
    ReadMetashapeXml(path);
    FAIL() << "expected an error";
  } catch (const Error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(path.string() + ":"), std::string::npos) << what;
    EXPECT_NE(what.find("sensor"), std::string::npos) << what;
  }
  const std::string truncated(kXml, std::string(kXml).find("<cameras"));
  EXPECT_THROW(ReadMetashapeXml(WriteXml("truncated", truncated)), Error);
  EXPECT_THROW(ReadMetashapeXml(WriteXml("empty", "")), Error);
  std::string deep;
  for (int i = 0; i < 100000; ++i) deep += "<a>";
  EXPECT_THROW(ReadMetashapeXml(WriteXml("deep", deep)), Error);  // no stack overflow
}

TEST(Metashape, BadTransformsAreRefused) {
  std::string bad = kXml;
  bad.replace(bad.find("1 0 0 0  0 1 0 0"), 16, "1 0 0 0  0 1 0 x");
  EXPECT_THROW(ReadMetashapeXml(WriteXml("nan", bad)), Error);
  bad = kXml;
  bad.replace(bad.find("0 -1 0 1 0 0 0 0 1"), 18, "0 -1 0 1 0 0 0 0 2");
  EXPECT_THROW(ReadMetashapeXml(WriteXml("notrot", bad)), Error);
  bad = kXml;
  bad.replace(bad.find("1 0 0 0  0 1 0 0"), 16, "1 0 0 0  0 1 0");
  EXPECT_THROW(ReadMetashapeXml(WriteXml("short", bad)), Error);
  // No aligned camera at all.
  bad = kXml;
  for (size_t p; (p = bad.find("<transform>1 ")) != std::string::npos;) {
    bad.replace(p, 1, "<!--");
    bad.replace(bad.find("</transform>", p), 12, "-->");
  }
  EXPECT_THROW(ReadMetashapeXml(WriteXml("none", bad)), Error);
}

// The real shoot's alignment, when the datasets sit beside the checkout (not required).
TEST(Metashape, RodinFileIfPresent) {
  const fs::path rodin = testing::SharedDataset("rodin");
  if (rodin.empty()) GTEST_SKIP() << "shared dataset rodin not present";
  const fs::path path = rodin / "cameras_metashape.xml";
  const CameraSet set = ReadMetashapeXml(path);
  EXPECT_GT(set.cameras.size(), 350u);
  std::set<double> focals;
  for (const auto& c : set.cameras) {
    focals.insert(c.intrinsics.fx);
    EXPECT_EQ(c.intrinsics.width, 8688);
    EXPECT_NEAR(glm::determinant(c.R), 1, 1e-9);
  }
  EXPECT_EQ(focals.size(), 2u);  // two lenses
  const Camera* first = Find(set, "231016_miaEURO_9506");
  ASSERT_NE(first, nullptr);
  EXPECT_NEAR(first->intrinsics.cx, 4344 + 5.3306286909712801, 1e-9);
  EXPECT_NEAR(first->intrinsics.p1, 0.00046072908756858129, 1e-15);
}

}  // namespace
}  // namespace relume
