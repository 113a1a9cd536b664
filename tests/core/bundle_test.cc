// The relightable bundle: write, read back, and refuse tampered or hostile bundles.
#include "relume/bundle.h"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include <glm/gtc/matrix_transform.hpp>

#include "quad_mesh.h"
#include "relume/error.h"
#include "relume/files.h"
#include "relume/json_io.h"
#include "test_paths.h"

namespace relume {
namespace {

namespace fs = std::filesystem;

// A 0.2 m square in the z = 0 plane, two triangles, UVs covering [0.1, 0.9]^2.
Camera LookDownCamera(const std::string& name, double x) {
  Camera c;
  c.image_name = name;
  c.intrinsics.width = 64;
  c.intrinsics.height = 48;
  c.intrinsics.fx = c.intrinsics.fy = 80;
  c.intrinsics.cx = 32;
  c.intrinsics.cy = 24;
  c.intrinsics.k1 = 0.01;
  // Camera above the plane looking down -Z: x_cam = x, y_cam = -y, z_cam = -z.
  c.R = glm::dmat3(1.0);
  c.R[1][1] = -1.0;
  c.R[2][2] = -1.0;
  const glm::dvec3 center(x, 0.0, 0.5);
  c.t = -c.R * center;
  return c;
}

Image Ramp(int res, int channels, float scale) {
  Image image(res, res, channels);
  for (size_t i = 0; i < image.pixels.size(); ++i) image.pixels[i] = scale * float(i % 97) / 97.0f;
  return image;
}

Bundle MakeBundle() {
  Bundle b;
  b.mesh = testing::SquareMesh(glm::vec3(0.0f), 0.1f, {0.1f, 0.1f}, {0.9f, 0.9f});
  b.cameras.cameras = {LookDownCamera("IMG_0001.jpg", 0.0), LookDownCamera("IMG_0002.jpg", 0.1)};
  b.flash.offset_camera = {0.0, -0.06, 0.0};
  b.flash.intensity = 1.5;
  b.atlas = RasterizeAtlas(b.mesh, 16);
  const int res = b.atlas.resolution;
  b.maps.diffuse_albedo = Ramp(res, 3, 0.8f);
  b.maps.specular_f0 = Ramp(res, 3, 0.1f);
  b.maps.ggx_alpha = Ramp(res, 1, 0.5f);
  b.maps.normal = Ramp(res, 3, 1.0f);
  b.maps.fit_error = Ramp(res, 1, 0.05f);
  b.maps.confidence = Ramp(res, 1, 1.0f);
  b.ibr_samples.offsets.push_back(0);
  for (size_t t = 0; t < b.atlas.Count(); ++t) {
    for (uint32_t p = 0; p < (t % 3 == 0 ? 1u : 2u); ++p) {
      b.ibr_samples.obs.push_back({p, glm::vec3(0.1f * p, 0.01f * float(t), 0.333f)});
    }
    b.ibr_samples.offsets.push_back(b.ibr_samples.obs.size());
  }
  b.provenance = {{"stages", {{"fit", {{"parameters", {{"iterations", 40}}}}}}}};
  return b;
}

Json ReadManifest(const fs::path& dir) { return ReadJsonFile(dir / "manifest.json"); }
void WriteManifest(const fs::path& dir, const Json& json) {
  std::ofstream(dir / "manifest.json") << json.dump(1);
}

// Expects ReadBundle to throw relume::Error whose message contains `needle`, and
// ValidateBundle to report at least one problem.
void ExpectRefused(const fs::path& dir, const std::string& needle) {
  EXPECT_FALSE(ValidateBundle(dir).empty());
  try {
    ReadBundle(dir);
    ADD_FAILURE() << "ReadBundle accepted a bad bundle (expected \"" << needle << "\")";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  } catch (const std::exception& e) {
    ADD_FAILURE() << "not a relume::Error: " << e.what();
  }
}

class BundleTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = testing::TempDir("bundle") / "bundle";
    bundle_ = MakeBundle();
    WriteBundle(dir_, bundle_);
  }
  void TearDown() override { fs::remove_all(dir_.parent_path()); }
  fs::path dir_;
  Bundle bundle_;
};

TEST_F(BundleTest, RoundTrip) {
  EXPECT_TRUE(ValidateBundle(dir_).empty());
  const Bundle r = ReadBundle(dir_);
  // Mesh.
  ASSERT_EQ(r.mesh.positions.size(), bundle_.mesh.positions.size());
  ASSERT_EQ(r.mesh.faces.size(), bundle_.mesh.faces.size());
  ASSERT_EQ(r.mesh.corner_uvs.size(), bundle_.mesh.corner_uvs.size());
  for (size_t i = 0; i < r.mesh.positions.size(); ++i) {
    EXPECT_NEAR(glm::length(r.mesh.positions[i] - bundle_.mesh.positions[i]), 0.0f, 1e-6f);
  }
  for (size_t i = 0; i < r.mesh.faces.size(); ++i)
    EXPECT_EQ(r.mesh.faces[i], bundle_.mesh.faces[i]);
  for (size_t i = 0; i < r.mesh.corner_uvs.size(); ++i) {
    EXPECT_NEAR(glm::length(r.mesh.corner_uvs[i] - bundle_.mesh.corner_uvs[i]), 0.0f, 1e-6f);
  }
  // Cameras.
  ASSERT_EQ(r.cameras.cameras.size(), 2u);
  for (size_t i = 0; i < 2; ++i) {
    const Camera &a = r.cameras.cameras[i], &b = bundle_.cameras.cameras[i];
    EXPECT_EQ(a.image_name, b.image_name);
    EXPECT_EQ(a.intrinsics.width, b.intrinsics.width);
    EXPECT_EQ(a.intrinsics.height, b.intrinsics.height);
    EXPECT_DOUBLE_EQ(a.intrinsics.fx, b.intrinsics.fx);
    EXPECT_DOUBLE_EQ(a.intrinsics.cx, b.intrinsics.cx);
    EXPECT_DOUBLE_EQ(a.intrinsics.k1, b.intrinsics.k1);
    for (int c = 0; c < 3; ++c) {
      EXPECT_NEAR(a.t[c], b.t[c], 1e-12);
      for (int k = 0; k < 3; ++k) EXPECT_NEAR(a.R[c][k], b.R[c][k], 1e-12);
    }
  }
  EXPECT_DOUBLE_EQ(r.flash.intensity, 1.5);
  EXPECT_NEAR(r.flash.offset_camera.y, -0.06, 1e-12);
  // Atlas.
  ASSERT_EQ(r.atlas.resolution, bundle_.atlas.resolution);
  ASSERT_EQ(r.atlas.Count(), bundle_.atlas.Count());
  EXPECT_EQ(r.atlas.index_of_texel, bundle_.atlas.index_of_texel);
  EXPECT_EQ(r.atlas.texel_of_index, bundle_.atlas.texel_of_index);
  EXPECT_EQ(r.atlas.inside, bundle_.atlas.inside);
  for (size_t i = 0; i < r.atlas.Count(); ++i) {
    EXPECT_EQ(r.atlas.positions[i], bundle_.atlas.positions[i]);
    EXPECT_EQ(r.atlas.normals[i], bundle_.atlas.normals[i]);
  }
  // Maps are stored as full float: exact.
  auto same = [](const Image& a, const Image& b, const char* what) {
    ASSERT_EQ(a.width, b.width) << what;
    ASSERT_EQ(a.height, b.height) << what;
    ASSERT_GE(a.channels, b.channels) << what;
    for (int y = 0; y < b.height; ++y) {
      for (int x = 0; x < b.width; ++x) {
        for (int c = 0; c < b.channels; ++c) {
          ASSERT_EQ(a.At(x, y, c), b.At(x, y, c)) << what << " at " << x << "," << y << "," << c;
        }
      }
    }
  };
  same(r.maps.diffuse_albedo, bundle_.maps.diffuse_albedo, "diffuse_albedo");
  same(r.maps.specular_f0, bundle_.maps.specular_f0, "specular_f0");
  same(r.maps.ggx_alpha, bundle_.maps.ggx_alpha, "ggx_alpha");
  same(r.maps.normal, bundle_.maps.normal, "normal");
  same(r.maps.fit_error, bundle_.maps.fit_error, "fit_error");
  same(r.maps.confidence, bundle_.maps.confidence, "confidence");
  // IBR samples.
  EXPECT_EQ(r.ibr_samples.offsets, bundle_.ibr_samples.offsets);
  ASSERT_EQ(r.ibr_samples.obs.size(), bundle_.ibr_samples.obs.size());
  for (size_t i = 0; i < r.ibr_samples.obs.size(); ++i) {
    EXPECT_EQ(r.ibr_samples.obs[i].photo, bundle_.ibr_samples.obs[i].photo);
    EXPECT_EQ(r.ibr_samples.obs[i].radiance, bundle_.ibr_samples.obs[i].radiance);
  }
  EXPECT_EQ(r.provenance, bundle_.provenance);
  const Json manifest = ReadManifest(dir_);
  EXPECT_EQ(manifest["schema_version"], kBundleSchemaVersion);
  EXPECT_EQ(manifest["atlas_resolution"], 16);
}

TEST_F(BundleTest, ChangedByteFailsChecksum) {
  const fs::path map = dir_ / "maps" / "ggx_alpha.exr";
  std::vector<uint8_t> bytes = ReadBinaryFile(map);
  bytes[bytes.size() - 3] ^= 0x01;
  std::ofstream(map, std::ios::binary)
      .write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
  ExpectRefused(dir_, "checksum");
}

TEST_F(BundleTest, SizeMismatchRefused) {
  std::ofstream(dir_ / "atlas.bin", std::ios::binary | std::ios::app) << "x";
  ExpectRefused(dir_, "size");
}

TEST_F(BundleTest, HostilePathsRefused) {
  const Json good = ReadManifest(dir_);
  // A real file outside the bundle, so a reader that follows the path would find it.
  std::ofstream(dir_.parent_path() / "x") << "outside";
  for (const std::string path :
       {"../x", "/etc/passwd", "maps/../../x", "maps/./ggx_alpha.exr", "maps//ggx_alpha.exr", ""}) {
    SCOPED_TRACE(path);
    Json manifest = good;
    for (Json& entry : manifest["files"]) {
      if (entry["role"] == "ggx_alpha") entry["path"] = path;
    }
    WriteManifest(dir_, manifest);
    ExpectRefused(dir_, "invalid bundle");
    const std::vector<std::string> problems = ValidateBundle(dir_);
    bool names_path = false;
    for (const std::string& p : problems)
      names_path |= p.find("\"" + path + "\"") != std::string::npos;
    EXPECT_TRUE(names_path) << (problems.empty() ? "" : problems.front());
  }
}

TEST_F(BundleTest, SymlinkRefused) {
  const fs::path map = dir_ / "maps" / "ggx_alpha.exr";
  const fs::path outside = dir_.parent_path() / "ggx_alpha.exr";
  fs::rename(map, outside);
  fs::create_symlink(outside, map);  // same bytes, same checksum: only the link is wrong
  ExpectRefused(dir_, "symbolic link");
}

TEST_F(BundleTest, SymlinkedFolderRefused) {
  const fs::path outside = dir_.parent_path() / "maps-elsewhere";
  fs::rename(dir_ / "maps", outside);
  fs::create_directory_symlink(outside, dir_ / "maps");
  ExpectRefused(dir_, "symbolic link");
}

TEST_F(BundleTest, SchemaVersionRefused) {
  Json manifest = ReadManifest(dir_);
  manifest["schema_version"] = 2;
  WriteManifest(dir_, manifest);
  ExpectRefused(dir_, "schema version 2");
  manifest["schema_version"] = "1";
  WriteManifest(dir_, manifest);
  ExpectRefused(dir_, "schema_version");
}

TEST_F(BundleTest, MissingManifestRefused) {
  fs::remove(dir_ / "manifest.json");
  ExpectRefused(dir_, "manifest.json");
}

TEST_F(BundleTest, GarbageManifestRefused) {
  std::ofstream(dir_ / "manifest.json") << "{\"format\": \"relume-bundle\", ";
  ExpectRefused(dir_, "manifest.json");
  std::ofstream(dir_ / "manifest.json") << "[1, 2, 3]";
  ExpectRefused(dir_, "manifest");
}

TEST_F(BundleTest, MissingFileAndRoleRefused) {
  fs::remove(dir_ / "ibr_samples.bin");
  ExpectRefused(dir_, "ibr_samples.bin");
  const std::vector<std::string> problems = ValidateBundle(dir_);
  bool role = false;
  for (const std::string& p : problems) role |= p.find("ibr_samples") != std::string::npos;
  EXPECT_TRUE(role);
}

TEST_F(BundleTest, DuplicateRoleRefused) {
  Json manifest = ReadManifest(dir_);
  manifest["files"].push_back(manifest["files"][0]);
  WriteManifest(dir_, manifest);
  ExpectRefused(dir_, "exactly one");
}

TEST_F(BundleTest, MissingBundleFolder) {
  const fs::path nowhere = dir_.parent_path() / "nope";
  ASSERT_EQ(ValidateBundle(nowhere).size(), 1u);
  EXPECT_THROW(ReadBundle(nowhere), Error);
}

TEST(KeepPhotoSubset, KeepsEvenlySpreadPhotosAndRenumbersTheirSamples) {
  Bundle b = MakeBundle();
  for (int k = 3; k <= 6; ++k) {
    b.cameras.cameras.push_back(LookDownCamera(fmt::format("IMG_000{}.jpg", k), 0.1 * k));
  }
  // Every texel seen by all six photos; photo p's sample carries p in its red channel.
  b.ibr_samples.offsets = {0};
  b.ibr_samples.obs.clear();
  for (size_t t = 0; t < b.atlas.Count(); ++t) {
    for (uint32_t p = 0; p < 6; ++p) b.ibr_samples.obs.push_back({p, glm::vec3(float(p), 0, 0)});
    b.ibr_samples.offsets.push_back(b.ibr_samples.obs.size());
  }
  KeepPhotoSubset(&b, 3);  // photos 0, 2 and 4
  ASSERT_EQ(b.cameras.cameras.size(), 3u);
  EXPECT_EQ(b.cameras.cameras[1].image_name, "IMG_0003.jpg");
  EXPECT_EQ(b.cameras.cameras[2].image_name, "IMG_0005.jpg");
  ASSERT_EQ(b.ibr_samples.obs.size(), 3 * b.atlas.Count());
  for (size_t t = 0; t < b.atlas.Count(); ++t) {
    ASSERT_EQ(b.ibr_samples.CountAt(t), 3u);
    for (uint32_t k = 0; k < 3; ++k) {
      EXPECT_EQ(b.ibr_samples.Begin(t)[k].photo, k);
      EXPECT_EQ(b.ibr_samples.Begin(t)[k].radiance.x, float(2 * k));
    }
  }
  KeepPhotoSubset(&b, 10);  // more than it has: unchanged
  EXPECT_EQ(b.cameras.cameras.size(), 3u);
  EXPECT_THROW(KeepPhotoSubset(&b, 0), Error);
}

TEST(TransformBundle, EveryPhotoSeesTheSurfaceWhereItDid) {
  const Bundle before = MakeBundle();
  Bundle after = before;
  after.maps.normal = Image(before.maps.normal.width, before.maps.normal.height, 3);
  for (int y = 0; y < after.maps.normal.height; ++y) {
    for (int x = 0; x < after.maps.normal.width; ++x) after.maps.normal.SetRgb(x, y, {0, 0, 1});
  }
  Similarity s;
  s.scale = 1.25;
  s.rotation = glm::dmat3(glm::rotate(glm::dmat4(1.0), 0.3, glm::normalize(glm::dvec3(1, -1, 2))));
  s.translation = {0.1, 0.2, -0.3};
  TransformBundle(&after, s);
  ASSERT_EQ(after.atlas.Count(), before.atlas.Count());
  for (size_t c = 0; c < before.cameras.cameras.size(); ++c) {
    for (size_t t = 0; t < before.atlas.Count(); ++t) {
      glm::dvec2 p0, p1;
      double d0 = 0, d1 = 0;
      const bool seen = before.cameras.cameras[c].Project(before.atlas.positions[t], &p0, &d0);
      ASSERT_EQ(after.cameras.cameras[c].Project(after.atlas.positions[t], &p1, &d1), seen);
      if (!seen) continue;
      EXPECT_NEAR(p1.x, p0.x, 1e-3);
      EXPECT_NEAR(p1.y, p0.y, 1e-3);
      EXPECT_NEAR(d1, s.scale * d0, 1e-5);
    }
  }
  const glm::vec3 up = glm::vec3(s.rotation * glm::dvec3(0, 0, 1));
  EXPECT_LT(glm::length(after.atlas.normals[0] - up), 1e-5f);
  EXPECT_LT(glm::length(after.mesh.corner_normals[0] - up), 1e-5f);
  EXPECT_LT(glm::length(after.maps.normal.Rgb(3, 3) - up), 1e-5f);
  EXPECT_NEAR(after.flash.offset_camera.y, 1.25 * before.flash.offset_camera.y, 1e-12);
  EXPECT_EQ(after.ibr_samples.obs.size(), before.ibr_samples.obs.size());
}

}  // namespace
}  // namespace relume
