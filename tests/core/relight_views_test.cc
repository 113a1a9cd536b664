// Relight's viewpoints: a turntable orbit looks at the object, upright, at one distance; photo
// poses by name; resizing keeps the field of view.
#include "relume/relight_views.h"

#include <gtest/gtest.h>

#include <cmath>

#include "relume/error.h"

namespace relume {
namespace {

// A unit cube centred at (1, 2, 3) and two photos 2 m from it, up = +z, one from -y, one from
// +x raised 30°.
Bundle CubeBundle() {
  Bundle b;
  for (int k = 0; k < 8; ++k) {
    b.mesh.positions.push_back(glm::vec3(0.5f + (k & 1), 1.5f + ((k >> 1) & 1), 2.5f + (k >> 2)));
  }
  Intrinsics in;
  in.width = 400;
  in.height = 300;
  in.fx = in.fy = 500;
  in.cx = 200;
  in.cy = 150;
  in.k1 = 0.1;
  const glm::dvec3 center(1, 2, 3), up(0, 0, 1);
  const double e = 30 * kPi / 180;
  for (const glm::dvec3& dir : {glm::dvec3(0, -1, 0), glm::dvec3(std::cos(e), 0, std::sin(e))}) {
    const glm::dvec3 c = center + 2.0 * dir;
    const glm::dvec3 f = glm::normalize(center - c);
    const glm::dvec3 r = glm::normalize(glm::cross(f, up));
    const glm::dvec3 d = glm::cross(f, r);
    Camera cam;
    cam.image_name = b.cameras.cameras.empty() ? "IMG_0001.jpg" : "IMG_0002.jpg";
    cam.intrinsics = in;
    cam.R = glm::transpose(glm::dmat3(r, d, f));  // rows: right, down, forward
    cam.t = -cam.R * c;
    b.cameras.cameras.push_back(cam);
  }
  return b;
}

TEST(OrbitViews, LookAtTheCentreUprightAtOneDistance) {
  const Bundle b = CubeBundle();
  OrbitOptions o;
  o.frames = 12;
  const CameraSet views = OrbitViews(b, o);
  ASSERT_EQ(views.cameras.size(), 12u);
  EXPECT_EQ(views.cameras[0].image_name, "orbit_0000");
  EXPECT_EQ(views.cameras[11].image_name, "orbit_0011");
  const glm::dvec3 center(1, 2, 3);
  for (const Camera& v : views.cameras) {
    EXPECT_NEAR(glm::determinant(v.R), 1.0, 1e-9);
    EXPECT_NEAR(glm::length(v.Center() - center), 2.0, 1e-9);  // both photos are 2 m away
    EXPECT_FALSE(v.intrinsics.HasDistortion());
    glm::dvec2 px;
    ASSERT_TRUE(v.Project(center, &px));
    EXPECT_NEAR(px.x, 200, 1e-6);
    EXPECT_NEAR(px.y, 150, 1e-6);
    // Upright: a point above the centre is higher in the image.
    glm::dvec2 above;
    ASSERT_TRUE(v.Project(center + glm::dvec3(0, 0, 0.1), &above));
    EXPECT_LT(above.y, px.y - 1);
    EXPECT_NEAR(above.x, px.x, 1e-6);
  }
  // The first frame is at the first photo's azimuth; the median of 0° and 30° elevation is
  // one of them (the upper median, 30°); consecutive frames are 30° of azimuth apart.
  const glm::dvec3 first = views.cameras[0].Center() - center;
  EXPECT_LT(first.y, 0);
  EXPECT_NEAR(first.x, 0, 1e-9);
  EXPECT_NEAR(std::asin(first.z / 2.0) * 180 / kPi, 30.0, 1e-6);
  const glm::dvec3 a = views.cameras[1].Center() - center, b0 = first;
  const double cos_step = glm::dot(glm::dvec2(a), glm::dvec2(b0)) /
                          (glm::length(glm::dvec2(a)) * glm::length(glm::dvec2(b0)));
  EXPECT_NEAR(std::acos(cos_step) * 180 / kPi, 30.0, 1e-6);
}

TEST(OrbitViews, GivenElevationAndDistance) {
  OrbitOptions o;
  o.frames = 4;
  o.elevation_deg = -10;
  o.distance = 0.5;
  const CameraSet views = OrbitViews(CubeBundle(), o);
  for (const Camera& v : views.cameras) {
    const glm::dvec3 d = v.Center() - glm::dvec3(1, 2, 3);
    EXPECT_NEAR(glm::length(d), 0.5, 1e-9);
    EXPECT_NEAR(std::asin(d.z / 0.5) * 180 / kPi, -10.0, 1e-6);
  }
  o.elevation_deg = 90;
  EXPECT_THROW(OrbitViews(CubeBundle(), o), Error);
  o.elevation_deg = 0;
  o.frames = 0;
  EXPECT_THROW(OrbitViews(CubeBundle(), o), Error);
}

TEST(PhotoViews, ByNameAndEvenlySpaced) {
  const Bundle b = CubeBundle();
  const CameraSet named = NamedPhotoViews(b, {"IMG_0002", "IMG_0001.jpg"});
  ASSERT_EQ(named.cameras.size(), 2u);
  EXPECT_EQ(named.cameras[0].image_name, "IMG_0002");
  EXPECT_EQ(named.cameras[1].image_name, "IMG_0001");
  try {
    NamedPhotoViews(b, {"IMG_0042"});
    FAIL() << "an unknown photo was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("IMG_0042"), std::string::npos) << e.what();
  }
  EXPECT_EQ(PhotoViews(b, 1).cameras.size(), 1u);
  EXPECT_EQ(PhotoViews(b, 8).cameras.size(), 2u);
}

TEST(ResizeViews, KeepsTheFieldOfView) {
  CameraSet views = CubeBundle().cameras;
  ResizeViews(&views, 200);
  const Intrinsics& k = views.cameras[0].intrinsics;
  EXPECT_EQ(k.width, 200);
  EXPECT_EQ(k.height, 150);
  EXPECT_NEAR(k.fx, 250, 1e-9);
  EXPECT_THROW(ResizeViews(&views, 0), Error);
}

}  // namespace
}  // namespace relume
