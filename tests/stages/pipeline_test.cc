// The pipeline end to end through its executables: a run to the bundle, up-to-date skips,
// --force, --only, parameter changes, deleted outputs, and evaluation against the truth.
//
// One base workspace (a run on the suzanne shoot at --resolution 128, imported truth cameras
// and mesh) is built once per build tree and shared, under a file lock, by every test here and
// in bad_input_test; each test works on its own copy.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <sstream>
#include <string>

#include "relume/bundle.h"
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
using testing::Suzanne;

// `relume run` arguments: truth beside the shoot, --to bake unless told, then `extra`.
std::vector<std::string> RunArgs(const fs::path& shoot, const fs::path& ws,
                                 const std::vector<std::string>& extra = {}, bool to_bake = true,
                                 const std::string& resolution = "128") {
  std::vector<std::string> rest;
  if (to_bake) rest = {"--to", "bake"};
  rest.insert(rest.end(), extra.begin(), extra.end());
  return testing::RunArgs(shoot, ws, shoot.parent_path() / "truth", rest, {}, resolution);
}

// A private copy of the base workspace.
fs::path CopyOfBase(const fs::path& dir) {
  const fs::path base = BaseWorkspace();
  const fs::path ws = dir / "ws";
  fs::copy(base, ws, fs::copy_options::recursive);
  fs::remove(ws / ".lock");
  return ws;
}

const std::vector<std::string> kStageDirs = {"sfm", "mesh", "separate", "fit", "bundle"};

std::map<std::string, fs::file_time_type> RecordTimes(const fs::path& ws) {
  std::map<std::string, fs::file_time_type> times;
  for (const std::string& s : kStageDirs) {
    if (fs::exists(ws / s / "record.json")) times[s] = fs::last_write_time(ws / s / "record.json");
  }
  return times;
}

bool Skipped(const Result& r, const std::string& stage) {
  return r.output.find(stage + " is up to date; skipping") != std::string::npos;
}

// Which stages reran (their record.json was rewritten) between two snapshots.
std::vector<std::string> Rerun(const std::map<std::string, fs::file_time_type>& before,
                               const std::map<std::string, fs::file_time_type>& after) {
  std::vector<std::string> rerun;
  for (const std::string& s : kStageDirs) {
    if (!before.count(s) || !after.count(s) || before.at(s) != after.at(s)) rerun.push_back(s);
  }
  return rerun;
}

bool NoStagingLeft(const fs::path& ws) {
  for (const auto& entry : fs::directory_iterator(ws)) {
    const std::string name = entry.path().filename().string();
    if (name.find(".staging-") != std::string::npos || name.find(".old-") != std::string::npos) {
      ADD_FAILURE() << "left behind: " << entry.path();
      return false;
    }
  }
  return true;
}

class PipelineTest : public ::testing::Test {
 protected:
  void SetUp() override {
    if (Suzanne().empty()) GTEST_SKIP() << "no suzanne shoot";
    dir_ = testing::TempDir(::testing::UnitTest::GetInstance()->current_test_info()->name());
  }
  void TearDown() override {
    if (!dir_.empty() && !HasFailure()) fs::remove_all(dir_);
  }
  Result RelumeRun(const fs::path& ws, const std::vector<std::string>& extra = {},
                   bool to_bake = true, const std::string& resolution = "128") {
    return Exec("relume", RunArgs(Suzanne() / "shoot", ws, extra, to_bake, resolution), dir_);
  }
  fs::path dir_;
};

TEST_F(PipelineTest, RunBuildsValidBundle) {
  const fs::path ws = BaseWorkspace();
  for (const std::string& s : kStageDirs) {
    EXPECT_TRUE(fs::exists(ws / s / "record.json")) << s;
  }
  EXPECT_TRUE(fs::exists(ws / "fit" / "maps" / "ggx_alpha.exr"));
  EXPECT_FALSE(fs::exists(ws / "relight"));  // --to bake
  EXPECT_TRUE(ValidateBundle(ws / "bundle").empty());
  const Result v = Exec("relume", {"validate", (ws / "bundle").string()}, dir_);
  EXPECT_EQ(v.status, 0) << v.output;
  EXPECT_NE(v.output.find("valid relume bundle"), std::string::npos) << v.output;
  const Json manifest = ReadJsonFile(ws / "bundle" / "manifest.json");
  EXPECT_EQ(manifest["atlas_resolution"], 128);
  EXPECT_EQ(manifest["photo_count"], 64);
  EXPECT_TRUE(manifest["provenance"]["stages"].contains("fit"));
  const Json record = ReadJsonFile(ws / "separate" / "record.json");
  EXPECT_EQ(record["parameters"]["resolution"], 128);
  EXPECT_GT(record["summary"]["texels"].get<int>(), 1000);
  // The flash, 6 cm below the lens, leaves some of what the camera sees in shadow (under the
  // brow, beside the nose): those pixels are no measurement of the flash's reflection. A few
  // percent, not none (no flash visibility test) and not most (a test against the camera).
  const double samples = record["summary"]["samples"].get<double>();
  const double shadowed = record["summary"]["shadowed_samples"].get<double>();
  EXPECT_GT(shadowed, 0.002 * samples) << shadowed << " of " << samples;
  EXPECT_LT(shadowed, 0.05 * samples) << shadowed << " of " << samples;
  const Json fit = ReadJsonFile(ws / "fit" / "record.json");
  EXPECT_GT(fit["summary"]["fitted"].get<double>(), 0.5 * fit["summary"]["texels"].get<double>());
  // The albedo is deblurred (the default) by the blur in texels, which on this 128-texel atlas
  // is a share of a texel, and the map as fitted is kept beside it for
  // the bake stage, not for the bundle.
  EXPECT_NEAR(fit["parameters"]["albedo_deblur"].get<double>(), 0.6, 1e-6);
  EXPECT_EQ(fit["parameters"]["albedo_deblur_iterations"].get<int>(), 3);
  const double deblur_texels = fit["summary"]["albedo_deblur_texels"].get<double>();
  EXPECT_GT(deblur_texels, 0.0);
  EXPECT_LT(deblur_texels, 0.6);
  // Its charts' outer ring (the blur's reach, 2 sigma, rounded up) is taken from inside.
  EXPECT_EQ(fit["summary"]["albedo_seam_band"].get<int>(), 1);
  EXPECT_TRUE(fs::exists(ws / "fit" / "maps" / "diffuse_albedo_fitted.exr"));
  EXPECT_FALSE(fs::exists(ws / "bundle" / "maps" / "diffuse_albedo_fitted.exr"));
  // A bundle copied elsewhere stays valid; a tampered one does not validate.
  const fs::path copy = dir_ / "bundle";
  fs::copy(ws / "bundle", copy, fs::copy_options::recursive);
  EXPECT_EQ(Exec("relume", {"validate", copy.string()}, dir_).status, 0);
  std::ofstream(copy / "cameras.json", std::ios::app) << " ";
  const Result bad = Exec("relume", {"validate", copy.string()}, dir_);
  EXPECT_NE(bad.status, 0);
  EXPECT_NE(bad.output.find("cameras.json"), std::string::npos) << bad.output;
}

TEST_F(PipelineTest, SecondRunSkipsEveryStage) {
  const fs::path ws = CopyOfBase(dir_);
  const auto before = RecordTimes(ws);
  const Result r = RelumeRun(ws);
  ASSERT_EQ(r.status, 0) << r.output;
  for (const std::string& s : kStageDirs) EXPECT_TRUE(Skipped(r, s)) << s << "\n" << r.output;
  EXPECT_TRUE(Rerun(before, RecordTimes(ws)).empty());
  EXPECT_TRUE(NoStagingLeft(ws));
}

TEST_F(PipelineTest, ForceRerunsEveryStage) {
  const fs::path ws = CopyOfBase(dir_);
  const auto before = RecordTimes(ws);
  const std::string sfm_key = ReadJsonFile(ws / "sfm" / "record.json")["key"];
  const std::string mesh_key = ReadJsonFile(ws / "mesh" / "record.json")["key"];
  const Result r = RelumeRun(ws, {"--force"});
  ASSERT_EQ(r.status, 0) << r.output;
  for (const std::string& s : kStageDirs) EXPECT_FALSE(Skipped(r, s)) << s;
  EXPECT_EQ(Rerun(before, RecordTimes(ws)), kStageDirs);
  // Same inputs, same key (for the stages whose inputs are files outside the workspace).
  EXPECT_EQ(ReadJsonFile(ws / "sfm" / "record.json")["key"], sfm_key);
  EXPECT_EQ(ReadJsonFile(ws / "mesh" / "record.json")["key"], mesh_key);
  EXPECT_TRUE(ValidateBundle(ws / "bundle").empty());
  EXPECT_TRUE(NoStagingLeft(ws));
}

TEST_F(PipelineTest, OnlyFitRerunsOnlyFit) {
  const fs::path ws = CopyOfBase(dir_);
  const auto before = RecordTimes(ws);
  const Result r = RelumeRun(ws, {"--only", "fit", "--force"}, /*to_bake=*/false);
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_EQ(Rerun(before, RecordTimes(ws)), std::vector<std::string>{"fit"}) << r.output;
  EXPECT_EQ(r.output.find("==== relume separate"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("==== relume bake"), std::string::npos) << r.output;
  // The run ends with its benchmark: the stages it ran, each with its time and peak memory.
  EXPECT_NE(r.output.find("  fit "), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("  separate "), std::string::npos) << r.output;
  EXPECT_NE(r.output.find(" MiB peak"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("done: results in"), std::string::npos) << r.output;
}

TEST_F(PipelineTest, ParameterChangeRerunsSeparateAndAfter) {
  const fs::path ws = CopyOfBase(dir_);
  const auto before = RecordTimes(ws);
  const Result r = RelumeRun(ws, {}, true, "96");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_TRUE(Skipped(r, "sfm"));
  EXPECT_TRUE(Skipped(r, "mesh"));
  EXPECT_EQ(Rerun(before, RecordTimes(ws)),
            (std::vector<std::string>{"separate", "fit", "bundle"}));
  EXPECT_EQ(ReadJsonFile(ws / "bundle" / "manifest.json")["atlas_resolution"], 96);
  EXPECT_TRUE(ValidateBundle(ws / "bundle").empty());
}

TEST_F(PipelineTest, DeletedOutputRerunsItsStage) {
  const fs::path ws = CopyOfBase(dir_);
  const auto before = RecordTimes(ws);
  fs::remove(ws / "fit" / "maps" / "ggx_alpha.exr");
  const Result r = RelumeRun(ws);
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_TRUE(Skipped(r, "separate"));
  EXPECT_FALSE(Skipped(r, "fit")) << r.output;
  const std::vector<std::string> rerun = Rerun(before, RecordTimes(ws));
  ASSERT_FALSE(rerun.empty());
  EXPECT_EQ(rerun.front(), "fit");
  EXPECT_TRUE(fs::exists(ws / "fit" / "maps" / "ggx_alpha.exr"));
  // A truncated (not deleted) output is noticed the same way.
  const auto before2 = RecordTimes(ws);
  fs::resize_file(ws / "separate" / "samples.bin", 100);
  const Result r2 = RelumeRun(ws);
  ASSERT_EQ(r2.status, 0) << r2.output;
  EXPECT_FALSE(Skipped(r2, "separate"));
  EXPECT_EQ(Rerun(before2, RecordTimes(ws)).front(), "separate");
}

TEST_F(PipelineTest, EditedOutputReachesTheStagesAfterIt) {
  const fs::path ws = CopyOfBase(dir_);
  const fs::path albedo = ws / "fit" / "maps" / "diffuse_albedo.exr";
  Image edited = ReadImage(albedo, true);
  for (float& v : edited.pixels) v *= 0.5f;
  WriteImage(albedo, edited, true);
  // bake alone: its input changed, so it bakes the edited map.
  const Result r = RelumeRun(ws, {"--only", "bake"}, /*to_bake=*/false);
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_FALSE(Skipped(r, "bundle")) << r.output;
  EXPECT_EQ(Sha256File(ws / "bundle" / "maps" / "diffuse_albedo.exr"), Sha256File(albedo));
  // The whole run: fit's own output is not what fit made, so fit reruns and replaces it.
  const auto before = RecordTimes(ws);
  const Result all = RelumeRun(ws);
  ASSERT_EQ(all.status, 0) << all.output;
  EXPECT_TRUE(Skipped(all, "separate")) << all.output;
  EXPECT_EQ(Rerun(before, RecordTimes(ws)), (std::vector<std::string>{"fit", "bundle"}));
  const fs::path base = BaseWorkspace();
  EXPECT_EQ(Sha256File(albedo), Sha256File(base / "fit" / "maps" / "diffuse_albedo.exr"));
  EXPECT_EQ(Sha256File(ws / "bundle" / "manifest.json"),
            Sha256File(base / "bundle" / "manifest.json"));
  // Now through the file stamps fit's new record holds: untouched, nothing reruns; edited
  // again, bake alone notices.
  const Result again = RelumeRun(ws);
  ASSERT_EQ(again.status, 0) << again.output;
  EXPECT_TRUE(Skipped(again, "fit") && Skipped(again, "bundle")) << again.output;
  WriteImage(albedo, edited, true);
  const Result rebake = RelumeRun(ws, {"--only", "bake"}, /*to_bake=*/false);
  ASSERT_EQ(rebake.status, 0) << rebake.output;
  EXPECT_FALSE(Skipped(rebake, "bundle")) << rebake.output;
  EXPECT_EQ(Sha256File(ws / "bundle" / "maps" / "diffuse_albedo.exr"), Sha256File(albedo));
}

// A trimmed truth folder: eval view0 only, flash and key lights only.
fs::path TrimmedTruth(const fs::path& dir) {
  const fs::path truth = Suzanne() / "truth";
  const fs::path out = dir / "truth";
  fs::create_directories(out / "eval");
  fs::copy(truth / "maps", out / "maps", fs::copy_options::recursive);
  Json cameras = ReadJsonFile(truth / "eval" / "cameras.json");
  cameras["views"] = Json::array({cameras["views"][0]});
  WriteJsonFileAtomic(out / "eval" / "cameras.json", cameras);
  const Json all = ReadJsonFile(truth / "eval" / "lights.json");
  WriteJsonFileAtomic(out / "eval" / "lights.json", {{"flash", all["flash"]}, {"key", all["key"]}});
  for (const char* name : {"view0_flash.exr", "view0_key.exr"}) {
    fs::copy_file(truth / "eval" / name, out / "eval" / name);
  }
  return out;
}

TEST_F(PipelineTest, EvaluateWritesFiniteMetrics) {
  const fs::path ws = BaseWorkspace();
  const fs::path truth = TrimmedTruth(dir_);
  const fs::path out = dir_ / "eval";
  const Result r =
      Exec("relume",
           {"evaluate", "--bundle", (ws / "bundle").string(), "--truth", truth.string(), "--out",
            out.string(), "--method", "fitted", "--pixel-samples", "1", "--env-samples", "16"},
           dir_);
  ASSERT_EQ(r.status, 0) << r.output;
  ASSERT_TRUE(fs::exists(out / "metrics.json"));
  EXPECT_TRUE(fs::exists(out / "view0_flash.exr"));
  EXPECT_TRUE(fs::exists(out / "view0_key.exr"));
  const Json metrics = ReadJsonFile(out / "metrics.json");
  EXPECT_EQ(metrics["method"], "fitted");
  ASSERT_EQ(metrics["images"].size(), 2u);
  const Json& means = metrics["means_by_light_type"];
  ASSERT_TRUE(means.contains("flash")) << metrics.dump(1);
  ASSERT_TRUE(means.contains("point")) << metrics.dump(1);
  for (const char* type : {"flash", "point"}) {
    for (const char* key : {"psnr_l", "psnr_h", "ssim"}) {
      ASSERT_TRUE(means[type][key].is_number()) << type << " " << key;
      EXPECT_TRUE(std::isfinite(means[type][key].get<double>())) << type << " " << key;
    }
  }
  EXPECT_GT(means["flash"]["psnr_l"].get<double>(), 20.0) << metrics.dump(1);
  EXPECT_GT(means["flash"]["psnr_h"].get<double>(), 20.0) << metrics.dump(1);
  EXPECT_GT(means["flash"]["ssim"].get<double>(), 0.5);
  EXPECT_LE(means["flash"]["ssim"].get<double>(), 1.0);
  EXPECT_TRUE(metrics.contains("maps"));
  // This trimmed truth has no mesh.obj: nothing to align to, the maps taken at the same UVs.
  EXPECT_EQ(metrics["alignment"], "none");
  EXPECT_NE(metrics["truth_lookup"].get<std::string>().find("assumed"), std::string::npos);
}

// A misspelt light type is refused by name before anything renders, rather than rendering
// nothing and writing metrics without a frame.
TEST_F(PipelineTest, EvaluateRefusesAnUnknownLightType) {
  const fs::path ws = BaseWorkspace();
  const fs::path out = dir_ / "eval_typo";
  const Result r = Exec(
      "relume",
      {"evaluate", "--bundle", (ws / "bundle").string(), "--truth", TrimmedTruth(dir_).string(),
       "--out", out.string(), "--light-types", "flash,enviroment"},
      dir_);
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.output.find("enviroment"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(out / "metrics.json"));
}

}  // namespace
}  // namespace relume
