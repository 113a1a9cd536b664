// Cameras: distortion, projection and rays, the JSON formats, and the flash position.
#include "relume/camera.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "relume/error.h"
#include "relume/json_io.h"
#include "relume/shoot.h"
#include "test_paths.h"

namespace relume {
namespace {

namespace fs = std::filesystem;

// The suzanne shoot: the project's sample when it is there, else the shared dataset.
fs::path Suzanne() {
  if (fs::exists(testing::SampleShoot() / "truth" / "cameras.json")) return testing::SampleShoot();
  return testing::SharedDataset("suzanne_dielectric");
}

Intrinsics BrownIntrinsics() {
  Intrinsics in;
  in.width = 1086;
  in.height = 724;
  in.fx = 1500;
  in.fy = 1502;
  in.cx = 540.3;
  in.cy = 365.1;
  in.k1 = -0.12;
  in.k2 = 0.08;
  in.k3 = -0.01;
  in.p1 = 0.0012;
  in.p2 = -0.0007;
  return in;
}

glm::dmat3 RotationXYZ(double a, double b, double c) {
  const glm::dmat3 rx(1, 0, 0, 0, std::cos(a), std::sin(a), 0, -std::sin(a), std::cos(a));
  const glm::dmat3 ry(std::cos(b), 0, -std::sin(b), 0, 1, 0, std::sin(b), 0, std::cos(b));
  const glm::dmat3 rz(std::cos(c), std::sin(c), 0, -std::sin(c), std::cos(c), 0, 0, 0, 1);
  return rz * ry * rx;
}

Camera TestCamera() {
  Camera c;
  c.image_name = "IMG_0042.jpg";
  c.intrinsics = BrownIntrinsics();
  c.R = RotationXYZ(0.3, -0.5, 1.1);
  c.t = {0.02, -0.05, 0.9};
  return c;
}

TEST(Intrinsics, DistortUndistortRoundTrip) {
  const Intrinsics in = BrownIntrinsics();
  EXPECT_TRUE(in.HasDistortion());
  for (double x = -0.35; x <= 0.35; x += 0.07) {
    for (double y = -0.25; y <= 0.25; y += 0.05) {
      const glm::dvec2 u(x, y);
      const glm::dvec2 d = in.Distort(u);
      const glm::dvec2 back = in.Undistort(d);
      EXPECT_NEAR(back.x, x, 1e-9) << x << "," << y;
      EXPECT_NEAR(back.y, y, 1e-9) << x << "," << y;
    }
  }
  // The model is Brown–Conrady as OpenCV writes it: check one value by hand.
  const glm::dvec2 u(0.2, -0.1);
  const double r2 = 0.05, radial = 1 + in.k1 * r2 + in.k2 * r2 * r2 + in.k3 * r2 * r2 * r2;
  const glm::dvec2 d = in.Distort(u);
  EXPECT_NEAR(d.x, 0.2 * radial + 2 * in.p1 * 0.2 * -0.1 + in.p2 * (r2 + 2 * 0.04), 1e-12);
  EXPECT_NEAR(d.y, -0.1 * radial + in.p1 * (r2 + 2 * 0.01) + 2 * in.p2 * 0.2 * -0.1, 1e-12);
  Intrinsics none = in;
  none.k1 = none.k2 = none.k3 = none.p1 = none.p2 = 0;
  EXPECT_FALSE(none.HasDistortion());
  EXPECT_EQ(none.Distort(u), u);
}

TEST(Intrinsics, RescaledAndCheck) {
  const Intrinsics half = BrownIntrinsics().Rescaled(543, 362);
  EXPECT_EQ(half.width, 543);
  EXPECT_NEAR(half.fx, 750, 1e-9);
  EXPECT_NEAR(half.cy, 365.1 / 2, 1e-9);
  EXPECT_DOUBLE_EQ(half.k1, -0.12);  // normalised-coordinate distortion does not scale
  Intrinsics bad = BrownIntrinsics();
  bad.fx = -1;
  EXPECT_THROW(bad.Check("test"), Error);
  bad = BrownIntrinsics();
  bad.width = 0;
  EXPECT_THROW(bad.Check("test"), Error);
  bad = BrownIntrinsics();
  bad.k2 = std::nan("");
  EXPECT_THROW(bad.Check("test"), Error);
}

TEST(Camera, ProjectThenPixelRay) {
  const Camera c = TestCamera();
  const glm::dvec3 center = c.Center();
  EXPECT_NEAR(glm::length(c.ToCamera(center)), 0.0, 1e-12);
  EXPECT_NEAR(glm::length(c.Forward() - glm::transpose(c.R)[2]), 0.0, 1e-12);
  int checked = 0;
  for (double px = 20; px < 1086; px += 131) {
    for (double py = 15; py < 724; py += 97) {
      const glm::dvec3 ray = c.PixelRay({px, py});
      EXPECT_NEAR(glm::length(ray), 1.0, 1e-12);
      const glm::dvec3 world = center + 0.7 * ray;
      glm::dvec2 pixel;
      double depth = 0;
      ASSERT_TRUE(c.Project(world, &pixel, &depth)) << px << "," << py;
      EXPECT_NEAR(pixel.x, px, 1e-6);
      EXPECT_NEAR(pixel.y, py, 1e-6);
      EXPECT_GT(depth, 0);
      // And the other way: project a point, its ray passes through it.
      const glm::dvec3 p = center + glm::transpose(c.R) * glm::dvec3(0.1 * (px - 543) / 1500,
                                                                    0.1 * (py - 362) / 1500, 0.1);
      ASSERT_TRUE(c.Project(p, &pixel));
      const glm::dvec3 back = c.PixelRay(pixel);
      EXPECT_NEAR(glm::length(back - glm::normalize(p - center)), 0.0, 1e-8);
      ++checked;
    }
  }
  EXPECT_GT(checked, 50);
  // Behind the camera and outside the frame.
  glm::dvec2 pixel;
  EXPECT_FALSE(c.Project(center - c.Forward(), &pixel));
  EXPECT_FALSE(c.Project(center + c.Forward() + 10.0 * glm::transpose(c.R)[0], &pixel));
  // Principal point: the optical axis projects to (cx, cy).
  ASSERT_TRUE(c.Project(center + 2.0 * c.Forward(), &pixel));
  EXPECT_NEAR(pixel.x, 540.3, 1e-9);
  EXPECT_NEAR(pixel.y, 365.1, 1e-9);
}

TEST(Camera, FlashPositionIsInCameraFrame) {
  const Camera c = TestCamera();
  const glm::dvec3 offset(0.0, -0.06, 0.0);
  const glm::dvec3 flash = c.FlashPosition(offset);
  EXPECT_NEAR(glm::length(flash - c.Center()), 0.06, 1e-12);
  EXPECT_NEAR(glm::length(c.ToCamera(flash) - offset), 0.0, 1e-12);
}

TEST(CamerasJson, RelumeFormatRoundTrip) {
  const fs::path dir = testing::TempDir("cameras-json");
  CameraSet set;
  set.cameras = {TestCamera(), TestCamera()};
  set.cameras[1].image_name = "IMG_0043.jpg";
  set.cameras[1].intrinsics.k1 = 0;
  set.cameras[1].t = {1, 2, 3};
  WriteCamerasJson(dir / "cameras.json", set);
  const CameraSet back = ReadCamerasJson(dir / "cameras.json");
  ASSERT_EQ(back.cameras.size(), 2u);
  for (size_t i = 0; i < 2; ++i) {
    const Camera &a = back.cameras[i], &b = set.cameras[i];
    EXPECT_EQ(a.image_name, b.image_name);
    EXPECT_EQ(a.intrinsics.width, b.intrinsics.width);
    EXPECT_EQ(a.intrinsics.height, b.intrinsics.height);
    for (auto [x, y] : {std::pair{a.intrinsics.fx, b.intrinsics.fx}, {a.intrinsics.fy, b.intrinsics.fy},
                        {a.intrinsics.cx, b.intrinsics.cx}, {a.intrinsics.cy, b.intrinsics.cy},
                        {a.intrinsics.k1, b.intrinsics.k1}, {a.intrinsics.k2, b.intrinsics.k2},
                        {a.intrinsics.k3, b.intrinsics.k3}, {a.intrinsics.p1, b.intrinsics.p1},
                        {a.intrinsics.p2, b.intrinsics.p2}}) {
      EXPECT_DOUBLE_EQ(x, y);
    }
    for (int r = 0; r < 3; ++r) {
      EXPECT_DOUBLE_EQ(a.t[r], b.t[r]);
      for (int k = 0; k < 3; ++k) EXPECT_DOUBLE_EQ(a.R[r][k], b.R[r][k]);
    }
  }
  ASSERT_NE(back.Find("IMG_0043.jpg"), nullptr);
  EXPECT_EQ(back.Find("IMG_0099.jpg"), nullptr);
  // ReadCameras dispatches .json the same way.
  EXPECT_EQ(ReadCameras(dir / "cameras.json").cameras.size(), 2u);
  fs::remove_all(dir);
}

TEST(CamerasJson, RefusesNonRotation) {
  const fs::path dir = testing::TempDir("cameras-bad");
  CameraSet set;
  set.cameras = {TestCamera()};
  WriteCamerasJson(dir / "cameras.json", set);
  const Json good = ReadJsonFile(dir / "cameras.json");
  auto expect_refused = [&](const Json& json, const std::string& needle) {
    std::ofstream(dir / "bad.json") << json.dump();
    try {
      ReadCamerasJson(dir / "bad.json");
      ADD_FAILURE() << "accepted: " << needle;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("bad.json"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  Json json = good;
  json["cameras"][0]["R"][0][0] = 2.0;  // a scaled axis
  expect_refused(json, "rotation");
  json = good;
  json["cameras"][0]["R"] = {{1, 0, 0}, {0, 1, 0}, {0, 0, -1}};  // a reflection (det -1)
  expect_refused(json, "rotation");
  json = good;
  json["cameras"][0]["R"] = {{1, 0, 0}, {0, 1, 0}};
  expect_refused(json, "3x3");
  json = good;
  json["cameras"][0].erase("fx");
  expect_refused(json, "fx");
  json = good;
  json["cameras"][0]["fx"] = "wide";
  expect_refused(json, "fx");
  json = good;
  json["cameras"] = Json::array();
  expect_refused(json, "no cameras");
  fs::remove_all(dir);
}

TEST(CamerasJson, DatasetTruthAndEval) {
  const fs::path suzanne = Suzanne();
  if (suzanne.empty()) GTEST_SKIP() << "suzanne dataset not found";
  const fs::path truth_json = suzanne / "truth" / "cameras.json";
  const CameraSet truth = ReadCamerasJson(truth_json);
  const Json raw = ReadJsonFile(truth_json);
  ASSERT_EQ(truth.cameras.size(), raw["images"].size());
  ASSERT_GE(truth.cameras.size(), 4u);
  const FlashCalibration flash = ReadFlashCalibration(suzanne / "shoot" / "shoot.json");
  EXPECT_NEAR(flash.offset_camera.y, -0.06, 1e-12);
  for (size_t i = 0; i < truth.cameras.size(); ++i) {
    const Camera& c = truth.cameras[i];
    const Json& entry = raw["images"][i];
    EXPECT_EQ(c.image_name, entry["name"].get<std::string>());
    EXPECT_EQ(c.intrinsics.width, raw["width"].get<int>());
    EXPECT_DOUBLE_EQ(c.intrinsics.fx, raw["K"][0][0].get<double>());
    EXPECT_DOUBLE_EQ(c.intrinsics.cx, raw["K"][0][2].get<double>());
    EXPECT_DOUBLE_EQ(c.intrinsics.cy, raw["K"][1][2].get<double>());
    EXPECT_DOUBLE_EQ(c.R[1][0], entry["R"][0][1].get<double>());  // row-major in the file
    const glm::dvec3 expected(entry["flash_position"][0].get<double>(),
                              entry["flash_position"][1].get<double>(),
                              entry["flash_position"][2].get<double>());
    EXPECT_LT(glm::length(c.FlashPosition(flash.offset_camera) - expected), 1e-5) << c.image_name;
    // The object sits at the world origin, in view.
    glm::dvec2 pixel;
    EXPECT_TRUE(c.Project(glm::dvec3(0.0), &pixel)) << c.image_name;
  }
  const CameraSet eval = ReadCamerasJson(suzanne / "truth" / "eval" / "cameras.json");
  ASSERT_GE(eval.cameras.size(), 1u);
  EXPECT_EQ(eval.cameras[0].image_name, "view0");
  EXPECT_EQ(eval.cameras[0].intrinsics.width, 640);
  EXPECT_EQ(eval.cameras[0].intrinsics.height, 480);
  glm::dvec2 pixel;
  EXPECT_TRUE(eval.cameras[0].Project(glm::dvec3(0.0), &pixel));
  EXPECT_NEAR(pixel.x, 320, 40);
  EXPECT_NEAR(pixel.y, 240, 40);
}

}  // namespace
}  // namespace relume
