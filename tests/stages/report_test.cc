// `relume report`: the validation report of the shared base workspace (suzanne at resolution
// 128, every 10th photo held out) — report.json's numbers, a workspace where only sfm ran,
// a failed report that leaves the last one, and the page opened in headless Chromium
// (tests/tools/check_report.js; skipped when node, playwright-core or chromium is missing).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <sstream>
#include <string>

#include "relume/files.h"
#include "relume/error.h"
#include "relume/json_io.h"
#include "relume/separation.h"
#include "stage_runner.h"
#include "test_paths.h"

namespace relume {
namespace {

namespace fs = std::filesystem;
using testing::Exec;
using testing::Quote;
using testing::Result;
using testing::Shell;

// A private copy of the base workspace: the report writes into it, other tests share the base.
fs::path CopyOfBase(const fs::path& dir) {
  const fs::path base = testing::BaseWorkspace();
  const fs::path ws = dir / "ws";
  fs::copy(base, ws, fs::copy_options::recursive);
  fs::remove(ws / ".lock");
  return ws;
}

const std::vector<std::string> kFast = {"--prediction-max-size", "160", "--pixel-samples", "2",
                                        "--render-width",        "240"};

std::vector<std::string> ReportArgs(const fs::path& ws, std::vector<std::string> extra = {}) {
  std::vector<std::string> args = {"report", ws.string()};
  args.insert(args.end(), kFast.begin(), kFast.end());
  args.insert(args.end(), extra.begin(), extra.end());
  return args;
}

// NODE_PATH holding playwright-core, or "" when node or the module is missing.
std::string PlaywrightNodePath() {
  if (std::system("command -v node > /dev/null 2>&1") != 0) return "";
  for (const fs::path& c :
       {testing::BinDir().parent_path() / "node_modules", testing::SourceDir() / "node_modules"}) {
    if (fs::exists(c / "playwright-core" / "package.json")) return c.string();
  }
  return "";
}

fs::path Chromium() {
  for (const char* p : {"/usr/bin/chromium", "/usr/bin/chromium-browser"}) {
    if (fs::exists(p)) return p;
  }
  return {};
}

TEST(Report, HeldOutPhotosAreEveryNthAndThoseNamed) {
  CameraSet cameras;
  for (int i = 1; i <= 7; ++i) {
    Camera c;
    c.image_name = "p" + std::to_string(i) + ".jpg";
    cameras.cameras.push_back(c);
  }
  SeparationOptions options;
  options.holdout_every = 3;
  options.held_out = {"p1.jpg"};
  EXPECT_EQ(HeldOutPhotos(cameras, options),
            (std::vector<std::string>{"p1.jpg", "p3.jpg", "p6.jpg"}));
  options.holdout_every = 0;
  options.held_out.clear();
  EXPECT_TRUE(HeldOutPhotos(cameras, options).empty());
  options.holdout_every = 1;  // would leave nothing to fit
  EXPECT_THROW(options.Check(), Error);
  options.holdout_every = -2;
  EXPECT_THROW(options.Check(), Error);
}

TEST(Report, NumbersFromHeldOutPhotos) {
  const fs::path dir = testing::TempDir("report_numbers");
  const fs::path ws = CopyOfBase(dir);
  const Result r = Exec("relume", ReportArgs(ws), dir);
  ASSERT_EQ(r.status, 0) << r.output;
  ASSERT_TRUE(fs::exists(ws / "report" / "index.html"));
  const Json report = ReadJsonFile(ws / "report" / "report.json");

  // Shoot: the sample's 64 photos, every 10th held out (IMG_0010 ... IMG_0060), none dropped.
  const Json& shoot = report["shoot"];
  ASSERT_TRUE(shoot["available"].get<bool>()) << shoot.dump();
  EXPECT_EQ(shoot["photos"], 64);
  EXPECT_EQ(shoot["registered"], 64);
  EXPECT_EQ(shoot["held_out"], 6);
  EXPECT_EQ(shoot["dropped"], 0);
  EXPECT_EQ(shoot["reprojection"], "imported, not measured");
  EXPECT_EQ(shoot["exif"]["camera"]["Synthetic Cycles 50mm"], 64);
  // Separate left those photos out: no sample references them.
  const Json separate = ReadJsonFile(ws / "separate" / "record.json");
  EXPECT_EQ(separate["summary"]["photos_used"], 58);

  EXPECT_TRUE(report["geometry"]["available"].get<bool>());
  EXPECT_GT(report["geometry"]["triangles"].get<int>(), 1000);
  const double utilisation = report["geometry"]["atlas"]["utilisation"];
  EXPECT_GT(utilisation, 0.1);
  EXPECT_LT(utilisation, 1.0);

  const Json& coverage = report["coverage"];
  ASSERT_TRUE(coverage["available"].get<bool>());
  EXPECT_GT(coverage["surface_texels"].get<int>(), 1000);
  EXPECT_GE(coverage["median_photos"].get<double>(), 5.0);
  const double flagged = coverage["under_sampled_fraction"];
  EXPECT_GE(flagged, 0.0);
  EXPECT_LT(flagged, 0.5);  // the sample shoot surrounds the object
  // Most texels had a photo near their highlight; those that had none face the floor, which
  // photos taken from above never see in the mirror direction.
  EXPECT_LT(coverage["median_peak_angle_deg"].get<double>(), 20.0);
  const double peak_unseen = coverage["peak_unseen_fraction"];
  EXPECT_GT(peak_unseen, 0.0);
  EXPECT_LT(peak_unseen, 0.5);
  EXPECT_LT(coverage["peak_unseen_mean_elevation_deg"].get<double>(), -10.0);

  EXPECT_TRUE(report["fit"]["available"].get<bool>());
  EXPECT_GT(report["fit"]["maps"]["diffuse_albedo"]["texels"].get<int>(), 1000);

  // Prediction: both methods on all 6 held-out photos, finite and far better than noise.
  const Json& prediction = report["prediction"];
  ASSERT_TRUE(prediction["available"].get<bool>()) << prediction.dump();
  ASSERT_EQ(prediction["photos"].size(), 6u);
  EXPECT_EQ(prediction["photos"][0]["photo"], "IMG_0010.jpg");
  for (const Json& p : prediction["photos"]) {
    for (const char* method : {"ibr", "fitted"}) {
      const double psnr = p[method]["psnr"], ssim = p[method]["ssim"];
      EXPECT_TRUE(std::isfinite(psnr)) << p.dump();
      EXPECT_GT(psnr, 18.0) << p.dump();
      EXPECT_LT(psnr, 60.0) << p.dump();
      EXPECT_GT(ssim, 0.5) << p.dump();
      EXPECT_LE(ssim, 1.0) << p.dump();
      EXPECT_GT(p[method]["pixels"].get<int>(), 500) << p.dump();
    }
    EXPECT_TRUE(fs::exists(
        ws / "report" /
        ("prediction_" + fs::path(p["photo"].get<std::string>()).stem().string() + ".png")));
  }
  EXPECT_GT(prediction["mean"]["fitted"]["psnr"].get<double>(), 20.0);

  EXPECT_TRUE(report["run"]["stages"].contains("fit"));
  EXPECT_GE(report["run"]["stages"]["fit"]["seconds"].get<double>(), 0.0);

  // The same inputs again: up to date.
  const Result again = Exec("relume", ReportArgs(ws), dir);
  ASSERT_EQ(again.status, 0) << again.output;
  EXPECT_NE(again.output.find("up to date"), std::string::npos) << again.output;
}

TEST(Report, OnlyCamerasSaysWhatIsMissing) {
  const fs::path dir = testing::TempDir("report_sfm_only");
  const fs::path ws = dir / "ws";
  const fs::path s = testing::Suzanne();
  Result r = Exec("relume", testing::RunArgs(s / "shoot", ws, s / "truth", {"--to", "sfm"}), dir);
  ASSERT_EQ(r.status, 0) << r.output;
  r = Exec("relume", ReportArgs(ws), dir);
  ASSERT_EQ(r.status, 0) << r.output;
  const Json report = ReadJsonFile(ws / "report" / "report.json");
  EXPECT_TRUE(report["shoot"]["available"].get<bool>());
  EXPECT_EQ(report["shoot"]["held_out"], 0);
  for (const char* section : {"geometry", "coverage", "fit", "prediction"}) {
    EXPECT_FALSE(report[section]["available"].get<bool>()) << section;
    EXPECT_NE(report[section]["why"].get<std::string>().find("mesh"), std::string::npos)
        << section << ": " << report[section].dump();
  }
  const std::string html = ReadTextFile(ws / "report" / "index.html");
  EXPECT_NE(html.find("the mesh stage has not run"), std::string::npos);
  EXPECT_NE(html.find("contact_sheet.png"), std::string::npos);
}

TEST(Report, FailureKeepsTheLastReport) {
  const fs::path dir = testing::TempDir("report_failure");
  const fs::path ws = CopyOfBase(dir);
  ASSERT_EQ(Exec("relume", ReportArgs(ws), dir).status, 0);
  const std::string before = ReadTextFile(ws / "report" / "index.html");
  WriteTextFileAtomic(ws / "separate" / "holdout.json", "{\"held_out\": 7}");
  const Result r = Exec("relume", ReportArgs(ws, {"--force"}), dir);
  EXPECT_NE(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("holdout.json"), std::string::npos) << r.output;
  EXPECT_EQ(ReadTextFile(ws / "report" / "index.html"), before);
  // A missing workspace is named.
  const Result missing = Exec("relume", ReportArgs(dir / "nowhere"), dir);
  EXPECT_NE(missing.status, 0);
  EXPECT_NE(missing.output.find("nowhere"), std::string::npos) << missing.output;
}

TEST(Report, OpensCleanlyInHeadlessChromium) {
  const std::string node_path = PlaywrightNodePath();
  const fs::path chromium = Chromium();
  if (node_path.empty() || chromium.empty()) {
    GTEST_SKIP() << "needs node, playwright-core (scripts/test.sh installs it into build/) and "
                    "chromium";
  }
  const fs::path dir = testing::TempDir("report_chromium");
  const fs::path ws = CopyOfBase(dir);
  ASSERT_EQ(Exec("relume", ReportArgs(ws), dir).status, 0);
  const fs::path tool = testing::SourceDir() / "tests" / "tools" / "check_report.js";
  auto check = [&](const fs::path& index, const fs::path& shot) {
    return Shell("NODE_PATH=" + Quote(node_path) + " node " + Quote(tool.string()) + " " +
                     Quote(index.string()) + " " + Quote(shot.string()) + " " +
                     Quote(chromium.string()),
                 dir);
  };
  const fs::path shot = dir / "report.png";
  const Result r = check(ws / "report" / "index.html", shot);
  ASSERT_EQ(r.status, 0) << r.output;
  ASSERT_TRUE(fs::exists(shot));
  EXPECT_GT(fs::file_size(shot), 10000u);
  // The check can fail: a copy of the report with one image missing is refused.
  const fs::path broken = dir / "broken";
  fs::copy(ws / "report", broken, fs::copy_options::recursive);
  fs::remove(broken / "contact_sheet.png");
  const Result bad = check(broken / "index.html", dir / "broken.png");
  EXPECT_EQ(bad.status, 1) << bad.output;
  EXPECT_NE(bad.output.find("contact_sheet.png"), std::string::npos) << bad.output;
}

}  // namespace
}  // namespace relume
