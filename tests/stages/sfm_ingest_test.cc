// The sfm stage's ingest: an unreadable photo is named and, by an explicit option, refused or
// left out before COLMAP runs.
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "stage_runner.h"
#include "test_paths.h"

namespace relume {
namespace {

namespace fs = std::filesystem;

// Three sample photos and one text file named like a photo.
fs::path ShootWithABrokenPhoto() {
  const fs::path shoot = testing::TempDir("sfm-ingest") / "shoot";
  const fs::path sample = testing::SampleShoot() / "shoot";
  fs::create_directories(shoot / "images");
  fs::copy_file(sample / "shoot.json", shoot / "shoot.json");
  for (const char* name : {"IMG_0001.jpg", "IMG_0002.jpg", "IMG_0003.jpg"}) {
    fs::copy_file(sample / "images" / name, shoot / "images" / name);
  }
  std::ofstream(shoot / "images" / "IMG_0004.jpg") << "a note, not a photo\n";
  return shoot;
}

TEST(SfmIngest, AnUnreadablePhotoIsRefusedByName) {
  const fs::path shoot = ShootWithABrokenPhoto();
  const fs::path ws = shoot.parent_path() / "ws";
  const testing::Result r =
      testing::Exec("relume_sfm", {shoot.string(), "--workspace", ws.string()}, ws.parent_path());
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_NE(r.output.find("IMG_0004.jpg"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("--unreadable skip"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(ws / "sfm"));
}

TEST(SfmIngest, SkipLeavesItOutAndGoesOn) {
  const fs::path shoot = ShootWithABrokenPhoto();
  const fs::path ws = shoot.parent_path() / "ws";
  // A colmap that does not exist stops the stage right after the ingest, without running SfM.
  const testing::Result r =
      testing::Exec("relume_sfm",
                    {shoot.string(), "--workspace", ws.string(), "--unreadable", "skip", "--colmap",
                     "/nonexistent/colmap"},
                    ws.parent_path());
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_NE(r.output.find("skipping an unreadable photo"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("IMG_0004.jpg"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("/nonexistent/colmap"), std::string::npos) << r.output;
}

}  // namespace
}  // namespace relume
