#include "relume/similarity.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>
#include <glm/gtc/matrix_transform.hpp>

#include "relume/camera.h"
#include "relume/error.h"
#include "relume/exif.h"
#include "relume/mesh.h"
#include "relume/metric_scale.h"
#include "relume/raycast.h"
#include "test_paths.h"

namespace relume {
namespace {

Similarity Known() {
  Similarity s;
  s.scale = 0.37;
  s.rotation = glm::dmat3(glm::rotate(glm::dmat4(1.0), 1.1, glm::normalize(glm::dvec3(1, -2, 3))));
  s.translation = {4.0, -1.5, 0.25};
  return s;
}

CameraSet TruthCameras() {
  return ReadCamerasJson(testing::SampleShoot() / "truth" / "cameras.json");
}

TEST(Similarity, RecoversAKnownTransformFromPoints) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1, 1);
  const Similarity truth = Known();
  std::vector<glm::dvec3> from, to;
  for (int i = 0; i < 20; ++i) {
    from.push_back({u(rng), u(rng), u(rng)});
    to.push_back(truth.Apply(from.back()));
  }
  const Similarity s = EstimateSimilarity(from, to);
  EXPECT_NEAR(s.scale, truth.scale, 1e-9);
  for (int c = 0; c < 3; ++c) {
    for (int r = 0; r < 3; ++r) EXPECT_NEAR(s.rotation[c][r], truth.rotation[c][r], 1e-9);
  }
  EXPECT_NEAR(glm::length(s.translation - truth.translation), 0.0, 1e-9);
}

TEST(Similarity, RefusesCollinearPoints) {
  const std::vector<glm::dvec3> line = {{0, 0, 0}, {1, 1, 1}, {2, 2, 2}, {3, 3, 3}};
  EXPECT_THROW(EstimateSimilarity(line, line), Error);
  EXPECT_THROW(EstimateSimilarity({{0, 0, 0}, {1, 0, 0}}, {{0, 0, 0}, {1, 0, 0}}), Error);
}

TEST(Similarity, CamerasMovedBySimilarityAlignBackExactly) {
  const CameraSet truth = TruthCameras();
  ASSERT_GE(truth.cameras.size(), 3u);
  CameraSet moved = TransformCameras(truth, Known());
  // Projection is invariant: the same world point, moved, lands on the same pixel.
  const glm::dvec3 p(0.01, -0.02, 0.03);
  glm::dvec2 a, b;
  ASSERT_TRUE(truth.cameras[0].Project(p, &a));
  ASSERT_TRUE(moved.cameras[0].Project(Known().Apply(p), &b));
  EXPECT_NEAR(glm::length(a - b), 0.0, 1e-6);

  // One photo turned by 1 degree about its own centre: the median stays ~0, the worst ~1 degree.
  Camera& turned = moved.cameras[1];
  const glm::dvec3 center = turned.Center();
  turned.R =
      glm::dmat3(glm::rotate(glm::dmat4(1.0), glm::radians(1.0), glm::dvec3(0, 1, 0))) * turned.R;
  turned.t = -turned.R * center;
  moved.cameras.pop_back();
  const CameraAlignment a2 = AlignCameras(moved, truth);
  EXPECT_EQ(a2.missing.size(), 1u);
  EXPECT_EQ(a2.photos.size(), truth.cameras.size() - 1);
  EXPECT_NEAR(a2.similarity.scale, 1.0 / Known().scale, 1e-6);
  EXPECT_LT(a2.median_rotation_deg, 1e-4);
  EXPECT_NEAR(a2.max_rotation_deg, 1.0, 1e-3);
  EXPECT_LT(a2.median_center_m, 1e-6);  // cameras.json keeps ~7 digits
  EXPECT_TRUE(a2.outliers.empty());

  // One photo mis-registered to the far side, 10 units away and flipped: it is left out of the
  // fit, so the others still align exactly.
  CameraSet flipped = moved;
  Camera& far = flipped.cameras[2];
  const glm::dvec3 far_center = far.Center() + glm::dvec3(10, 0, 0);
  far.R =
      glm::dmat3(glm::rotate(glm::dmat4(1.0), glm::radians(178.0), glm::dvec3(0, 0, 1))) * far.R;
  far.t = -far.R * far_center;
  const CameraAlignment a4 = AlignCameras(flipped, truth);
  ASSERT_EQ(a4.outliers.size(), 1u);
  EXPECT_EQ(a4.outliers[0], truth.cameras[2].image_name);
  EXPECT_LT(a4.median_rotation_deg, 1e-4);
  EXPECT_LT(a4.median_center_m, 1e-6);
  EXPECT_GT(a4.max_rotation_deg, 170);

  // A reference that names the photos without extension (Metashape's labels) aligns the same.
  CameraSet labels = truth;
  for (Camera& c : labels.cameras)
    c.image_name = std::filesystem::path(c.image_name).stem().string();
  const CameraAlignment a3 = AlignCameras(moved, labels);
  EXPECT_EQ(a3.photos.size(), a2.photos.size());
  EXPECT_NEAR(a3.max_rotation_deg, a2.max_rotation_deg, 1e-9);
}

TEST(CameraSet, FindPhotoMatchesNamesWithoutExtensionOrFolder) {
  CameraSet set;
  for (const char* name : {"a.jpg", "lens2/b.jpg", "c", "d.jpg", "d.png"}) {
    set.cameras.emplace_back();
    set.cameras.back().image_name = name;
  }
  ASSERT_NE(set.FindPhoto("a"), nullptr);
  EXPECT_EQ(set.FindPhoto("a")->image_name, "a.jpg");
  EXPECT_EQ(set.FindPhoto("A"), nullptr);
  EXPECT_EQ(set.FindPhoto("lens2/b")->image_name, "lens2/b.jpg");
  EXPECT_EQ(set.FindPhoto("b")->image_name, "lens2/b.jpg");  // a label without its folder
  EXPECT_EQ(set.FindPhoto("lens1/b.jpg"), nullptr);
  EXPECT_EQ(set.FindPhoto("c.tif")->image_name, "c");
  EXPECT_EQ(set.FindPhoto("d.jpg")->image_name, "d.jpg");  // exact wins
  EXPECT_EQ(set.FindPhoto("d"), nullptr);                  // two photos: ambiguous
}

// A COLMAP-like model of the sample shoot: truth cameras, and as sparse points the mesh
// vertices each photo sees (Embree visibility), all expressed in arbitrary units.
ColmapModel SampleModelInArbitraryUnits(const Similarity& to_model) {
  const CameraSet truth = TruthCameras();
  const Mesh mesh = ReadMesh(testing::SampleShoot() / "truth" / "mesh.obj");
  const RayScene scene(mesh);
  ColmapModel model;
  model.cameras = truth;
  for (size_t i = 0; i < truth.cameras.size(); ++i) model.image_ids.push_back(uint32_t(10 + i));
  for (const glm::vec3& v : mesh.positions) {
    SparsePoint p;
    p.position = glm::dvec3(v);
    for (size_t i = 0; i < truth.cameras.size(); ++i) {
      const Camera& c = truth.cameras[i];
      glm::dvec2 pixel;
      if (!c.Project(p.position, &pixel)) continue;
      const glm::vec3 to_camera = glm::vec3(c.Center()) - v;
      const float d = glm::length(to_camera);
      if (!scene.Occluded(v, to_camera / d, 1e-4f * d, d)) p.track_images.push_back(10 + i);
    }
    if (!p.track_images.empty()) model.points.push_back(p);
  }
  return TransformModel(model, to_model);
}

TEST(MetricScale, FocusDistancesInExifGiveMetres) {
  const Similarity to_model = Known();
  const ColmapModel model = SampleModelInArbitraryUnits(to_model);
  std::vector<double> focus;
  for (const Camera& c : model.cameras.cameras) {
    const PhotoExif exif =
        ReadPhotoExif(testing::SampleShoot() / "shoot" / "images" / c.image_name);
    EXPECT_GT(exif.subject_distance_m, 0.1) << c.image_name;
    EXPECT_EQ(exif.focal_mm, 50.0);
    focus.push_back(exif.subject_distance_m);
  }
  const MetricScale scale = ScaleFromFocusDistances(model, focus, "subject_distance");
  EXPECT_EQ(scale.photos_used, int(model.cameras.cameras.size()));
  // Mesh vertices are not autofocus's surface samples: a few per cent is the honest bound.
  EXPECT_NEAR(scale.transform.scale * to_model.scale, 1.0, 0.03);
  EXPECT_LT(scale.relative_spread, 0.05);
  // Without distances there is nothing to measure.
  EXPECT_THROW(ScaleFromFocusDistances(model, std::vector<double>(focus.size(), 0.0), "x"), Error);
}

TEST(MetricScale, ReferenceCamerasGiveTheirFrame) {
  const ColmapModel model = SampleModelInArbitraryUnits(Known());
  const MetricScale scale = ScaleFromReference(model, TruthCameras());
  EXPECT_NEAR(scale.transform.scale * Known().scale, 1.0, 1e-6);
  const ColmapModel metric = TransformModel(model, scale.transform);
  EXPECT_LT(AlignCameras(metric.cameras, TruthCameras()).median_center_m, 1e-7);
}

}  // namespace
}  // namespace relume
