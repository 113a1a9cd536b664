// Multi-view stereo on the sample shoot: PatchMatch depths against the truth mesh's depth
// (rendered with Embree through the same pinhole), and fusion's consistency filter.
#include <gtest/gtest.h>

#include <algorithm>

#include "relume/camera.h"
#include "relume/mesh.h"
#include "relume/mvs_fusion.h"
#include "relume/mvs_patchmatch.h"
#include "relume/mvs_views.h"
#include "relume/raycast.h"
#include "relume/shoot.h"
#include "test_paths.h"

namespace relume {
namespace {

struct Fixture {
  std::vector<MvsView> views;
  Mesh truth;
};

const Fixture& Sample() {
  static const Fixture f = [] {
    Fixture x;
    const auto root = testing::SampleShoot();
    const Shoot shoot = LoadShoot(root / "shoot");
    const CameraSet cameras = ReadCamerasJson(root / "truth" / "cameras.json");
    MvsViewOptions o;
    o.max_image_size = 320;
    x.views = LoadMvsViews(shoot, cameras, {}, o);
    x.truth = ReadMesh(root / "truth" / "mesh.obj");
    return x;
  }();
  return f;
}

// Camera depth of the truth surface at every pixel centre of a view (0 = background).
std::vector<float> TruthDepth(const MvsView& v, const RayScene& scene) {
  std::vector<float> depth(size_t(v.width) * v.height, 0.0f);
  const glm::dvec3 c = v.Center();
  for (int y = 0; y < v.height; ++y) {
    for (int x = 0; x < v.width; ++x) {
      const glm::dvec3 cam = v.Unproject(x + 0.5, y + 0.5, 1.0);
      const glm::dvec3 dir = glm::normalize(glm::transpose(v.R) * cam);
      const RayHit hit = scene.Intersect(glm::vec3(c), glm::vec3(dir));
      if (hit.hit) depth[size_t(y) * v.width + x] = float(hit.distance / glm::length(cam));
    }
  }
  return depth;
}

TEST(MvsTest, ViewsHaveNeighboursMasksAndADepthRangeAroundTheObject) {
  const auto& views = Sample().views;
  ASSERT_EQ(views.size(), 64u);
  const RayScene scene(Sample().truth);
  for (const MvsView& v : views) {
    EXPECT_EQ(std::max(v.width, v.height), 320);
    EXPECT_FALSE(v.mask.empty());
    EXPECT_GE(v.neighbours.size(), 3u) << v.name;
  }
  const std::vector<float> truth = TruthDepth(views[5], scene);
  for (float d : truth) {
    if (d > 0) {
      EXPECT_GT(d, views[5].depth_min);
      EXPECT_LT(d, views[5].depth_max);
    }
  }
}

TEST(MvsTest, PatchMatchDepthsMatchTheTruthSurface) {
  const auto& views = Sample().views;
  const RayScene scene(Sample().truth);
  for (size_t ref : {size_t(5), size_t(40)}) {
    const DepthNormalMap map = PatchMatchView(views, ref, PatchMatchOptions{});
    const std::vector<float> truth = TruthDepth(views[ref], scene);
    size_t object = 0, valid = 0, close = 0;
    std::vector<float> rel;
    for (size_t i = 0; i < truth.size(); ++i) {
      if (truth[i] <= 0) continue;
      ++object;
      if (map.depth[i] <= 0) continue;
      ++valid;
      const float e = std::abs(map.depth[i] - truth[i]) / truth[i];
      rel.push_back(e);
      if (e < 0.005f) ++close;
    }
    ASSERT_GT(object, 1000u);
    std::nth_element(rel.begin(), rel.begin() + rel.size() / 2, rel.end());
    std::vector<float> signed_err;
    for (size_t i = 0; i < truth.size(); ++i) {
      if (truth[i] > 0 && map.depth[i] > 0)
        signed_err.push_back((map.depth[i] - truth[i]) / truth[i]);
    }
    std::nth_element(signed_err.begin(), signed_err.begin() + signed_err.size() / 2,
                     signed_err.end());
    // A pixel here covers ~1.4 mm at 0.7 m (0.2 % of the depth); the 9-pixel window's planar
    // fit over the curved surface costs about 0.1 % at this size (0.015 % at 800 pixels).
    EXPECT_LT(rel[rel.size() / 2], 0.003f) << "view " << ref;
    EXPECT_LT(std::abs(signed_err[signed_err.size() / 2]), 0.0015f) << "view " << ref;
    EXPECT_GT(double(valid) / object, 0.9) << "view " << ref;
    EXPECT_GT(double(close) / object, 0.5) << "view " << ref;
  }
}

TEST(MvsTest, FusionKeepsConsistentPointsOnTheSurface) {
  const auto& all = Sample().views;
  // Views 0..7 of the sample and their mutual neighbours only.
  std::vector<MvsView> views(all.begin(), all.begin() + 8);
  for (MvsView& v : views) {
    std::vector<int> kept;
    for (int j : v.neighbours) {
      if (j < 8) kept.push_back(j);
    }
    v.neighbours = kept;
  }
  std::vector<DepthNormalMap> maps;
  for (size_t i = 0; i < views.size(); ++i) maps.push_back(PatchMatchView(views, i, {}));
  FusionOptions o;
  o.min_consistent = 1;
  const FusionResult fused = FuseDepthMaps(views, maps, o);
  ASSERT_GT(fused.points.size(), 2000u);
  const RayScene scene(Sample().truth);
  // Fused points lie within ~2 pixel footprints (3 mm) of the truth surface, probed along
  // their normal both ways.
  size_t near = 0;
  for (size_t i = 0; i < fused.points.size(); ++i) {
    const glm::vec3 p = fused.points.positions[i], n = fused.points.normals[i];
    const RayHit a = scene.Intersect(p + 0.01f * n, -n, 0, 0.02f);
    if (a.hit && std::abs(a.distance - 0.01f) < 0.003f) ++near;
  }
  EXPECT_GT(double(near) / fused.points.size(), 0.9);

  // An object region around the upper half of the object keeps exactly the points inside it.
  glm::vec3 lo(1e9f), hi(-1e9f);
  for (const glm::vec3& p : fused.points.positions) {
    lo = glm::min(lo, p);
    hi = glm::max(hi, p);
  }
  const float mid_z = 0.5f * (lo.z + hi.z);
  std::vector<glm::dvec3> corners;
  for (int i = 0; i < 8; ++i) {
    corners.emplace_back(i & 1 ? hi.x + 0.01 : lo.x - 0.01, i & 2 ? hi.y + 0.01 : lo.y - 0.01,
                         i & 4 ? hi.z + 0.01 : mid_z);
  }
  o.region = ObjectRegion::AroundCameras(corners, 0.0);
  const FusionResult upper = FuseDepthMaps(views, maps, o);
  EXPECT_GT(upper.outside_region, fused.points.size() / 5);
  EXPECT_EQ(upper.points.size() + upper.outside_region, fused.points.size());
  // The k-DOP bounds the box's bottom face a little loosely (its directions are not the axes).
  const float low_z = lo.z + 0.25f * (hi.z - lo.z);
  size_t above = 0;
  for (const glm::vec3& p : fused.points.positions) above += p.z > mid_z;
  EXPECT_GE(upper.points.size(), above);
  for (const glm::vec3& p : upper.points.positions) EXPECT_GT(p.z, low_z);
}

}  // namespace
}  // namespace relume
