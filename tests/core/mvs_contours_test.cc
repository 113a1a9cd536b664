// Silhouette points on the sample shoot (truth cameras, its 64 masks): on the truth surface,
// with its normals, and added only where the fused points leave a gap.
#include "relume/mvs_contours.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "relume/error.h"
#include "relume/mesh.h"
#include "relume/mesh_distance.h"
#include "relume/shoot.h"
#include "test_paths.h"

namespace relume {
namespace {

// The sample's masks with its truth cameras, and its truth mesh; loaded once.
const std::vector<SilhouetteView>& SampleSilhouettes() {
  static const std::vector<SilhouetteView> silhouettes = [] {
    const Shoot shoot = LoadShoot(testing::SampleShoot() / "shoot");
    const CameraSet cameras = ReadCamerasJson(testing::SampleShoot() / "truth" / "cameras.json");
    MvsViewOptions o;
    o.max_image_size = 160;  // only the depth ranges are used: the masks are read at full size
    return LoadSilhouettes(shoot, cameras, LoadMvsViews(shoot, cameras, {}, o));
  }();
  return silhouettes;
}

const Mesh& SampleTruth() {
  static const Mesh truth = ReadMesh(testing::SampleShoot() / "truth" / "mesh.obj");
  return truth;
}

constexpr double kVoxel = 0.0007;  // about a photo pixel on the object

float Quantile(std::vector<float> v, double q) {
  std::sort(v.begin(), v.end());
  return v[size_t(q * double(v.size() - 1))];
}

struct PointErrors {
  std::vector<float> distance, angle;  // to the truth surface; degrees to its normal
};

PointErrors ErrorsToTruth(const OrientedPoints& points) {
  const TriangleGrid grid(SampleTruth());
  PointErrors e;
  for (size_t i = 0; i < points.size(); ++i) {
    uint32_t face = 0;
    glm::vec2 bary;
    e.distance.push_back(grid.Closest(points.positions[i], &face, &bary));
    const float c = glm::dot(SampleTruth().NormalAt(face, bary.x, bary.y), points.normals[i]);
    e.angle.push_back(glm::degrees(std::acos(std::clamp(c, -1.0f, 1.0f))));
  }
  return e;
}

// The contour points of every 4th boundary pixel, nothing fused.
ContourResult SampleContoursWith(ContourOptions options) {
  options.pixel_step = 4;
  return ContourPoints(SampleSilhouettes(), OrientedPoints(), kVoxel, options);
}

// The same with the default options, computed once.
const ContourResult& SampleContours() {
  static const ContourResult result = SampleContoursWith(ContourOptions());
  return result;
}

// The defaults against `options`: at least `more_confined` times as many rays confined, at
// most `fewer_crossing` times as many entering the hull more than once, and the points as close
// to the truth surface, their normals as close to its.
void ExpectTheDefaultsConfineMore(const ContourOptions& options, double more_confined,
                                  double fewer_crossing) {
  const ContourResult& defaults = SampleContours();
  const ContourResult other = SampleContoursWith(options);
  EXPECT_EQ(defaults.rays, other.rays);
  EXPECT_GT(double(defaults.confined), more_confined * double(other.confined));
  EXPECT_LT(double(defaults.crossing), fewer_crossing * double(other.crossing));
  const PointErrors e = ErrorsToTruth(defaults.points), o = ErrorsToTruth(other.points);
  EXPECT_LT(Quantile(e.distance, 0.5), 1.2f * Quantile(o.distance, 0.5));
  EXPECT_LT(Quantile(e.distance, 0.9), 1.2f * Quantile(o.distance, 0.9));
  EXPECT_LT(Quantile(e.angle, 0.9), 1.2f * Quantile(o.angle, 0.9));
}

TEST(ContourPoints, LieOnTheSurfaceWithItsNormals) {
  const std::vector<SilhouetteView>& silhouettes = SampleSilhouettes();
  ASSERT_EQ(silhouettes.size(), 64u);
  EXPECT_EQ(silhouettes[0].camera.intrinsics.width, 800);
  const ContourResult& r = SampleContours();
  EXPECT_GT(r.rays, 10000u);
  EXPECT_GT(r.confined, r.rays / 3);
  ASSERT_GT(r.points.size(), 5000u);
  EXPECT_EQ(r.added, r.points.size());
  const PointErrors e = ErrorsToTruth(r.points);
  // Measured: median 0.15 mm, 90 % within 0.31 mm; normals median 2.8 degrees.
  EXPECT_LT(Quantile(e.distance, 0.5), 0.25e-3f);
  EXPECT_LT(Quantile(e.distance, 0.9), 0.5e-3f);
  EXPECT_LT(Quantile(e.angle, 0.5), 5.0f);
  EXPECT_LT(Quantile(e.angle, 0.9), 12.0f);
}

// A grazing ray runs along the visual hull's boundary, where the other masks' pixel steps let
// it out and in again; without closing those gaps a third of the sample's rays are lost.
TEST(ContourPoints, ShortGapsAlongAGrazingRayAreClosed) {
  // Measured: 10876 of 17847 rays confined, 6689 entering the hull more than once; closing
  // gaps up to 4 voxels: 16411 and 682, the points as close to the truth (medians 0.15 mm).
  ContourOptions options;
  options.max_gap_voxels = 0;
  ExpectTheDefaultsConfineMore(options, 1.3, 0.6);
}

// The hull needs views that see a point: one none of the others sees is not confined.
TEST(InVisualHull, CountsOnlyTheViewsThatSeeThePoint) {
  const std::vector<SilhouetteView>& views = SampleSilhouettes();
  const glm::dvec3 centre(0.0);  // inside suzanne's head, seen by every view
  EXPECT_TRUE(InVisualHull(views, centre));
  EXPECT_TRUE(InVisualHull(views, centre, 0, int(views.size()) - 1));
  EXPECT_FALSE(InVisualHull(views, centre, 0, int(views.size())));
  // Along view 0's rays, from its lens to past the object: where the other views do not see
  // the points, they would be in the hull without a count.
  const Camera& camera = views[0].camera;
  size_t unconfined = 0;
  for (int y = 0; y < camera.intrinsics.height; y += 40) {
    for (int x = 0; x < camera.intrinsics.width; x += 40) {
      const glm::dvec3 ray = camera.PixelRay(glm::dvec2(x + 0.5, y + 0.5));
      for (double t = 0.01; t < views[0].depth_max; t += 0.01) {
        const glm::dvec3 point = camera.Center() + t * ray;
        int seeing = 0;
        for (size_t j = 1; j < views.size(); ++j) {
          glm::dvec2 p;
          seeing += views[j].camera.Project(point, &p);
        }
        const bool uncarved = InVisualHull(views, point, 0, 0);
        EXPECT_EQ(InVisualHull(views, point, 0, 3), uncarved && seeing >= 3);
        unconfined += uncarved && seeing < 3;
      }
    }
  }
  EXPECT_GT(unconfined, 0u);  // measured: 6
}

// Where none of the other views sees a ray, it would enter the hull there as well: with the
// truth cameras' wide depth ranges most rays that entered it twice did so near their camera.
TEST(ContourPoints, OnlyPointsTheOtherViewsSeeConfineARay) {
  // Measured: 13984 of 17847 rays confined and 3230 entering the hull more than once without
  // the count; with it 16411 and 682, the points as close to the truth (medians 0.16 mm).
  ContourOptions options;
  options.min_seeing_views = 0;
  ExpectTheDefaultsConfineMore(options, 1.1, 0.5);
}

TEST(ContourPoints, FillOnlyWhereTheFusedPointsHaveAGap) {
  ContourOptions options;
  options.pixel_step = 4;
  options.fill_radius_voxels = 2;  // the default (a third of a voxel) keeps all but duplicates
  // "Fused" points: the truth surface densely, but for its upper part (z > 0.05 m).
  OrientedPoints fused;
  for (const glm::vec3& p : SampleSurface(SampleTruth(), 400000, 5)) {
    if (p.z > 0.05f) continue;
    fused.positions.push_back(p);
    fused.normals.push_back(glm::vec3(0, 0, 1));
    fused.support.push_back(1);
  }
  const ContourResult r = ContourPoints(SampleSilhouettes(), fused, kVoxel, options);
  ASSERT_GT(r.added, 200u);
  EXPECT_LT(r.added, r.confined / 2);
  size_t in_gap = 0;
  for (const glm::vec3& p : r.points.positions) in_gap += p.z > 0.05f - 2 * kVoxel;
  EXPECT_GT(double(in_gap), 0.95 * double(r.added));
}

TEST(ContourPoints, OptionsAreChecked) {
  ContourOptions options;
  options.pixel_step = 0;
  EXPECT_THROW(options.Check(), Error);
  options = ContourOptions();
  options.max_interval_voxels = 0;
  EXPECT_THROW(options.Check(), Error);
  options = ContourOptions();
  options.max_gap_voxels = -1;
  EXPECT_THROW(options.Check(), Error);
  options = ContourOptions();
  options.min_seeing_views = -1;
  EXPECT_THROW(options.Check(), Error);
  EXPECT_THROW(ContourPoints({}, OrientedPoints(), 0.0, ContourOptions()), Error);
}

}  // namespace
}  // namespace relume
