// Hostile or damaged files from elsewhere: bundles another institution sent (manifests that
// point outside the bundle, files that do not match their checksums or sizes, a map damaged
// behind a consistent manifest) and environment maps (NaN, Inf, negative values, an absurd
// header, a truncated file). Each is refused with a message naming the file, a clean non-zero
// exit, and nothing written.
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>

#include "relume/files.h"
#include "relume/image.h"
#include "relume/json_io.h"
#include "stages/bad_input.h"

namespace relume {
namespace {

class BadBundleTest : public BadInputTest {
 protected:
  void SetUp() override {
    BadInputTest::SetUp();
    if (IsSkipped()) return;
    bundle_ = dir_ / "bundle";
    fs::copy(BaseWorkspace() / "bundle", bundle_, fs::copy_options::recursive);
    manifest_ = ReadJsonFile(bundle_ / "manifest.json");
  }
  Json& Entry(const std::string& path) {
    for (Json& e : manifest_["files"]) {
      if (e["path"] == path) return e;
    }
    throw std::runtime_error("no manifest entry " + path);
  }
  void SaveManifest() { WriteJsonFileAtomic(bundle_ / "manifest.json", manifest_); }
  // `relume validate` and a relight both refuse the bundle, naming `names`; relight writes nothing.
  void ExpectRefused(const std::string& names) {
    const Result v = Exec("relume", {"validate", bundle_.string()}, dir_);
    ExpectFailure(v, names);
    const Result r =
        Exec("relume",
             {"relight", "--bundle", bundle_.string(), "--out", (dir_ / "out").string(), "--lights",
              (testing::SourceDir() / "data-samples" / "lights.json").string(), "--pixel-samples",
              "1", "--env-samples", "4"},
             dir_);
    ExpectFailure(r, names);
    EXPECT_FALSE(fs::exists(dir_ / "out") && !fs::is_empty(dir_ / "out")) << r.output;
  }
  fs::path bundle_;
  Json manifest_;
};

TEST_F(BadBundleTest, ManifestPathWithDotDot) {
  std::ofstream(dir_ / "outside.obj") << "v 0 0 0\n";
  Entry("mesh.obj")["path"] = "../outside.obj";
  SaveManifest();
  ExpectRefused("\"../outside.obj\" leaves the bundle");
}

TEST_F(BadBundleTest, ManifestAbsolutePath) {
  Entry("cameras.json")["path"] = (bundle_ / "cameras.json").string();
  SaveManifest();
  ExpectRefused("leaves the bundle");
}

TEST_F(BadBundleTest, ManifestEntryIsSymlink) {
  // The link's target has the right bytes: only the link itself gives it away.
  fs::rename(bundle_ / "maps" / "normal.exr", dir_ / "normal.exr");
  fs::create_symlink(dir_ / "normal.exr", bundle_ / "maps" / "normal.exr");
  ExpectRefused("\"maps/normal.exr\" is a symbolic link");
}

TEST_F(BadBundleTest, SymlinkedFolder) {
  fs::rename(bundle_ / "maps", dir_ / "maps");
  fs::create_directory_symlink(dir_ / "maps", bundle_ / "maps");
  ExpectRefused("is a symbolic link");
}

TEST_F(BadBundleTest, ChecksumMismatch) {
  const fs::path mesh = bundle_ / "mesh.obj";
  std::vector<uint8_t> bytes = ReadBinaryFile(mesh);
  bytes[bytes.size() / 2] ^= 0x01;  // same size, one bit different
  WriteFileAtomic(mesh, bytes.data(), bytes.size());
  ExpectRefused("mesh.obj: checksum does not match");
}

TEST_F(BadBundleTest, SizeMismatch) {
  std::ofstream(bundle_ / "cameras.json", std::ios::app) << "\n";
  ExpectRefused("cameras.json: size");
}

TEST_F(BadBundleTest, UnsupportedSchemaVersion) {
  manifest_["schema_version"] = 2;
  SaveManifest();
  ExpectRefused("schema version 2 is not supported");
}

// Found by bundle_manifest_fuzz: a non-string "format" escaped as a json exception (abort).
TEST_F(BadBundleTest, WrongTypedManifestFields) {
  manifest_["format"] = 1;
  SaveManifest();
  ExpectRefused("manifest.json: not a relume bundle manifest");
  manifest_["format"] = "relume-bundle";
  manifest_["schema_version"] = 4294967297;  // 2^32 + 1 wraps to 1 as an int
  SaveManifest();
  ExpectRefused("schema version 4294967297 is not supported");
}

// A truncated map whose manifest was rewritten to match passes validation; the map reader
// must still refuse it by name.
TEST_F(BadBundleTest, TruncatedMapBehindConsistentManifest) {
  const fs::path map = bundle_ / "maps" / "ggx_alpha.exr";
  fs::resize_file(map, fs::file_size(map) / 2);
  Entry("maps/ggx_alpha.exr")["bytes"] = fs::file_size(map);
  Entry("maps/ggx_alpha.exr")["sha256"] = Sha256File(map);
  SaveManifest();
  ASSERT_EQ(Exec("relume", {"validate", bundle_.string()}, dir_).status, 0);
  const Result r =
      Exec("relume",
           {"relight", "--bundle", bundle_.string(), "--out", (dir_ / "out").string(), "--lights",
            (testing::SourceDir() / "data-samples" / "lights.json").string(), "--pixel-samples",
            "1", "--env-samples", "4"},
           dir_);
  ExpectFailure(r, "ggx_alpha.exr");
  EXPECT_FALSE(fs::exists(dir_ / "out") && !fs::is_empty(dir_ / "out"));
}

class BadEnvironmentTest : public BadLightsTest {
 protected:
  // A lights.json with one environment light on `file`; relight must refuse it by name.
  void ExpectEnvironmentRefused(const std::string& file, const std::string& what) {
    WriteJsonFileAtomic(dir_ / "lights.json",
                        {{"lights", {{{"name", "sky"}, {"type", "environment"}, {"file", file}}}}});
    const Result r = Relight(dir_ / "lights.json");
    ExpectFailure(r, file);
    EXPECT_TRUE(Mentions(r, what)) << r.output;
    EXPECT_FALSE(fs::exists(dir_ / "out") && !fs::is_empty(dir_ / "out"));
  }
};

TEST_F(BadEnvironmentTest, Infinite) {
  Image env(64, 32, 3, 0.5f);
  env.At(3, 7, 0) = std::numeric_limits<float>::infinity();
  WriteImage(dir_ / "inf_env.exr", env, /*full_float=*/true);
  ExpectEnvironmentRefused("inf_env.exr", "infinite");
}

TEST_F(BadEnvironmentTest, Negative) {
  Image env(64, 32, 3, 0.5f);
  env.At(20, 9, 2) = -3.0f;
  WriteImage(dir_ / "negative_env.exr", env, /*full_float=*/true);
  ExpectEnvironmentRefused("negative_env.exr", "negative");
}

// An EXR of 8x4 pixels whose header claims 100000x50000: refused (OpenEXR finds the offset
// table too short, or relume's size limit applies) before ~60 GB are allocated.
TEST_F(BadEnvironmentTest, HeaderClaimsHugeSize) {
  WriteImage(dir_ / "huge_env.exr", Image(8, 4, 3, 0.5f), /*full_float=*/true);
  std::vector<uint8_t> bytes = ReadBinaryFile(dir_ / "huge_env.exr");
  int patched = 0;
  for (const std::string name : {"dataWindow", "displayWindow"}) {
    const std::string key = name + std::string("\0box2i\0", 7);
    const auto it = std::search(bytes.begin(), bytes.end(), key.begin(), key.end());
    ASSERT_NE(it, bytes.end()) << name;
    // After the attribute's name, type and int32 size: xMin yMin xMax yMax.
    const int32_t box[4] = {0, 0, 99999, 49999};
    std::memcpy(&*(it + key.size() + 4), box, sizeof(box));
    ++patched;
  }
  ASSERT_EQ(patched, 2);
  WriteFileAtomic(dir_ / "huge_env.exr", bytes.data(), bytes.size());
  ExpectEnvironmentRefused("huge_env.exr", "huge_env.exr");
  const Result r = Relight(dir_ / "lights.json");
  EXPECT_FALSE(Mentions(r, "out of memory")) << r.output;
}

TEST_F(BadEnvironmentTest, TruncatedExr) {
  const fs::path source = testing::SourceDir() / "data-samples" / "studio.exr";
  fs::copy_file(source, dir_ / "cut_env.exr");
  fs::resize_file(dir_ / "cut_env.exr", fs::file_size(source) * 2 / 3);
  ExpectEnvironmentRefused("cut_env.exr", "cut_env.exr");
}

}  // namespace
}  // namespace relume
