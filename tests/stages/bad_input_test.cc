// Broken input at the command line: a non-zero exit, a message that names the file, and the
// earlier results left intact (no half-written stage, no staging folder left behind).
//
// Shares pipeline_test's base workspace (built once under a lock) and works on copies.
#include <sys/mount.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>

#include "relume/files.h"
#include "relume/image.h"
#include "relume/json_io.h"
#include "relume/mesh.h"
#include "stages/bad_input.h"

namespace relume {
namespace {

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

TEST_F(BadInputTest, OnePixelPhoto) {
  CopyShootAndWorkspace();
  WriteImage(shoot_ / "images" / "IMG_0004.jpg", Image(1, 1, 3, 0.5f));
  const Result r = RelumeRun({"--to", "bake"});
  ExpectFailure(r, "IMG_0004.jpg");
  ExpectIntactFrom("sfm");
}

// A photo resized to the same aspect ratio is fine (its intrinsics are rescaled); one of
// another aspect ratio cannot be the photo its camera was made for.
TEST_F(BadInputTest, PhotosOfMixedSizes) {
  CopyShootAndWorkspace();
  const fs::path photo = shoot_ / "images" / "IMG_0006.jpg";
  const Image full = ReadImage(photo);
  Image half(full.width / 2, full.height / 2, 3);
  for (int y = 0; y < half.height; ++y) {
    for (int x = 0; x < half.width; ++x) {
      for (int c = 0; c < 3; ++c) half.At(x, y, c) = full.At(2 * x, 2 * y, c);
    }
  }
  WriteImage(photo, half);
  Result r = RelumeRun({"--to", "sfm"});
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_EQ(ReadJsonFile(ws_ / "sfm" / "record.json")["summary"]["registered"], 64);
  const std::string resized_sfm = StageFingerprint(ws_, "sfm");

  WriteImage(photo, Image(full.width, full.height / 2, 3, 0.25f));
  r = RelumeRun({"--to", "bake"});
  ExpectFailure(r, "IMG_0006.jpg");
  EXPECT_TRUE(Mentions(r, "aspect ratio")) << r.output;
  EXPECT_EQ(StageFingerprint(ws_, "sfm"), resized_sfm);
  ExpectIntactFrom("mesh");
}

// Adds an EXIF block (APP1) to a JPEG without re-encoding it: orientation 6 (rotate 90°) and
// pixel dimensions 6000x4000, both contradicting the stored 800x600 pixels.
void InjectContradictoryExif(const fs::path& jpeg) {
  std::vector<uint8_t> bytes = ReadBinaryFile(jpeg);
  ASSERT_GE(bytes.size(), 4u);
  ASSERT_EQ(bytes[0], 0xFF);
  ASSERT_EQ(bytes[1], 0xD8);
  std::string tiff = std::string("II*\0", 4);
  auto u16 = [&](uint16_t v) { tiff.append(reinterpret_cast<const char*>(&v), 2); };
  auto u32 = [&](uint32_t v) { tiff.append(reinterpret_cast<const char*>(&v), 4); };
  auto entry = [&](uint16_t tag, uint16_t type, uint32_t value) {
    u16(tag), u16(type), u32(1), u32(value);  // a SHORT value sits in the low bytes
  };
  u32(8);                                                     // IFD0 right after the header
  u16(2), entry(0x0112, 3, 6), entry(0x8769, 4, 38), u32(0);  // Orientation, Exif IFD at 38
  u16(2), entry(0xA002, 4, 6000), entry(0xA003, 4, 4000), u32(0);
  const std::string payload = std::string("Exif\0\0", 6) + tiff;
  const uint16_t length = uint16_t(payload.size() + 2);
  std::vector<uint8_t> app1 = {0xFF, 0xE1, uint8_t(length >> 8), uint8_t(length & 0xFF)};
  app1.insert(app1.end(), payload.begin(), payload.end());
  bytes.insert(bytes.begin() + 2, app1.begin(), app1.end());
  WriteFileAtomic(jpeg, bytes.data(), bytes.size());
}

// The pixels are what the cameras were made for: EXIF that contradicts them is reported,
// naming the file, and changes nothing.
TEST_F(BadInputTest, ExifContradictsTheImage) {
  CopyShootAndWorkspace();
  const Json separate_before = ReadJsonFile(ws_ / "separate" / "record.json")["outputs"];
  InjectContradictoryExif(shoot_ / "images" / "IMG_0007.jpg");
  const Result r = RelumeRun({"--to", "bake"});
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_TRUE(Mentions(r, "IMG_0007.jpg: EXIF orientation 6 is ignored")) << r.output;
  EXPECT_TRUE(Mentions(r, "EXIF says 6000x4000")) << r.output;
  EXPECT_EQ(ReadJsonFile(ws_ / "separate" / "record.json")["outputs"], separate_before);
}

// A width of 1e300 was converted to int unchecked (undefined behaviour, found by fuzzing).
TEST_F(BadInputTest, ImportedCamerasWithAbsurdSize) {
  CopyShootAndWorkspace();
  Json cameras = ReadJsonFile(truth_ / "cameras.json");
  cameras["width"] = 1e300;
  WriteJsonFileAtomic(dir_ / "absurd_cameras.json", cameras);
  const Result r = Exec("relume",
                        {"sfm", shoot_.string(), "--workspace", ws_.string(), "--import-cameras",
                         (dir_ / "absurd_cameras.json").string()},
                        dir_);
  ExpectFailure(r, "absurd_cameras.json");
  EXPECT_TRUE(Mentions(r, "\"width\" must be a whole number of pixels")) << r.output;
  ExpectIntactFrom("sfm");
}

// The bake casts as many rays as the fit's record says the fit did: a record edited to ask for
// a hundred million, for a word, or for a fraction of a ray, is refused by name before any ray
// is cast.
TEST_F(BadInputTest, FitRecordWithRayCountOutOfRange) {
  CopyShootAndWorkspace();
  const fs::path record = ws_ / "fit" / "record.json";
  Json json = ReadJsonFile(record);
  ASSERT_TRUE(json["parameters"].contains("reflection_rays")) << json.dump();
  for (const Json& rays : {Json(100000000), Json("many"), Json(2.5)}) {
    json["parameters"]["reflection_rays"] = rays;
    WriteJsonFileAtomic(record, json);
    const Result r = RelumeRun({"--only", "bake", "--force"});
    ExpectFailure(r, record.string());
    EXPECT_TRUE(Mentions(r, "reflection_rays is " + rays.dump())) << r.output;
    ExpectIntactFrom("bundle");
  }
}

// `relume run` without --import-cameras runs COLMAP from PATH.
class ColmapTest : public BadInputTest {
 protected:
  Result RunWithPath(const std::string& path) {
    std::string command = "PATH=" + testing::Quote(path) + " " +
                          testing::Quote((testing::BinDir() / "relume").string()) + " run " +
                          testing::Quote(shoot_.string()) + " --workspace " +
                          testing::Quote(ws_.string()) + " --to sfm";
    return testing::Shell(command, dir_);
  }
};

TEST_F(ColmapTest, ColmapMissingFromPath) {
  CopyShootAndWorkspace();
  const Result r = RunWithPath((dir_ / "empty-bin").string());
  ExpectFailure(r, "colmap not found in PATH");
  ExpectIntactFrom("sfm");
}

TEST_F(ColmapTest, ColmapFailsHalfWay) {
  if (!fs::exists("/usr/bin/colmap")) GTEST_SKIP() << "colmap is not installed";
  CopyShootAndWorkspace();
  const fs::path bin = dir_ / "fake-bin";
  fs::create_directories(bin);
  // The real COLMAP extracts (small, so quick) features and relume matches them; verifying the
  // matches dies the way an out-of-memory COLMAP does.
  std::ofstream(bin / "colmap")
      << "#!/bin/sh\n"
         "case \"$1\" in\n"
         "  help) exec /usr/bin/colmap \"$@\" ;;\n"
         "  *) [ \"$2\" = -h ] && exec /usr/bin/colmap \"$@\" ;;\n"
         "esac\n"
         "case \"$1\" in\n"
         "  feature_extractor) exec /usr/bin/colmap \"$@\" --SiftExtraction.max_image_size 160 ;;\n"
         "  *) echo 'fake colmap: std::bad_alloc' >&2; exit 3 ;;\n"
         "esac\n";
  fs::permissions(bin / "colmap", fs::perms::owner_all);
  const Result r = RunWithPath(bin.string() + ":/usr/bin:/bin");
  ExpectFailure(r, (bin / "colmap").string());
  EXPECT_TRUE(Mentions(r, "COLMAP geometric verification failed (exit code 3)")) << r.output;
  EXPECT_TRUE(Mentions(r, "std::bad_alloc")) << r.output;  // the log's tail is shown
  // and the whole log survives the staging folder.
  const fs::path kept = ws_ / "sfm-colmap-failed.log";
  EXPECT_TRUE(Mentions(r, kept.string())) << r.output;
  ASSERT_TRUE(fs::exists(kept));
  EXPECT_NE(ReadTextFile(kept).find("std::bad_alloc"), std::string::npos);
  ExpectIntactFrom("sfm");
}

// The workspace on a tmpfs just big enough for the earlier results: the rerun of separate
// runs out of space while writing.
TEST_F(BadInputTest, FullDisk) {
  CopyShootAndWorkspace();
  const fs::path mnt = dir_ / "small-disk";
  fs::create_directories(mnt);
  uintmax_t used = 0;
  for (const auto& e : fs::recursive_directory_iterator(ws_)) {
    if (e.is_regular_file()) used += (e.file_size() + 4095) / 4096 * 4096 + 4096;
  }
  const std::string options = "size=" + std::to_string(used + (256 << 10));
  if (::mount("tmpfs", mnt.c_str(), "tmpfs", 0, options.c_str()) != 0) {
    GTEST_SKIP() << "cannot mount a small tmpfs here (" << std::strerror(errno)
                 << "); needs root or CAP_SYS_ADMIN";
  }
  struct Unmount {
    fs::path at;
    ~Unmount() { ::umount2(at.c_str(), MNT_DETACH); }
  } unmount{mnt};
  fs::copy(ws_, mnt / "ws", fs::copy_options::recursive);
  ws_ = mnt / "ws";
  for (const char* s : {"sfm", "mesh", "separate", "fit", "bundle"}) {
    before_[s] = StageFingerprint(ws_, s);
  }
  const Result r = RelumeRun({"--from", "separate", "--to", "bake", "--force"});
  ExpectFailure(r, ws_.string());
  EXPECT_TRUE(Mentions(r, "No space left on device")) << r.output;
  ExpectIntactFrom("sfm");
}

// A workspace that cannot be written: refused before anything is touched. As root, chmod does
// not stop writes, so the workspace is bind-mounted read-only instead.
TEST_F(BadInputTest, ReadOnlyWorkspace) {
  CopyShootAndWorkspace();
  struct Restore {
    fs::path ws;
    bool mounted = false;
    ~Restore() {
      if (mounted) ::umount2(ws.c_str(), MNT_DETACH);
      std::error_code ec;
      fs::permissions(ws, fs::perms::owner_all, fs::perm_options::add, ec);
    }
  } restore{ws_};
  if (::geteuid() == 0) {
    if (::mount(ws_.c_str(), ws_.c_str(), nullptr, MS_BIND, nullptr) != 0) {
      GTEST_SKIP() << "running as root and cannot bind-mount (" << std::strerror(errno)
                   << "), so the workspace cannot be made read-only";
    }
    restore.mounted = true;
    if (::mount(nullptr, ws_.c_str(), nullptr, MS_REMOUNT | MS_BIND | MS_RDONLY, nullptr) != 0) {
      GTEST_SKIP() << "cannot remount read-only: " << std::strerror(errno);
    }
  } else {
    fs::permissions(ws_, fs::perms::owner_write | fs::perms::group_write | fs::perms::others_write,
                    fs::perm_options::remove);
  }
  const Result r = RelumeRun({"--to", "bake", "--force"});
  ExpectFailure(r, (ws_ / ".run-lock").string());  // the first lock relume run takes
  EXPECT_TRUE(Mentions(r, "read-only")) << r.output;
  ExpectIntactFrom("sfm");
}

TEST_F(BadLightsTest, EnvironmentWithNaN) {
  Image env(64, 32, 3, 0.5f);
  env.At(10, 5, 1) = std::numeric_limits<float>::quiet_NaN();
  WriteImage(dir_ / "nan_env.exr", env, /*full_float=*/true);
  WriteJsonFileAtomic(
      dir_ / "lights.json",
      {{"lights", {{{"name", "sky"}, {"type", "environment"}, {"file", "nan_env.exr"}}}}});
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
  WriteJsonFileAtomic(dir_ / "lights.json", {{"lights", {{{"name", "laser"}, {"type", "laser"}}}}});
  const Result r = Relight(dir_ / "lights.json");
  ExpectFailure(r, "lights.json");
  EXPECT_TRUE(Mentions(r, "laser")) << r.output;
}

TEST_F(BadLightsTest, WrongTypedLightField) {
  WriteJsonFileAtomic(
      dir_ / "lights.json",
      {{"key", {{"type", "point"}, {"position", {0, 0, 1}}, {"intensity", "lots"}}}});
  const Result r = Relight(dir_ / "lights.json");
  ExpectFailure(r, "lights.json");
  EXPECT_TRUE(Mentions(r, "intensity")) << r.output;
}

TEST_F(BadLightsTest, RelightStageFailureLeavesWorkspaceIntact) {
  CopyShootAndWorkspace();
  WriteJsonFileAtomic(dir_ / "lights.json", {{"lights", {{{"name", "laser"}, {"type", "laser"}}}}});
  const Result r = RelumeRun({"--only", "relight", "--lights", (dir_ / "lights.json").string()});
  ExpectFailure(r, "laser");
  EXPECT_FALSE(fs::exists(ws_ / "relight"));
  ExpectIntactFrom("sfm");
}

// A u_axis along the normal leaves no tangent frame: it used to become NaN silently.
TEST_F(BadLightsTest, AreaLightWithoutTangentFrame) {
  WriteJsonFileAtomic(dir_ / "lights.json", {{"box",
                                              {{"type", "area"},
                                               {"center", {0, 0, 1}},
                                               {"normal", {0, 0, -1}},
                                               {"u_axis", {0, 0, 2}},
                                               {"size_m", {0.3, 0.3}},
                                               {"radiance", 1.0}}}});
  const Result r = Relight(dir_ / "lights.json");
  ExpectFailure(r, "lights.json");
  EXPECT_TRUE(Mentions(r, "degenerate area light")) << r.output;
}

// A rig naming a light the file does not have: the file and the rig are named.
TEST_F(BadLightsTest, RigWithUnknownLight) {
  WriteJsonFileAtomic(
      dir_ / "lights.json",
      {{"lights",
        {{{"name", "key"}, {"type", "point"}, {"position", {0, 0, 1}}, {"intensity", 1}}}},
       {"rigs", {{{"name", "duo"}, {"lights", {"key", "fill"}}}}}});
  const Result r = Relight(dir_ / "lights.json");
  ExpectFailure(r, "lights.json");
  EXPECT_TRUE(Mentions(r, "rig \"duo\"")) << r.output;
  EXPECT_TRUE(Mentions(r, "fill")) << r.output;
  EXPECT_FALSE(fs::exists(dir_ / "out"));
}

// Two lights of one name would write one file over the other.
TEST_F(BadLightsTest, DuplicateLightNames) {
  const Json key = {{"name", "key"}, {"type", "point"}, {"position", {0, 0, 1}}, {"intensity", 1}};
  WriteJsonFileAtomic(dir_ / "lights.json", {{"lights", {key, key}}});
  const Result r = Relight(dir_ / "lights.json");
  ExpectFailure(r, "lights.json");
  EXPECT_TRUE(Mentions(r, "used twice")) << r.output;
}

// --video without ffmpeg is refused before anything is rendered.
TEST_F(BadLightsTest, VideoWithoutFfmpeg) {
  const Json key = {{"name", "key"}, {"type", "point"}, {"position", {0, 0, 1}}, {"intensity", 1}};
  WriteJsonFileAtomic(dir_ / "lights.json", {{"lights", {key}}});
  const Result r =
      testing::Shell("PATH=" + testing::Quote((dir_ / "empty-path").string()) + " " +
                         testing::Quote((testing::BinDir() / "relume_relight").string()) +
                         " --bundle " + testing::Quote((BaseWorkspace() / "bundle").string()) +
                         " --out " + testing::Quote((dir_ / "out").string()) + " --lights " +
                         testing::Quote((dir_ / "lights.json").string()) + " --orbit 4 --video",
                     dir_);
  ExpectFailure(r, "ffmpeg");
  EXPECT_FALSE(fs::exists(dir_ / "out"));
}

}  // namespace
}  // namespace relume
