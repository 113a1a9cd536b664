// Broken input at the command line: a non-zero exit, a message that names the file, and the
// earlier results left intact (no half-written stage, no staging folder left behind).
//
// Shares pipeline_test's base workspace (built once under a lock) and works on copies.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>

#include "relume/files.h"
#include "relume/image.h"
#include "relume/json_io.h"
#include "relume/mesh.h"
#include "stage_runner.h"
#include "test_paths.h"

namespace relume {
namespace {

namespace fs = std::filesystem;

using testing::BaseWorkspace;
using testing::Exec;
using testing::Result;
using testing::RunArgs;
using testing::Suzanne;

bool Mentions(const Result& r, const std::string& what) {
  return r.output.find(what) != std::string::npos;
}

// Fingerprint of a stage folder: its record (key, outputs' checksums and time).
std::string StageFingerprint(const fs::path& ws, const std::string& stage) {
  const fs::path record = ws / stage / "record.json";
  if (!fs::exists(record)) return "(none)";
  return Sha256File(record) + Sha256Tree(ws / stage);
}

void ExpectNoStaging(const fs::path& ws) {
  if (!fs::exists(ws)) return;
  for (const auto& entry : fs::directory_iterator(ws)) {
    const std::string name = entry.path().filename().string();
    EXPECT_EQ(name.find(".staging-"), std::string::npos) << entry.path();
    EXPECT_EQ(name.find(".old-"), std::string::npos) << entry.path();
  }
}

class BadInputTest : public ::testing::Test {
 protected:
  void SetUp() override {
    if (Suzanne().empty()) GTEST_SKIP() << "no suzanne shoot";
    dir_ = testing::TempDir(std::string("bad-") +
                            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    truth_ = Suzanne() / "truth";
  }
  void TearDown() override {
    if (!dir_.empty() && !HasFailure()) fs::remove_all(dir_);
  }
  // A copy of the shoot to break and a copy of the base workspace that is up to date with it.
  void CopyShootAndWorkspace() {
    shoot_ = dir_ / "shoot";
    fs::copy(Suzanne() / "shoot", shoot_, fs::copy_options::recursive);
    ws_ = dir_ / "ws";
    fs::copy(BaseWorkspace(), ws_, fs::copy_options::recursive);
    fs::remove(ws_ / ".lock");
    for (const char* s : {"sfm", "mesh", "separate", "fit", "bundle"}) {
      before_[s] = StageFingerprint(ws_, s);
    }
  }
  Result RelumeRun(const std::vector<std::string>& extra, const fs::path& mesh = {}) {
    return Exec("relume", RunArgs(shoot_, ws_, truth_, extra, mesh), dir_);
  }
  // Every stage from `first` on is exactly as before.
  void ExpectIntactFrom(const std::string& first) {
    bool check = false;
    for (const char* s : {"sfm", "mesh", "separate", "fit", "bundle"}) {
      check |= first == s;
      if (check) EXPECT_EQ(StageFingerprint(ws_, s), before_[s]) << s << " changed";
    }
    EXPECT_TRUE(fs::exists(ws_ / "bundle" / "manifest.json"));
    ExpectNoStaging(ws_);
  }
  void ExpectFailure(const Result& r, const std::string& names) {
    EXPECT_NE(r.status, 0) << r.output;
    EXPECT_TRUE(Mentions(r, names)) << "expected the message to name " << names << "\n" << r.output;
    EXPECT_FALSE(Mentions(r, "unexpected error")) << r.output;
  }
  fs::path dir_, truth_, shoot_, ws_;
  std::map<std::string, std::string> before_;
};

// Moving the shoot folder keeps every stage up to date (stage.cc: "Inputs enter the key by
// content only"). Every other test here relies on it to check that nothing was rewritten.
TEST_F(BadInputTest, MovedShootKeepsStagesUpToDate) {
  CopyShootAndWorkspace();
  const Result r = RelumeRun({"--to", "bake"});
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_TRUE(Mentions(r, "separate is up to date; skipping")) << r.output;
  ExpectIntactFrom("sfm");
}

TEST_F(BadInputTest, PhotoWithoutCameraIsLeftOut) {
  CopyShootAndWorkspace();
  // A photo no camera refers to: a warning, not an error.
  fs::copy_file(shoot_ / "images" / "IMG_0001.jpg", shoot_ / "images" / "IMG_9999.jpg");
  const Result r = RelumeRun({"--to", "sfm"});
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_TRUE(Mentions(r, "IMG_9999.jpg")) << r.output;
  const Json record = ReadJsonFile(ws_ / "sfm" / "record.json");
  EXPECT_EQ(record["summary"]["registered"], 64);
  EXPECT_EQ(record["summary"]["photos"], 65);
}

TEST_F(BadInputTest, UnreadableJpeg) {
  CopyShootAndWorkspace();
  std::ofstream(shoot_ / "images" / "IMG_0001.jpg") << "this is not a JPEG\n";
  const Result r = RelumeRun({"--to", "bake", "--force"});
  ExpectFailure(r, "IMG_0001.jpg");
  ExpectIntactFrom("separate");
}

TEST_F(BadInputTest, ZeroByteJpeg) {
  CopyShootAndWorkspace();
  std::ofstream(shoot_ / "images" / "IMG_0002.jpg", std::ios::trunc);
  const Result r = RelumeRun({"--to", "bake", "--force"});
  ExpectFailure(r, "IMG_0002.jpg");
  ExpectIntactFrom("separate");
}

TEST_F(BadInputTest, TruncatedJpeg) {
  CopyShootAndWorkspace();
  const fs::path photo = shoot_ / "images" / "IMG_0003.jpg";
  fs::resize_file(photo, fs::file_size(photo) / 3);
  const Result r = RelumeRun({"--to", "bake"});
  // A truncated JPEG may decode partially; it must not crash, and if it fails it names the file.
  EXPECT_LT(r.status, 128) << r.output;
  if (r.status != 0) {
    EXPECT_TRUE(Mentions(r, "IMG_0003.jpg")) << r.output;
    ExpectIntactFrom("separate");
  }
}

TEST_F(BadInputTest, MaskOfWrongSize) {
  CopyShootAndWorkspace();
  WriteImage(shoot_ / "masks" / "IMG_0005.png", Image(100, 50, 1, 1.0f));
  const Result r = RelumeRun({"--to", "bake"});
  ExpectFailure(r, "IMG_0005.png");
  EXPECT_TRUE(Mentions(r, "stage separate failed")) << r.output;
  ExpectIntactFrom("sfm");
}

TEST_F(BadInputTest, MeshWithoutUVs) {
  CopyShootAndWorkspace();
  Mesh mesh = ReadMesh(truth_ / "mesh.obj");
  mesh.corner_uvs.clear();
  const fs::path bare = dir_ / "no_uvs.obj";
  WriteMeshObj(bare, mesh);
  const Result r = RelumeRun({"--to", "bake"}, bare);
  ExpectFailure(r, "no_uvs.obj");
  EXPECT_TRUE(Mentions(r, "UV")) << r.output;
  ExpectIntactFrom("mesh");
}

TEST_F(BadInputTest, MissingMeshFile) {
  CopyShootAndWorkspace();
  const Result r = RelumeRun({"--to", "bake"}, dir_ / "nowhere.obj");
  ExpectFailure(r, "nowhere.obj");
  ExpectIntactFrom("mesh");
}

TEST_F(BadInputTest, WrongShootPath) {
  ws_ = dir_ / "ws";
  shoot_ = dir_ / "no-such-shoot";
  const Result r = RelumeRun({"--to", "bake"});
  ExpectFailure(r, "no-such-shoot");
  EXPECT_FALSE(fs::exists(ws_ / "sfm"));
}

TEST_F(BadInputTest, EmptyImagesFolder) {
  shoot_ = dir_ / "shoot";
  fs::create_directories(shoot_ / "images");
  fs::copy_file(Suzanne() / "shoot" / "shoot.json", shoot_ / "shoot.json");
  ws_ = dir_ / "ws";
  const Result r = RelumeRun({"--to", "bake"});
  ExpectFailure(r, "images");
  EXPECT_FALSE(fs::exists(ws_ / "sfm"));
}

TEST_F(BadInputTest, ShootJsonMissingOrWrongTyped) {
  CopyShootAndWorkspace();
  const Json good = ReadJsonFile(shoot_ / "shoot.json");
  fs::remove(shoot_ / "shoot.json");
  Result r = RelumeRun({"--to", "bake"});
  ExpectFailure(r, "shoot.json");
  ExpectIntactFrom("sfm");

  Json bad = good;
  bad["flash"]["intensity"] = "bright";
  WriteJsonFileAtomic(shoot_ / "shoot.json", bad);
  r = RelumeRun({"--to", "bake"});
  ExpectFailure(r, "shoot.json");
  EXPECT_TRUE(Mentions(r, "intensity")) << r.output;
  ExpectIntactFrom("sfm");

  bad = good;
  bad["flash"]["offset_m"] = {0.0, -60.0, 0.0};  // centimetres by mistake
  WriteJsonFileAtomic(shoot_ / "shoot.json", bad);
  r = RelumeRun({"--to", "bake"});
  ExpectFailure(r, "offset_m");
  ExpectIntactFrom("sfm");

  std::ofstream(shoot_ / "shoot.json") << "{\"flash\": {";
  r = RelumeRun({"--to", "bake"});
  ExpectFailure(r, "shoot.json");
  ExpectIntactFrom("sfm");
}

class BadLightsTest : public BadInputTest {
 protected:
  Result Relight(const fs::path& lights) {
    return Exec("relume", {"relight", "--bundle", (BaseWorkspace() / "bundle").string(), "--out",
                           (dir_ / "out").string(), "--lights", lights.string(), "--method",
                           "fitted", "--pixel-samples", "1", "--env-samples", "4"},
                dir_);
  }
};

TEST_F(BadLightsTest, EnvironmentWithNaN) {
  Image env(64, 32, 3, 0.5f);
  env.At(10, 5, 1) = std::numeric_limits<float>::quiet_NaN();
  WriteImage(dir_ / "nan_env.exr", env, /*full_float=*/true);
  WriteJsonFileAtomic(dir_ / "lights.json",
                      {{"lights", {{{"name", "sky"}, {"type", "environment"},
                                    {"file", "nan_env.exr"}}}}});
  const Result r = Relight(dir_ / "lights.json");
  ExpectFailure(r, "nan_env.exr");
  EXPECT_TRUE(Mentions(r, "NaN")) << r.output;
  EXPECT_FALSE(fs::exists(dir_ / "out" / "view_sky.exr"));
}

TEST_F(BadLightsTest, MissingEnvironmentFile) {
  WriteJsonFileAtomic(dir_ / "lights.json",
                      {{"sky", {{"type", "environment"}, {"file", "gone.exr"}}}});
  ExpectFailure(Relight(dir_ / "lights.json"), "gone.exr");
}

TEST_F(BadLightsTest, UnknownLightType) {
  WriteJsonFileAtomic(dir_ / "lights.json",
                      {{"lights", {{{"name", "laser"}, {"type", "laser"}}}}});
  const Result r = Relight(dir_ / "lights.json");
  ExpectFailure(r, "lights.json");
  EXPECT_TRUE(Mentions(r, "laser")) << r.output;
}

TEST_F(BadLightsTest, WrongTypedLightField) {
  WriteJsonFileAtomic(dir_ / "lights.json",
                      {{"key", {{"type", "point"}, {"position", {0, 0, 1}}, {"intensity", "lots"}}}});
  const Result r = Relight(dir_ / "lights.json");
  ExpectFailure(r, "lights.json");
  EXPECT_TRUE(Mentions(r, "intensity")) << r.output;
}

TEST_F(BadLightsTest, RelightStageFailureLeavesWorkspaceIntact) {
  CopyShootAndWorkspace();
  WriteJsonFileAtomic(dir_ / "lights.json",
                      {{"lights", {{{"name", "laser"}, {"type", "laser"}}}}});
  const Result r = RelumeRun({"--only", "relight", "--lights", (dir_ / "lights.json").string()});
  ExpectFailure(r, "laser");
  EXPECT_FALSE(fs::exists(ws_ / "relight"));
  ExpectIntactFrom("sfm");
}

}  // namespace
}  // namespace relume
