#include "relume/colmap_model.h"

#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <glm/gtc/matrix_transform.hpp>

#include "relume/error.h"
#include "test_paths.h"

namespace relume {
namespace {

namespace fs = std::filesystem;

void WriteFile(const fs::path& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary) << bytes;
}

// Little-endian byte builder for hand-made binary models.
struct Bytes {
  std::string data;
  template <typename T>
  Bytes& Put(T v) {
    data.append(reinterpret_cast<const char*>(&v), sizeof(T));
    return *this;
  }
  Bytes& Name(const std::string& s) {
    data.append(s);
    data.push_back('\0');
    return *this;
  }
};

glm::dmat3 Rotation(double angle, glm::dvec3 axis) {
  return glm::dmat3(glm::rotate(glm::dmat4(1.0), angle, glm::normalize(axis)));
}

void ExpectNear(const glm::dmat3& a, const glm::dmat3& b, double tol) {
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) EXPECT_NEAR(a[i][j], b[i][j], tol) << i << "," << j;
  }
}

// Writes cameras.bin / images.bin / points3D.bin; returns images.bin's bytes.
std::string WriteBinaryModel(const fs::path& dir) {
  Bytes cameras;
  cameras.Put<uint64_t>(2);
  cameras.Put<uint32_t>(7).Put<int32_t>(1).Put<uint64_t>(640).Put<uint64_t>(480);  // PINHOLE
  for (double p : {500.0, 510.0, 320.5, 240.25}) cameras.Put(p);
  cameras.Put<uint32_t>(9).Put<int32_t>(2).Put<uint64_t>(800).Put<uint64_t>(600);  // SIMPLE_RADIAL
  for (double p : {700.0, 400.0, 300.0, -0.05}) cameras.Put(p);
  WriteFile(dir / "cameras.bin", cameras.data);

  Bytes images;
  images.Put<uint64_t>(2);
  // 90 degrees about z: (w, x, y, z) = (cos 45, 0, 0, sin 45).
  images.Put<uint32_t>(3);
  for (double q : {std::sqrt(0.5), 0.0, 0.0, std::sqrt(0.5)}) images.Put(q);
  for (double t : {1.0, 2.0, 3.0}) images.Put(t);
  images.Put<uint32_t>(9).Name("b.jpg").Put<uint64_t>(2);
  images.Put(10.0).Put(20.0).Put<int64_t>(1).Put(30.0).Put(40.0).Put<int64_t>(-1);
  images.Put<uint32_t>(1);
  for (double q : {2.0, 0.0, 0.0, 0.0}) images.Put(q);  // unnormalised identity
  for (double t : {0.0, 0.0, 0.0}) images.Put(t);
  images.Put<uint32_t>(7).Name("a.jpg").Put<uint64_t>(0);
  WriteFile(dir / "images.bin", images.data);

  Bytes points;
  points.Put<uint64_t>(1).Put<uint64_t>(1).Put(0.5).Put(-0.5).Put(4.0);
  points.Put<uint8_t>(255).Put<uint8_t>(128).Put<uint8_t>(0).Put(0.7);
  points.Put<uint64_t>(2).Put<uint32_t>(3).Put<uint32_t>(0).Put<uint32_t>(1).Put<uint32_t>(5);
  WriteFile(dir / "points3D.bin", points.data);
  return images.data;
}

TEST(ColmapModel, TextRoundTrip) {
  const fs::path dir = testing::TempDir("colmap-model-text");
  ColmapModel model;
  Intrinsics shared;
  shared.width = 800;
  shared.height = 600;
  shared.fx = 700.125;
  shared.fy = 701.5;
  shared.cx = 400.5;
  shared.cy = 299.75;
  shared.k1 = -0.1;
  shared.k2 = 0.01;
  shared.p1 = 1e-4;
  shared.p2 = -2e-4;
  Intrinsics with_k3 = shared;
  with_k3.k3 = 0.003;
  const std::vector<std::pair<std::string, Intrinsics>> images = {
      {"c.jpg", shared}, {"a.jpg", with_k3}, {"b.jpg", shared}};
  for (size_t i = 0; i < images.size(); ++i) {
    Camera cam;
    cam.image_name = images[i].first;
    cam.intrinsics = images[i].second;
    cam.R = Rotation(0.3 + 1.1 * i, {1.0, 2.0 - i, 0.5});
    cam.t = {0.1 * i, -1.0, 2.5 + i};
    model.cameras.cameras.push_back(cam);
  }
  // Near 180 degrees, where a naive quaternion conversion loses precision.
  model.cameras.cameras[1].R = Rotation(3.14159, {0.0, 1.0, 0.01});
  SparsePoint p;
  p.position = {1, 2, 3};
  p.color = {10, 20, 250};
  p.error = 0.5;
  model.points = {p, p};

  WriteColmapTextModel(dir, model);
  std::ifstream cameras_txt(dir / "cameras.txt");
  int camera_lines = 0;
  for (std::string line; std::getline(cameras_txt, line);) camera_lines += line[0] != '#';
  EXPECT_EQ(camera_lines, 2);  // identical intrinsics share a camera

  const ColmapModel back = ReadColmapModel(dir);
  ASSERT_EQ(back.cameras.cameras.size(), 3u);
  for (const Camera& original : model.cameras.cameras) {
    const Camera* read = back.cameras.Find(original.image_name);
    ASSERT_NE(read, nullptr) << original.image_name;
    ExpectNear(read->R, original.R, 1e-12);
    EXPECT_NEAR(glm::length(read->t - original.t), 0, 1e-12);
    const Intrinsics& a = read->intrinsics;
    const Intrinsics& b = original.intrinsics;
    EXPECT_EQ(a.width, b.width);
    EXPECT_EQ(a.height, b.height);
    EXPECT_EQ(a.fx, b.fx);
    EXPECT_EQ(a.fy, b.fy);
    EXPECT_EQ(a.cx, b.cx);
    EXPECT_EQ(a.cy, b.cy);
    EXPECT_EQ(a.k1, b.k1);
    EXPECT_EQ(a.k2, b.k2);
    EXPECT_EQ(a.k3, b.k3);
    EXPECT_EQ(a.p1, b.p1);
    EXPECT_EQ(a.p2, b.p2);
  }
  EXPECT_EQ(back.cameras.cameras.front().image_name, "a.jpg");  // sorted by name
  ASSERT_EQ(back.points.size(), 2u);
  EXPECT_EQ(back.points[0].position, p.position);
  EXPECT_EQ(back.points[0].color, p.color);
  EXPECT_EQ(back.points[0].error, 0.5);
  EXPECT_EQ(back.points[0].track_length, 0);
}

TEST(ColmapModel, ReadsCommentsAndTracksInText) {
  const fs::path dir = testing::TempDir("colmap-model-text2");
  WriteFile(dir / "cameras.txt",
            "# comment\n\n1 SIMPLE_PINHOLE 100 80 90 50 40\n2 RADIAL 100 80 90 50 40 0.1 0.2\r\n");
  WriteFile(dir / "images.txt",
            "# two lines per image\n"
            "5 1 0 0 0 0 0 1 2 my photo.png\n"
            "1.5 2.5 -1 3 4 7\n"
            "6 1 0 0 0 1 0 0 1 x.png\n"
            "\n");
  WriteFile(dir / "points3D.txt", "7 1 2 3 4 5 6 0.25 5 0 6 1 5 2\n");
  const ColmapModel m = ReadColmapModel(dir);
  ASSERT_EQ(m.cameras.cameras.size(), 2u);
  const Camera* a = m.cameras.Find("my photo.png");
  ASSERT_NE(a, nullptr);
  EXPECT_EQ(a->intrinsics.k1, 0.1);
  EXPECT_EQ(a->intrinsics.k2, 0.2);
  EXPECT_EQ(a->t, glm::dvec3(0, 0, 1));
  const Camera* b = m.cameras.Find("x.png");
  ASSERT_NE(b, nullptr);
  EXPECT_EQ(b->intrinsics.fx, 90);
  EXPECT_EQ(b->intrinsics.fy, 90);
  EXPECT_EQ(b->intrinsics.cx, 50);
  ASSERT_EQ(m.points.size(), 1u);
  EXPECT_EQ(m.points[0].track_length, 3);
}

TEST(ColmapModel, ReadsHandWrittenBinary) {
  const fs::path dir = testing::TempDir("colmap-model-binary");
  WriteBinaryModel(dir);
  const ColmapModel m = ReadColmapModel(dir);
  ASSERT_EQ(m.cameras.cameras.size(), 2u);
  const Camera& a = m.cameras.cameras[0];
  const Camera& b = m.cameras.cameras[1];
  EXPECT_EQ(a.image_name, "a.jpg");
  EXPECT_EQ(b.image_name, "b.jpg");
  ExpectNear(a.R, glm::dmat3(1.0), 1e-15);
  EXPECT_EQ(a.intrinsics.width, 640);
  EXPECT_EQ(a.intrinsics.fx, 500);
  EXPECT_EQ(a.intrinsics.fy, 510);
  EXPECT_EQ(a.intrinsics.cx, 320.5);
  EXPECT_EQ(a.intrinsics.cy, 240.25);
  EXPECT_EQ(b.intrinsics.fx, 700);
  EXPECT_EQ(b.intrinsics.fy, 700);
  EXPECT_EQ(b.intrinsics.k1, -0.05);
  // 90 degrees about z maps x to y.
  const glm::dvec3 x_rotated = b.R * glm::dvec3(1, 0, 0);
  EXPECT_NEAR(glm::length(x_rotated - glm::dvec3(0, 1, 0)), 0, 1e-12);
  EXPECT_EQ(b.t, glm::dvec3(1, 2, 3));
  ASSERT_EQ(m.points.size(), 1u);
  EXPECT_EQ(m.points[0].position, glm::dvec3(0.5, -0.5, 4));
  EXPECT_EQ(m.points[0].color, glm::dvec3(255, 128, 0));
  EXPECT_EQ(m.points[0].error, 0.7);
  EXPECT_EQ(m.points[0].track_length, 2);
}

TEST(ColmapModel, TextIsPreferredOverBinary) {
  const fs::path dir = testing::TempDir("colmap-model-both");
  WriteBinaryModel(dir);
  WriteFile(dir / "cameras.txt", "1 PINHOLE 10 10 5 5 5 5\n");
  WriteFile(dir / "images.txt", "1 1 0 0 0 0 0 0 1 only.jpg\n\n");
  const ColmapModel m = ReadColmapModel(dir);
  ASSERT_EQ(m.cameras.cameras.size(), 1u);
  EXPECT_EQ(m.cameras.cameras[0].image_name, "only.jpg");
  EXPECT_TRUE(m.points.empty());
}

TEST(ColmapModel, EveryTruncationIsAnError) {
  const fs::path dir = testing::TempDir("colmap-model-truncated");
  const std::string images = WriteBinaryModel(dir);
  for (size_t size = 0; size < images.size(); ++size) {
    WriteFile(dir / "images.bin", images.substr(0, size));
    try {
      ReadColmapModel(dir);
      ADD_FAILURE() << "no error at size " << size;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("images.bin"), std::string::npos) << e.what();
    }
  }
  WriteFile(dir / "images.bin", images + "x");
  EXPECT_THROW(ReadColmapModel(dir), Error);  // trailing garbage
}

TEST(ColmapModel, HostileCountsAreRefused) {
  const fs::path dir = testing::TempDir("colmap-model-hostile");
  WriteBinaryModel(dir);
  WriteFile(dir / "points3D.bin", Bytes().Put<uint64_t>(uint64_t{1} << 62).data);
  try {
    ReadColmapModel(dir);
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("points3D.bin"), std::string::npos) << e.what();
  }
  // A huge points2D count inside an otherwise valid image record.
  Bytes images;
  images.Put<uint64_t>(1).Put<uint32_t>(1);
  for (double v : {1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0}) images.Put(v);
  images.Put<uint32_t>(7).Name("a.jpg").Put<uint64_t>(UINT64_MAX);
  WriteFile(dir / "images.bin", images.data);
  EXPECT_THROW(ReadColmapModel(dir), Error);
}

TEST(ColmapModel, UnsupportedCameraModelsAreRefused) {
  const fs::path dir = testing::TempDir("colmap-model-unsupported");
  WriteFile(dir / "images.txt", "1 1 0 0 0 0 0 0 1 a.jpg\n\n");
  WriteFile(dir / "cameras.txt", "1 OPENCV_FISHEYE 100 100 50 50 50 50 0 0 0 0\n");
  try {
    ReadColmapModel(dir);
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("OPENCV_FISHEYE"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("cameras.txt:1"), std::string::npos) << e.what();
  }
  WriteFile(dir / "cameras.txt", "1 FULL_OPENCV 100 100 50 50 50 50 0 0 0 0 0 0.1 0 0\n");
  EXPECT_THROW(ReadColmapModel(dir), Error);  // rational k4
  WriteFile(dir / "cameras.txt", "1 PINHOLE 100 100 50 50 50\n");
  EXPECT_THROW(ReadColmapModel(dir), Error);  // too few parameters
  WriteFile(dir / "cameras.txt", "1 NO_SUCH_MODEL 100 100 50\n");
  EXPECT_THROW(ReadColmapModel(dir), Error);
  WriteFile(dir / "cameras.txt", "2 PINHOLE 100 100 50 50 50 50\n");
  EXPECT_THROW(ReadColmapModel(dir), Error);  // image refers to camera 1

  const fs::path bin = testing::TempDir("colmap-model-unsupported_bin");
  WriteBinaryModel(bin);
  Bytes cameras;
  cameras.Put<uint64_t>(1).Put<uint32_t>(7).Put<int32_t>(5).Put<uint64_t>(64).Put<uint64_t>(48);
  for (int i = 0; i < 8; ++i) cameras.Put(1.0);
  WriteFile(bin / "cameras.bin", cameras.data);
  try {
    ReadColmapModel(bin);
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("OPENCV_FISHEYE"), std::string::npos) << e.what();
  }
}

TEST(ColmapModel, MissingModelNamesTheFolder) {
  const fs::path dir = testing::TempDir("colmap-model-empty");
  try {
    ReadColmapModel(dir);
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(dir.string()), std::string::npos) << e.what();
  }
  EXPECT_THROW(ReadColmapModel(dir / "nope"), Error);
}

}  // namespace
}  // namespace relume
