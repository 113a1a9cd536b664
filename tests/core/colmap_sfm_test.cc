#include "relume/colmap_sfm.h"

#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <set>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "relume/error.h"
#include "test_paths.h"

namespace relume {
namespace {

namespace fs = std::filesystem;

bool InPath(const std::string& program) {
  const char* path = std::getenv("PATH");
  std::string dirs = path ? path : "";
  for (size_t start = 0; start <= dirs.size();) {
    size_t end = std::min(dirs.find(':', start), dirs.size());
    if (::access((fs::path(dirs.substr(start, end - start)) / program).c_str(), X_OK) == 0) {
      return true;
    }
    start = end + 1;
  }
  return false;
}

// A folder with two (empty) photos: enough for the steps before COLMAP reads them.
ColmapSfmOptions TwoPhotoOptions(const std::string& name) {
  const fs::path dir = testing::TempDir("sfm-" + name);
  fs::create_directories(dir / "images");
  std::ofstream(dir / "images" / "a.jpg") << "x";
  std::ofstream(dir / "images" / "b.JPG") << "x";
  ColmapSfmOptions o;
  o.images_dir = dir / "images";
  o.work_dir = dir / "work";
  return o;
}

std::string ErrorOf(const ColmapSfmOptions& o) {
  try {
    RunColmapSfm(o);
  } catch (const Error& e) {
    return e.what();
  }
  ADD_FAILURE() << "expected an error";
  return {};
}

TEST(ColmapSfm, MissingProgramIsAClearError) {
  ColmapSfmOptions o = TwoPhotoOptions("missing");
  o.colmap = "relume-no-such-colmap";
  EXPECT_NE(ErrorOf(o).find("relume-no-such-colmap not found in PATH"), std::string::npos);
  o.colmap = "/nonexistent/colmap";
  EXPECT_NE(ErrorOf(o).find("/nonexistent/colmap"), std::string::npos);
}

TEST(ColmapSfm, OptionsAreChecked) {
  ColmapSfmOptions o = TwoPhotoOptions("options");
  o.matcher = "vocab";
  EXPECT_THROW(o.Check(), Error);
  o.matcher = "auto";
  o.camera_grouping = "body";
  EXPECT_THROW(o.Check(), Error);
  o.camera_grouping = "lens";
  o.camera_model = "OPENCV_FISHEYE";
  EXPECT_THROW(o.Check(), Error);
  o.camera_model = "OPENCV";
  o.refine_principal_point = "sometimes";
  EXPECT_THROW(o.Check(), Error);
  o.refine_principal_point = "auto";
  o.principal_point_min_coverage = 1.5;
  EXPECT_THROW(o.Check(), Error);
  o.principal_point_min_coverage = 0.3;
  o.descriptor_matching = "flann";
  EXPECT_THROW(o.Check(), Error);
  o.descriptor_matching = "colmap";
  o.refine_focal = "maybe";
  EXPECT_THROW(o.Check(), Error);
  o.refine_focal = "auto";
  o.sensor_width_mm = -36;
  EXPECT_THROW(o.Check(), Error);
  o.sensor_width_mm = 36;
  o.images_dir = "/nonexistent";
  EXPECT_THROW(o.Check(), Error);
}

// One 800 x 600 photo at the origin looking down +z; `per_cell` points at the centre of every
// cell of the 8 x 8 grid for which `keep(gx, gy)` holds.
ColmapModel OnePhotoModel(int per_cell, const std::function<bool(int, int)>& keep) {
  ColmapModel model;
  Camera cam;
  cam.image_name = "a.jpg";
  cam.intrinsics = {800, 600, 700, 700, 400, 300};
  cam.R = glm::dmat3(1.0);
  cam.t = glm::dvec3(0.0);
  model.cameras.cameras.push_back(cam);
  model.image_ids.push_back(7);
  for (int gy = 0; gy < 8; ++gy) {
    for (int gx = 0; gx < 8; ++gx) {
      if (!keep(gx, gy)) continue;
      for (int k = 0; k < per_cell; ++k) {
        SparsePoint p;
        const double u = (gx + 0.5) * 100, v = (gy + 0.5) * 75;
        p.position = glm::dvec3((u - 400) / 700, (v - 300) / 700, 1.0) * (2.0 + k);
        p.track_images = {7};
        model.points.push_back(p);
      }
    }
  }
  return model;
}

TEST(ColmapSfm, FrameCoverageCountsCellsWithPoints) {
  const auto all = [](int, int) { return true; };
  const auto middle = [](int gx, int gy) { return gx >= 3 && gx <= 4 && gy >= 3 && gy <= 4; };
  EXPECT_DOUBLE_EQ(FrameCoverage(OnePhotoModel(3, all)), 1.0);
  EXPECT_DOUBLE_EQ(FrameCoverage(OnePhotoModel(2, all)), 0.0);  // too few in each cell
  EXPECT_DOUBLE_EQ(FrameCoverage(OnePhotoModel(3, middle)), 4.0 / 64);
  // Points the photo does not observe do not count.
  ColmapModel unseen = OnePhotoModel(3, all);
  for (SparsePoint& p : unseen.points) p.track_images = {8};
  EXPECT_DOUBLE_EQ(FrameCoverage(unseen), 0.0);
}

TEST(ColmapSfm, KeyframePairsCloseLoopsWithoutRepeatingSequentialPairs) {
  std::vector<std::string> photos;
  for (int i = 0; i < 100; ++i) photos.push_back(fmt::format("p{:03}.jpg", i));
  const auto pairs = KeyframePairs(photos, 5, 10);
  std::set<std::pair<std::string, std::string>> seen;
  for (auto [a, b] : pairs) {
    const int ia = std::stoi(a.substr(1)), ib = std::stoi(b.substr(1));
    EXPECT_EQ(std::min(ia, ib) % 10 == 0 || std::max(ia, ib) % 10 == 0, true) << a << " " << b;
    EXPECT_GT(std::abs(ia - ib), 5) << a << " " << b;
    if (a > b) std::swap(a, b);
    EXPECT_TRUE(seen.insert({a, b}).second) << "repeated " << a << " " << b;
  }
  // The first photo meets the last one: the loop of a walk around the object closes.
  EXPECT_TRUE(seen.count({"p000.jpg", "p099.jpg"}));
  // 10 keyframes x 100 photos, less the sequential neighbours and the repeated keyframe pairs.
  EXPECT_GT(pairs.size(), 700u);
  EXPECT_LT(pairs.size(), 1000u);
}

// A stand-in that claims to be COLMAP 3.13 (new option names) and fails feature extraction.
TEST(ColmapSfm, FailureReportsCommandExitCodeAndLog) {
  ColmapSfmOptions o = TwoPhotoOptions("fake");
  const fs::path fake = o.work_dir.parent_path() / "fake_colmap";
  std::ofstream(fake) << "#!/bin/sh\n"
                         "if [ \"$1\" = help ]; then echo 'COLMAP 3.13.0 -- fake'; exit 0; fi\n"
                         "if [ \"$2\" = -h ]; then\n"
                         "  echo '  --FeatureExtraction.use_gpu arg (=1)'\n"
                         "  echo '  --FeatureExtraction.num_threads arg (=-1)'\n"
                         "  exit 0\n"
                         "fi\n"
                         "echo \"fake colmap got: $*\"\n"
                         "echo 'something broke' >&2\n"
                         "exit 3\n";
  ::chmod(fake.c_str(), 0755);
  o.colmap = fake.string();
  // The stand-in photos are empty files: grouping by lens would (rightly) refuse them first.
  const std::string unreadable = ErrorOf(o);
  EXPECT_NE(unreadable.find("a.jpg: cannot read the photo's header"), std::string::npos)
      << unreadable;
  o.camera_grouping = "folder";
  const std::string what = ErrorOf(o);
  EXPECT_NE(what.find("feature extraction"), std::string::npos) << what;
  EXPECT_NE(what.find("exit code 3"), std::string::npos) << what;
  EXPECT_NE(what.find("something broke"), std::string::npos) << what;
  EXPECT_NE(what.find("--FeatureExtraction.use_gpu 0"), std::string::npos) << what;
  EXPECT_EQ(what.find("SiftExtraction"), std::string::npos) << what;
  std::ifstream log(o.work_dir / "colmap.log");
  const std::string text((std::istreambuf_iterator<char>(log)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("fake colmap got: feature_extractor"), std::string::npos) << text;
}

// Eight photos of the real shoot beside the checkout (textured bronze, in capture order, so
// neighbours overlap). Eight of the synthetic sample's smooth renders give COLMAP too few
// matches to start a model reliably, so without the shared datasets the test skips.
std::vector<fs::path> PhotoFolders() {
  std::vector<fs::path> folders;
  if (const fs::path rodin = testing::SharedDataset("rodin"); !rodin.empty()) {
    folders.push_back(rodin / "images");
  }
  return folders;
}

TEST(ColmapSfm, RunsColmapOnEightPhotos) {
  if (!InPath("colmap")) GTEST_SKIP() << "colmap is not installed";
  ColmapSfmOptions o;
  for (const auto& folder : PhotoFolders()) {
    if (!fs::is_directory(folder)) continue;
    std::vector<std::string> names;
    for (const auto& e : fs::directory_iterator(folder)) {
      if (e.path().extension() == ".jpg") names.push_back(e.path().filename().string());
    }
    if (names.size() < 8) continue;
    std::sort(names.begin(), names.end());
    names.resize(8);
    o.images_dir = folder;
    o.image_names = names;
    break;
  }
  if (o.images_dir.empty()) GTEST_SKIP() << "the shared rodin dataset is not beside the checkout";
  o.work_dir = testing::TempDir("sfm-real");
  o.max_image_size = 800;
  o.max_num_features = 2000;
  o.num_threads = 2;
  o.min_model_size = 3;  // eight photos of a real shoot may split, as the whole shoot does
  const ColmapSfmResult r = RunColmapSfm(o);
  EXPECT_EQ(r.registered.size() + r.dropped.size() + r.stray.size(), 8u);
  EXPECT_GE(r.registered.size(), 3u);
  EXPECT_GE(r.num_models, 1);
  EXPECT_FALSE(r.colmap_version.empty());
  EXPECT_GT(r.model.points.size(), 50u);
  ASSERT_EQ(r.model.cameras.cameras.size(), r.registered.size());
  // One body and lens in EXIF: one camera group, so every photo has the same intrinsics.
  ASSERT_EQ(r.camera_groups.size(), 1u);
  EXPECT_NE(r.camera_groups[0].find("(8 photos)"), std::string::npos) << r.camera_groups[0];
  // Mapped at the EXIF focal length without distortion, then bundle-adjusted: the model is
  // the refined one, with the 24 mm lens's barrel distortion (Metashape: k1 = -0.11) and
  // tangential terms that RADIAL does not have.
  EXPECT_TRUE(fs::exists(o.work_dir / "refined" / "cameras.bin"));
  const Intrinsics& lens = r.model.cameras.cameras[0].intrinsics;
  EXPECT_LT(lens.k1, -0.01);
  EXPECT_EQ(lens.p1, 0);
  EXPECT_EQ(lens.p2, 0);
  for (const Camera& cam : r.model.cameras.cameras) {
    EXPECT_GT(cam.intrinsics.fx, 0);
    EXPECT_EQ(cam.intrinsics.fx, r.model.cameras.cameras[0].intrinsics.fx);
    EXPECT_NEAR(glm::determinant(cam.R), 1, 1e-9);
  }
  // Tracks survive reading, so each point says which photos see it.
  ASSERT_EQ(r.model.image_ids.size(), r.model.cameras.cameras.size());
  for (const SparsePoint& p : r.model.points) EXPECT_GE(p.track_images.size(), 2u);
  EXPECT_TRUE(fs::exists(o.work_dir / "colmap.log"));
  // relume matched the descriptors (the default) and COLMAP verified its list.
  EXPECT_GT(fs::file_size(o.work_dir / "raw_matches.txt"), 100u);

  // What WriteColmapTextModel writes, COLMAP itself reads (and its binary output reads back).
  const fs::path text = o.work_dir / "text";
  const fs::path binary = o.work_dir / "binary";
  WriteColmapTextModel(text, r.model);
  fs::create_directories(binary);
  const std::string convert = "colmap model_converter --input_path '" + text.string() +
                              "' --output_path '" + binary.string() +
                              "' --output_type BIN > /dev/null 2>&1";
  ASSERT_EQ(std::system(convert.c_str()), 0);
  const ColmapModel back = ReadColmapModel(binary);
  ASSERT_EQ(back.cameras.cameras.size(), r.model.cameras.cameras.size());
  for (size_t i = 0; i < back.cameras.cameras.size(); ++i) {
    const Camera& a = back.cameras.cameras[i];
    const Camera& b = r.model.cameras.cameras[i];
    EXPECT_EQ(a.image_name, b.image_name);
    EXPECT_NEAR(glm::length(a.t - b.t), 0, 1e-9);
    EXPECT_NEAR(a.intrinsics.fx, b.intrinsics.fx, 1e-9);
  }
  EXPECT_EQ(back.points.size(), r.model.points.size());
}

TEST(ColmapSfm, TheSensorWidthGivesTheFocalLengthItHolds) {
  if (!InPath("colmap")) GTEST_SKIP() << "colmap is not installed";
  // Ten neighbouring photos of the sample shoot: 50 mm on a 36 mm sensor, 800 px wide, is
  // 1111.1 px, where COLMAP's own guess from the EXIF's 35 mm equivalent is 1142.9.
  ColmapSfmOptions o;
  o.images_dir = testing::SampleShoot() / "shoot" / "images";
  for (int i = 1; i <= 10; ++i) o.image_names.push_back(fmt::format("IMG_{:04d}.jpg", i));
  o.work_dir = testing::TempDir("sfm-sensor-width");
  o.num_threads = 2;
  o.min_model_size = 3;
  o.sensor_width_mm = 36;
  o.refine_focal = "never";
  const ColmapSfmResult r = RunColmapSfm(o);
  EXPECT_TRUE(r.focal_from_sensor_width);
  EXPECT_FALSE(r.focal_refined);
  ASSERT_GE(r.registered.size(), 3u);
  for (const Camera& cam : r.model.cameras.cameras) {
    EXPECT_NEAR(cam.intrinsics.fx, 50.0 / 36.0 * 800, 1e-6) << cam.image_name;
  }
}

}  // namespace
}  // namespace relume
