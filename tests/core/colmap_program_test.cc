#include "relume/colmap_program.h"

#include <sys/stat.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "relume/error.h"
#include "relume/files.h"
#include "test_paths.h"

namespace relume {
namespace {

namespace fs = std::filesystem;

TEST(ColmapVersion, ParsedFromTheHelpBanner) {
  const ColmapVersion v = ParseColmapVersion(
      "COLMAP 3.8 -- Structure-from-Motion and Multi-View Stereo\n  (Commit Unknown)\n");
  EXPECT_TRUE(v.known);
  EXPECT_EQ(v.major, 3);
  EXPECT_EQ(v.minor, 8);
  EXPECT_TRUE(v.AtLeast(3, 8));
  EXPECT_FALSE(v.AtLeast(3, 13));
  EXPECT_TRUE(ParseColmapVersion("COLMAP 3.13.0 -- fake").AtLeast(3, 13));
  EXPECT_FALSE(ParseColmapVersion("usage: something else").known);
}

TEST(ColmapOptions, TheListingDecidesAndWithoutOneTheVersion) {
  const std::string listing =
      "  --SiftExtraction.use_gpu arg (=1)\n  --SiftExtraction.num_threads arg (=-1)\n";
  const ColmapVersion v38 = ParseColmapVersion("COLMAP 3.8");
  const ColmapVersion v313 = ParseColmapVersion("COLMAP 3.13");
  const std::vector<std::string> gpu = {"FeatureExtraction.use_gpu", "SiftExtraction.use_gpu"};
  // A listing wins over the version, whichever it is.
  EXPECT_EQ(PickColmapOption(listing, v313, gpu), "SiftExtraction.use_gpu");
  EXPECT_EQ(PickColmapOption("", v38, gpu), "SiftExtraction.use_gpu");
  EXPECT_EQ(PickColmapOption("", v313, gpu), "FeatureExtraction.use_gpu");
  EXPECT_EQ(PickColmapOption("", ColmapVersion{}, gpu), "FeatureExtraction.use_gpu");
  // An option the listing does not offer is left out, not guessed.
  EXPECT_EQ(PickColmapOption(listing, v38, {"SiftExtraction.use"}), "");
  std::vector<std::string> args;
  AddColmapSectionOptions(listing, v38, "Extraction", {{"use_gpu", "0"}, {"no_such", "1"}}, &args);
  EXPECT_EQ(args, (std::vector<std::string>{"--SiftExtraction.use_gpu", "0"}));
  EXPECT_EQ(ListedColmapOptions(listing, v38, {{"SiftExtraction.num_threads", "2"}}),
            (std::vector<std::string>{"--SiftExtraction.num_threads", "2"}));
}

TEST(ColmapOptions, TheInstalledColmapListsTheNamesPicked) {
  if (FindProgram("colmap").empty()) GTEST_SKIP() << "colmap is not installed";
  const fs::path dir = testing::TempDir("colmap-program-listing");
  ColmapProgram colmap(FindColmapExecutable("colmap"), dir / "colmap.log");
  const ColmapVersion version = ParseColmapVersion(colmap.Capture({"help"}));
  ASSERT_TRUE(version.known);
  const std::string listing = colmap.Capture({"feature_extractor", "-h"});
  const std::string picked = PickColmapOption(
      listing, version, {"FeatureExtraction.num_threads", "SiftExtraction.num_threads"});
  ASSERT_FALSE(picked.empty());
  EXPECT_NE(listing.find("--" + picked + " "), std::string::npos);
  // The version alone picks the same name.
  EXPECT_EQ(PickColmapOption("", version,
                             {"FeatureExtraction.num_threads", "SiftExtraction.num_threads"}),
            picked);
  EXPECT_EQ(colmap.Capture({"no_such_command"}), "");
}

TEST(ColmapProgram, AFailedStepNamesItsCommandStatusAndOutput) {
  const fs::path dir = testing::TempDir("colmap-program-fail");
  const fs::path fake = dir / "fake_colmap";
  std::ofstream(fake) << "#!/bin/sh\n"
                         "echo 'Final cost : 0.25 [px]'\n"
                         "echo \"got $*\"\n"
                         "if [ \"$1\" = good ]; then exit 0; fi\n"
                         "echo 'it broke' >&2\n"
                         "kill -9 $$\n";
  ::chmod(fake.c_str(), 0755);
  ColmapProgram colmap(FindColmapExecutable(fake.string()), dir / "colmap.log");
  colmap.Run("a good step", {"good", "--path", "with space/x"});
  EXPECT_DOUBLE_EQ(colmap.final_cost_px(), 0.25);
  std::string what;
  try {
    colmap.Run("mapping", {"mapper"});
  } catch (const Error& e) {
    what = e.what();
  }
  EXPECT_NE(what.find("COLMAP mapping failed (killed by signal 9)"), std::string::npos) << what;
  EXPECT_NE(what.find("it broke"), std::string::npos) << what;
  EXPECT_NE(what.find((dir / "colmap.log").string()), std::string::npos) << what;
  std::ifstream log(dir / "colmap.log");
  const std::string text((std::istreambuf_iterator<char>(log)), std::istreambuf_iterator<char>());
  // Arguments reach the program as they are, without a shell splitting them.
  EXPECT_NE(text.find("got good --path with space/x"), std::string::npos) << text;
  EXPECT_NE(text.find("$ " + fake.string() + " mapper"), std::string::npos) << text;
}

TEST(ColmapProgram, AMissingProgramIsNamed) {
  auto message = [](const std::string& name) {
    try {
      FindColmapExecutable(name);
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(message("relume-no-such-colmap").find("relume-no-such-colmap not found in PATH"),
            std::string::npos);
  EXPECT_NE(message("/nonexistent/colmap").find("'/nonexistent/colmap' not found"),
            std::string::npos);
}

}  // namespace
}  // namespace relume
