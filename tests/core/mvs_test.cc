// Multi-view stereo on the sample shoot: PatchMatch depths against the truth mesh's depth
// (rendered with Embree through the same pinhole), and fusion's consistency filter.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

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
  o.min_visible_fraction = 0;  // counted exactly below; the visibility check has its own test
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

// The stereo view of a 480 x 320 pinhole camera at `centre` looking at `target` (up +z),
// focal `f` px.
MvsView ViewLookingAt(const glm::dvec3& centre, const glm::dvec3& target, double f) {
  Intrinsics k;
  k.width = 480;
  k.height = 320;
  k.fx = k.fy = f;
  k.cx = 240;
  k.cy = 160;
  const Camera camera = LookAt(centre, target, {0, 0, 1}, k);
  MvsView v;
  v.width = k.width;
  v.height = k.height;
  v.fx = k.fx;
  v.fy = k.fy;
  v.cx = k.cx;
  v.cy = k.cy;
  v.R = camera.R;
  v.t = camera.t;
  return v;
}

bool SeesPoint(const MvsView& v, const glm::dvec3& X) {
  glm::dvec2 px;
  double z;
  return v.Project(X, &px, &z);
}

TEST(MvsTest, CloseUpsPairWithViewsThatSeeWhatTheyShow) {
  // A large object's walk-around (24 wide views 2 m from its centre) and, like the Rodin's
  // close-ups of its shins, 16 close views 0.3 m from a thin part 0.9 m off the centre, each
  // aimed at another point along it: their optical axes seldom cross one another's.
  std::vector<MvsView> views;
  std::vector<double> depths;
  for (int i = 0; i < 24; ++i) {
    const double a = 2 * M_PI * i / 24;
    views.push_back(ViewLookingAt({2 * std::cos(a), 2 * std::sin(a), 0.3}, {0, 0, 0}, 400));
    depths.push_back(2.0);
  }
  std::vector<glm::dvec3> aims;
  for (int i = 0; i < 16; ++i) {
    const double a = -1.0 + 2.0 * (i % 8) / 7, e = i < 8 ? 0.1 : 0.5;  // azimuth, elevation
    const glm::dvec3 aim(0.9, 0.3 * std::sin(3.0 * i), 0);
    const glm::dvec3 dir(std::cos(e) * std::cos(a), std::cos(e) * std::sin(a), std::sin(e));
    views.push_back(ViewLookingAt(aim + 0.3 * dir, aim, 400));
    depths.push_back(0.3);
    aims.push_back(aim);
  }
  const MvsViewOptions o;
  ChooseNeighbours(views, depths, o);
  for (size_t i = 24; i < views.size(); ++i) {
    const glm::dvec3 X = aims[i - 24];
    ASSERT_GE(views[i].neighbours.size(), 3u) << "close-up " << i;
    // PatchMatch's cost is the mean of the best 3 neighbours' (PatchMatchOptions::best_k).
    int seeing = 0;
    for (int j : views[i].neighbours) {
      const MvsView& n = views[size_t(j)];
      seeing += SeesPoint(n, X);
      // At the point it shows, not where the two optical axes pass each other.
      const glm::dvec3 di = glm::normalize(X - views[i].Center()),
                       dj = glm::normalize(X - n.Center());
      const double angle = std::acos(std::clamp(glm::dot(di, dj), -1.0, 1.0)) * 180 / M_PI;
      EXPECT_LE(angle, o.max_angle_deg) << "close-up " << i << ", neighbour " << j;
    }
    EXPECT_GE(seeing, 3) << "close-up " << i;
  }
  for (size_t i = 0; i < 24; ++i) {
    ASSERT_GE(views[i].neighbours.size(), 3u) << "wide view " << i;
    int seeing = 0;
    for (int j : views[i].neighbours) seeing += SeesPoint(views[size_t(j)], glm::dvec3(0.0));
    EXPECT_GE(seeing, 3) << "wide view " << i;
  }
}

// A surface sampled densely, plus a sparse phantom layer 1 cm inside it (what polished metal's
// mirrored surroundings fuse into): from the sample's 64 views all around, the surface is the
// front-most in most of the views facing it, the phantom in almost none.
TEST(MvsTest, VisibilityTellsPointsBehindTheSurfaceFromTheSurface) {
  const auto& views = Sample().views;
  const Mesh& truth = Sample().truth;
  double area = 0;
  for (size_t f = 0; f < truth.FaceCount(); ++f) {
    const glm::uvec3 t = truth.faces[f];
    area += 0.5 * glm::length(glm::cross(truth.positions[t.y] - truth.positions[t.x],
                                         truth.positions[t.z] - truth.positions[t.x]));
  }
  const double spacing = std::sqrt(area / 100000);
  OrientedPoints surface, phantom;
  uint64_t state = 1;
  auto uniform = [&state] {
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    return float((state >> 40) * (1.0 / (1ull << 24)));
  };
  double carry = 0;
  for (size_t f = 0; f < truth.FaceCount(); ++f) {
    const glm::uvec3 t = truth.faces[f];
    const glm::vec3 a = truth.positions[t.x], b = truth.positions[t.y], c = truth.positions[t.z];
    carry += 0.5 * glm::length(glm::cross(b - a, c - a)) / (spacing * spacing);
    for (; carry >= 1; carry -= 1) {
      float u = uniform(), v = uniform();
      if (u + v > 1) u = 1 - u, v = 1 - v;
      surface.positions.push_back(a + u * (b - a) + v * (c - a));
      surface.normals.push_back(truth.FaceNormal(f));
    }
  }
  for (size_t i = 0; i < surface.size(); i += 50) {
    phantom.positions.push_back(surface.positions[i] - 0.01f * surface.normals[i]);
    phantom.normals.push_back(surface.normals[i]);
  }
  OrientedPoints all = surface;
  all.positions.insert(all.positions.end(), phantom.positions.begin(), phantom.positions.end());
  all.normals.insert(all.normals.end(), phantom.normals.begin(), phantom.normals.end());
  // Fusion's voxel: a pixel's footprint on the object.
  glm::vec3 lo, hi;
  ASSERT_TRUE(truth.Bounds(&lo, &hi));
  const double voxel = glm::length(views[0].Center() - glm::dvec3(0.5f * (lo + hi))) / views[0].fx;
  const FusionOptions defaults;
  const std::vector<PointVisibility> seen = CountVisibleViews(
      views, all, voxel, defaults.visibility_tolerance_voxels * voxel, defaults.max_view_angle_deg);
  ASSERT_EQ(seen.size(), all.size());
  auto passes = [&](size_t i) {
    return seen[i].visible > 0 && seen[i].visible >= defaults.min_visible_fraction * seen[i].facing;
  };
  size_t surface_kept = 0, phantom_kept = 0;
  for (size_t i = 0; i < surface.size(); ++i) {
    EXPECT_LE(seen[i].visible, seen[i].facing);
    surface_kept += passes(i);
  }
  for (size_t i = surface.size(); i < all.size(); ++i) phantom_kept += passes(i);
  EXPECT_GT(double(surface_kept) / surface.size(), 0.9);
  EXPECT_LT(double(phantom_kept) / phantom.size(), 0.1);
  std::printf("kept %.3f of the surface, %.3f of the phantom\n",
              double(surface_kept) / surface.size(), double(phantom_kept) / phantom.size());
}

TEST(MvsTest, AFarObliqueViewDoesNotHideASurfaceBehindItself) {
  // A flat patch sampled at the voxel, seen from views whose pixel is 3 voxels wide (the
  // Rodin's full-length views beside its close-ups), up to 55 degrees from its normal: its
  // own splats must not count as a surface in front of it.
  const double voxel = 0.005;
  OrientedPoints plane;
  for (int i = -100; i <= 100; ++i) {
    for (int j = -100; j <= 100; ++j) {
      plane.positions.emplace_back(float(i * voxel), float(j * voxel), 0.0f);
      plane.normals.emplace_back(0.0f, 0.0f, 1.0f);
    }
  }
  std::vector<MvsView> views;
  for (double deg : {0.0, 30.0, 45.0, 55.0}) {
    const double a = deg * M_PI / 180;
    // Up must not be the viewing direction: look along a slightly tilted axis at 0 degrees.
    views.push_back(ViewLookingAt({6 * std::sin(a) + 0.01, 0.01, 6 * std::cos(a)}, {0, 0, 0}, 400));
  }
  const FusionOptions defaults;
  const std::vector<PointVisibility> seen =
      CountVisibleViews(views, plane, voxel, defaults.visibility_tolerance_voxels * voxel,
                        defaults.max_view_angle_deg);
  size_t faced = 0, hidden = 0, dropped = 0;
  for (const PointVisibility& p : seen) {
    faced += size_t(p.facing);
    hidden += size_t(p.facing - p.visible);
    dropped += p.visible < defaults.min_visible_fraction * p.facing;
  }
  EXPECT_EQ(faced, 4 * plane.size());
  EXPECT_LT(double(hidden) / double(faced), 0.05);
  EXPECT_EQ(dropped, 0u);
}

}  // namespace
}  // namespace relume
