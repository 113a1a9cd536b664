// Stray cameras: a ring of photos around a small object, plus the two ways COLMAP goes wrong
// with a photo registered on few matches: far outside the shoot, and facing away.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "relume/camera.h"
#include "relume/error.h"
#include "relume/mesh.h"
#include "relume/stray_cameras.h"
#include "test_paths.h"

namespace relume {
namespace {

// A camera at `centre` whose optical axis points at `target` (OpenCV: x right, y down).
Camera Looking(const std::string& name, const glm::dvec3& centre, const glm::dvec3& target) {
  const glm::dvec3 forward = glm::normalize(target - centre);
  const glm::dvec3 right = glm::normalize(glm::cross(forward, glm::dvec3(0, 0, 1)));
  const glm::dvec3 down = glm::cross(forward, right);
  Camera c;
  c.image_name = name;
  c.intrinsics.width = 640;
  c.intrinsics.height = 480;
  c.intrinsics.fx = c.intrinsics.fy = 500;
  c.intrinsics.cx = 320;
  c.intrinsics.cy = 240;
  // Rows of R are the camera axes in world coordinates.
  c.R = glm::transpose(glm::dmat3(right, down, forward));
  c.t = -c.R * centre;
  return c;
}

ColmapModel Ring() {
  ColmapModel model;
  for (int i = 0; i < 20; ++i) {
    const double a = 2 * M_PI * i / 20;
    model.cameras.cameras.push_back(Looking("ring" + std::to_string(i) + ".jpg",
                                            {2 * std::cos(a), 2 * std::sin(a), 0.3 * (i % 3)},
                                            {0, 0, 0}));
    model.image_ids.push_back(uint32_t(i + 1));
  }
  for (int i = 0; i < 500; ++i) {
    SparsePoint p;
    p.position = {0.1 * std::cos(0.7 * i), 0.1 * std::sin(1.3 * i), 0.1 * std::cos(0.3 * i)};
    p.track_images = {uint32_t(i % 20 + 1), uint32_t((i + 1) % 20 + 1)};
    p.track_length = 2;
    model.points.push_back(p);
  }
  return model;
}

TEST(StrayCameras, ARingAroundTheObjectHasNone) {
  EXPECT_TRUE(FindStrayCameras(Ring(), StrayCameraOptions{}).empty());
}

TEST(StrayCameras, FarAwayAndFacingAwayPhotosAreFound) {
  ColmapModel model = Ring();
  // 15 times the ring's distance out, and one in the ring turned round (the Rodin's stray
  // was both).
  model.cameras.cameras.push_back(Looking("far.jpg", {30, 3, 1}, {0, 0, 0}));
  model.cameras.cameras.push_back(Looking("turned.jpg", {0, 2.1, 0}, {0, 4, 0}));
  // One 4 times farther back than the ring but looking at the object: an overview, not a
  // stray.
  model.cameras.cameras.push_back(Looking("overview.jpg", {0, -8, 2}, {0, 0, 0}));
  for (uint32_t id : {21u, 22u, 23u}) model.image_ids.push_back(id);
  SparsePoint seen_by_far;
  seen_by_far.position = {0.05, 0, 0};
  seen_by_far.track_images = {21, 1};
  seen_by_far.track_length = 2;
  model.points.push_back(seen_by_far);

  const std::vector<std::string> strays = FindStrayCameras(model, StrayCameraOptions{});
  EXPECT_EQ(strays, (std::vector<std::string>{"far.jpg", "turned.jpg"}));
  StrayCameraOptions facing_only;
  facing_only.max_distance_ratio = 0;
  EXPECT_EQ(FindStrayCameras(model, facing_only), (std::vector<std::string>{"turned.jpg"}));

  const ColmapModel kept = WithoutPhotos(model, strays);
  ASSERT_EQ(kept.cameras.cameras.size(), 21u);
  ASSERT_EQ(kept.image_ids.size(), 21u);
  for (size_t i = 0; i < kept.cameras.cameras.size(); ++i) {
    EXPECT_NE(kept.cameras.cameras[i].image_name, "far.jpg");
    EXPECT_NE(kept.image_ids[i], 21u);
  }
  // The point the far photo shared with one other is left with one observation: gone.
  EXPECT_EQ(kept.points.size(), 500u);
  EXPECT_TRUE(FindStrayCameras(kept, StrayCameraOptions{}).empty());
}

// The camera turned about its own optical axis by `degrees` (a roll: it still faces the same
// way, so only its neighbours in the sequence can tell).
Camera Rolled(Camera c, double degrees) {
  const double a = degrees * M_PI / 180;
  // Column-major: a rotation about the camera's z axis, applied in camera coordinates.
  const glm::dmat3 roll(std::cos(a), std::sin(a), 0, -std::sin(a), std::cos(a), 0, 0, 0, 1);
  const glm::dvec3 centre = c.Center();
  c.R = roll * c.R;
  c.t = -c.R * centre;
  return c;
}

TEST(StrayCameras, APhotoFlippedAgainstItsNeighboursInTheWalkIsFound) {
  ColmapModel model = Ring();
  // ring7 registered upside down in place: facing the object, at the ring's distance. The
  // names are not padded (ring7 before ring10 only in natural order).
  model.cameras.cameras[7] = Rolled(model.cameras.cameras[7], 180);
  EXPECT_EQ(FindStrayCameras(model, StrayCameraOptions{}), (std::vector<std::string>{"ring7.jpg"}));
  StrayCameraOptions off;
  off.max_sequence_turn_deg = 0;
  EXPECT_TRUE(FindStrayCameras(model, off).empty());
  // Two in a row flipped agree with each other: one neighbour each is no evidence.
  model.cameras.cameras[8] = Rolled(model.cameras.cameras[8], 180);
  EXPECT_TRUE(FindStrayCameras(model, StrayCameraOptions{}).empty());
}

TEST(StrayCameras, PortraitShotsAndAShuffledShootAreNotStrays) {
  ColmapModel portrait = Ring();
  // Every fifth photo shot in portrait: 90° from its neighbours, a photographer's choice.
  for (size_t i = 0; i < portrait.cameras.cameras.size(); i += 5) {
    portrait.cameras.cameras[i] = Rolled(portrait.cameras.cameras[i], 90);
  }
  EXPECT_TRUE(FindStrayCameras(portrait, StrayCameraOptions{}).empty());

  // Names that say nothing of the order (a shoot renamed at random): the walk's steps are
  // large, so the test does not apply, even to a flipped photo.
  ColmapModel shuffled = Ring();
  for (size_t i = 0; i < shuffled.cameras.cameras.size(); ++i) {
    shuffled.cameras.cameras[i].image_name = "photo" + std::to_string((i * 7) % 20) + ".jpg";
  }
  shuffled.cameras.cameras[4] = Rolled(shuffled.cameras.cameras[4], 180);
  EXPECT_TRUE(FindStrayCameras(shuffled, StrayCameraOptions{}).empty());
}

// The sample shoot's true cameras (64 photos round suzanne, about 26° between consecutive
// names, neighbours of a photo up to 65° apart), with points on its true mesh: a real walk.
TEST(StrayCameras, TheSampleShootsTrueCamerasHaveNone) {
  const std::filesystem::path truth = relume::testing::SampleShoot() / "truth";
  ColmapModel model;
  model.cameras = ReadCamerasJson(truth / "cameras.json");
  ASSERT_EQ(model.cameras.cameras.size(), 64u);
  const Mesh mesh = ReadMesh(truth / "mesh.obj");
  for (size_t i = 0; i < mesh.positions.size(); i += 25) {
    SparsePoint p;
    p.position = glm::dvec3(mesh.positions[i]);
    model.points.push_back(p);
  }
  EXPECT_TRUE(FindStrayCameras(model, StrayCameraOptions{}).empty());
  // The walk is one the turn test applies to: IMG_0014 flipped in place is found.
  Camera& flipped = model.cameras.cameras[13];
  ASSERT_EQ(flipped.image_name, "IMG_0014.jpg");
  flipped = Rolled(flipped, 180);
  EXPECT_EQ(FindStrayCameras(model, StrayCameraOptions{}),
            (std::vector<std::string>{"IMG_0014.jpg"}));
}

TEST(StrayCameras, OptionsAreChecked) {
  StrayCameraOptions o;
  o.max_distance_ratio = 0.5;
  EXPECT_THROW(o.Check(), Error);
  o.max_distance_ratio = 5;
  o.max_axis_angle_deg = 0;
  EXPECT_THROW(o.Check(), Error);
  o.max_axis_angle_deg = 90;
  o.max_sequence_turn_deg = 200;
  EXPECT_THROW(o.Check(), Error);
  o.max_sequence_turn_deg = 0;
  EXPECT_NO_THROW(o.Check());
}

}  // namespace
}  // namespace relume
