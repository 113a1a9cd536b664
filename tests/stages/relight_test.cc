// `relume relight` on the base workspace's bundle: a rig is the sum of its lights, exposure
// scales, a transparent background leaves alpha in the PNG, and a turntable becomes an MP4
// (ffmpeg, which install-deps installs) with one frame per view.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <string>

#include <fmt/format.h>

#include "relume/files.h"
#include "relume/image.h"
#include "relume/json_io.h"
#include "stage_runner.h"
#include "test_paths.h"

namespace relume {
namespace {

namespace fs = std::filesystem;
using testing::BaseWorkspace;
using testing::Exec;
using testing::Result;

// key and softbox from data-samples/lights.json, and a rig of both with the softbox halved.
fs::path WriteLights(const fs::path& dir) {
  Json lights = ReadJsonFile(testing::SourceDir() / "data-samples" / "lights.json");
  Json kept = Json::array();
  for (const Json& light : lights["lights"]) {
    if (light["type"] != "environment") kept.push_back(light);
  }
  lights["lights"] = kept;
  lights["rigs"] = {
      {{"name", "both"}, {"lights", {"key", {{"light", "softbox"}, {"scale", 0.5}}}}}};
  WriteJsonFileAtomic(dir / "lights.json", lights);
  return dir / "lights.json";
}

Result Relight(const fs::path& dir, const fs::path& out, std::vector<std::string> extra) {
  std::vector<std::string> args = {"relight",
                                   "--bundle",
                                   (BaseWorkspace() / "bundle").string(),
                                   "--out",
                                   out.string(),
                                   "--lights",
                                   WriteLights(dir).string(),
                                   "--method",
                                   "fitted",
                                   "--pixel-samples",
                                   "1",
                                   "--env-samples",
                                   "8",
                                   "--irradiance-samples",
                                   "32",
                                   "--bounces",
                                   "0",
                                   "--width",
                                   "96"};
  args.insert(args.end(), extra.begin(), extra.end());
  return Exec("relume", args, dir);
}

TEST(Relight, RigIsTheSumOfItsLightsAndExposureScales) {
  const fs::path dir = testing::TempDir("relight_rig");
  const Result r = Relight(dir, dir / "out", {"--photos", "IMG_0001"});
  ASSERT_EQ(r.status, 0) << r.output;
  const Image key = ReadImage(dir / "out" / "IMG_0001_key.exr");
  const Image box = ReadImage(dir / "out" / "IMG_0001_softbox.exr");
  const Image both = ReadImage(dir / "out" / "IMG_0001_both.exr");
  ASSERT_EQ(key.width, 96);
  ASSERT_EQ(both.pixels.size(), key.pixels.size());
  double lit = 0, error = 0;
  for (size_t p = 0; p < key.pixels.size(); ++p) {
    if (p % 4 == 3) continue;
    const double expected = key.pixels[p] + 0.5 * box.pixels[p];
    lit += expected;
    error = std::max(error, std::abs(both.pixels[p] - expected) / (std::abs(expected) + 1e-3));
  }
  EXPECT_GT(lit, 1.0);     // the object is there and lit
  EXPECT_LT(error, 2e-3);  // half-float EXR precision

  const Result r2 = Relight(dir, dir / "out2",
                            {"--photos", "IMG_0001", "--only", "key", "--exposure", "1",
                             "--transparent", "--tone-map", "filmic"});
  ASSERT_EQ(r2.status, 0) << r2.output;
  EXPECT_FALSE(fs::exists(dir / "out2" / "IMG_0001_softbox.exr"));
  const Image bright = ReadImage(dir / "out2" / "IMG_0001_key.exr");
  double ratio_sum = 0;
  int count = 0;
  for (size_t p = 0; p < key.pixels.size(); ++p) {
    if (p % 4 != 3 && key.pixels[p] > 0.01f) {
      ratio_sum += bright.pixels[p] / key.pixels[p];
      ++count;
    }
  }
  ASSERT_GT(count, 10);
  EXPECT_NEAR(ratio_sum / count, 2.0, 0.01);
  const Image png = ReadImage(dir / "out2" / "IMG_0001_key.png");
  ASSERT_EQ(png.channels, 4);
  EXPECT_EQ(png.At(0, 0, 3), 0.0f);                           // background: transparent
  EXPECT_EQ(png.At(png.width / 2, png.height / 2, 3), 1.0f);  // the object: opaque

  const Result bad = Relight(dir, dir / "out3", {"--only", "spot"});
  EXPECT_NE(bad.status, 0);
  EXPECT_NE(bad.output.find("no light or rig named \"spot\""), std::string::npos) << bad.output;
  EXPECT_NE(bad.output.find("both"), std::string::npos) << bad.output;
}

TEST(Relight, TurntableBecomesAnMp4) {
  if (FindProgram("ffmpeg").empty() || FindProgram("ffprobe").empty()) {
    GTEST_SKIP() << "ffmpeg is not installed (scripts/install-deps.sh installs it)";
  }
  const fs::path dir = testing::TempDir("relight_orbit");
  const Result r = Relight(dir, dir / "out", {"--orbit", "6", "--only", "both", "--video"});
  ASSERT_EQ(r.status, 0) << r.output;
  for (int k = 0; k < 6; ++k) {
    EXPECT_TRUE(fs::exists(dir / "out" / fmt::format("orbit_{:04d}_both.png", k)));
  }
  const fs::path mp4 = dir / "out" / "both.mp4";
  ASSERT_TRUE(fs::exists(mp4));
  const Result probe = testing::Shell(
      "ffprobe -v error -count_frames -select_streams v:0 -show_entries "
      "stream=codec_name,nb_read_frames -of csv=p=0 " +
          testing::Quote(mp4.string()),
      dir);
  ASSERT_EQ(probe.status, 0) << probe.output;
  EXPECT_NE(probe.output.find("h264,6"), std::string::npos) << probe.output;
  for (const auto& entry : fs::directory_iterator(dir / "out")) {
    EXPECT_EQ(entry.path().filename().string().find(".tmp-"), std::string::npos)
        << "left behind: " << entry.path();
  }
}

// Under `relume run` a stage receives every option of the shoot configuration, defaults
// included (--orbit 0, --width 0, ...): relight must read them by value. The default views are
// 4 photo poses.
TEST(Relight, RunsAsAPipelineStageWithItsConfiguration) {
  const fs::path dir = testing::TempDir("relight_stage");
  const fs::path ws = dir / "ws";
  fs::copy(BaseWorkspace(), ws, fs::copy_options::recursive);
  fs::remove(ws / ".lock");
  WriteTextFileAtomic(dir / "relume.toml",
                      "[relight]\nwidth = 64\npixel-samples = 1\nenv-samples = 8\n"
                      "irradiance-samples = 32\nbounces = 0\nmethod = \"fitted\"\n");
  const Result r =
      Exec("relume",
           testing::RunArgs(testing::Suzanne() / "shoot", ws, testing::Suzanne() / "truth",
                            {"--only", "relight", "--lights", WriteLights(dir).string(), "--config",
                             (dir / "relume.toml").string()}),
           dir);
  ASSERT_EQ(r.status, 0) << r.output;
  int pngs = 0;
  for (const auto& entry : fs::directory_iterator(ws / "relight")) {
    if (entry.path().extension() != ".png") continue;
    ++pngs;
    EXPECT_EQ(ReadImageSize(entry.path()).x, 64) << entry.path();
  }
  EXPECT_EQ(pngs, 4 * 3);  // 4 photo poses x (key, softbox, the rig)
}

}  // namespace
}  // namespace relume
