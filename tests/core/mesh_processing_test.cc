// The mesh stage's geometry tools on synthetic meshes: UV atlas validity, decimation,
// hole filling, component selection, trimming, smoothing, surface distance and the PLY round
// trip.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <random>

#include "relume/error.h"
#include "relume/mesh.h"
#include "relume/mesh_cleanup.h"
#include "relume/mesh_distance.h"
#include "relume/mesh_ply.h"
#include "relume/mesh_silhouette.h"
#include "relume/mesh_smoothing.h"
#include "relume/uv_atlas.h"
#include "test_paths.h"

namespace relume {
namespace {

// A UV sphere of radius r around c: closed, outward-facing.
Mesh Sphere(float r, glm::vec3 c = glm::vec3(0), int rings = 40, int segments = 80) {
  Mesh m;
  m.positions.push_back(c + glm::vec3(0, 0, r));
  for (int i = 1; i < rings; ++i) {
    const float th = float(M_PI) * i / rings;
    for (int j = 0; j < segments; ++j) {
      const float ph = 2 * float(M_PI) * j / segments;
      m.positions.push_back(c + r * glm::vec3(std::sin(th) * std::cos(ph),
                                              std::sin(th) * std::sin(ph), std::cos(th)));
    }
  }
  m.positions.push_back(c + glm::vec3(0, 0, -r));
  const uint32_t south = uint32_t(m.positions.size() - 1);
  auto at = [&](int i, int j) { return uint32_t(1 + (i - 1) * segments + (j % segments)); };
  for (int j = 0; j < segments; ++j) m.faces.push_back({0, at(1, j), at(1, j + 1)});
  for (int i = 1; i < rings - 1; ++i) {
    for (int j = 0; j < segments; ++j) {
      m.faces.push_back({at(i, j), at(i + 1, j), at(i + 1, j + 1)});
      m.faces.push_back({at(i, j), at(i + 1, j + 1), at(i, j + 1)});
    }
  }
  for (int j = 0; j < segments; ++j)
    m.faces.push_back({at(rings - 1, j), south, at(rings - 1, j + 1)});
  m.ComputeNormals();
  return m;
}

// Texels of a `res`² grid whose centre lies inside more than one UV triangle.
size_t OverlappingTexels(const Mesh& m, int res, size_t* flipped) {
  std::vector<uint8_t> cover(size_t(res) * res, 0);
  size_t overlaps = 0;
  *flipped = 0;
  for (size_t f = 0; f < m.faces.size(); ++f) {
    const glm::vec2 a = m.corner_uvs[3 * f] * float(res), b = m.corner_uvs[3 * f + 1] * float(res),
                    c = m.corner_uvs[3 * f + 2] * float(res);
    const float area = (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
    if (area <= 0) ++*flipped;
    const int x0 = std::max(0, int(std::floor(std::min({a.x, b.x, c.x})))),
              x1 = std::min(res - 1, int(std::ceil(std::max({a.x, b.x, c.x}))));
    const int y0 = std::max(0, int(std::floor(std::min({a.y, b.y, c.y})))),
              y1 = std::min(res - 1, int(std::ceil(std::max({a.y, b.y, c.y}))));
    for (int y = y0; y <= y1; ++y) {
      for (int x = x0; x <= x1; ++x) {
        const glm::vec2 p(x + 0.5f, y + 0.5f);
        auto edge = [](glm::vec2 u, glm::vec2 v, glm::vec2 q) {
          return (v.x - u.x) * (q.y - u.y) - (v.y - u.y) * (q.x - u.x);
        };
        const float e0 = edge(a, b, p), e1 = edge(b, c, p), e2 = edge(c, a, p);
        if ((e0 > 0 && e1 > 0 && e2 > 0) || (e0 < 0 && e1 < 0 && e2 < 0)) {
          if (cover[size_t(y) * res + x]++) ++overlaps;
        }
      }
    }
  }
  return overlaps;
}

TEST(UvAtlasTest, SphereAtlasIsValidAndOverlapFree) {
  Mesh m = Sphere(0.1f);
  const UvAtlasReport report = BuildUvAtlas(&m);
  ASSERT_EQ(m.corner_uvs.size(), 3 * m.faces.size());
  for (const glm::vec2& uv : m.corner_uvs) {
    ASSERT_TRUE(uv.x >= 0 && uv.x <= 1 && uv.y >= 0 && uv.y <= 1) << uv.x << " " << uv.y;
  }
  EXPECT_GE(report.charts, 4u);  // a sphere cannot be one planar projection
  EXPECT_LT(report.charts, 60u);
  EXPECT_GT(report.utilisation, 0.3);
  size_t flipped = 0;
  EXPECT_EQ(OverlappingTexels(m, 1024, &flipped), 0u);
  EXPECT_EQ(flipped, 0u);
}

TEST(UvAtlasTest, SampleMeshAtlasIsValidAndOverlapFree) {
  Mesh m = ReadMesh(testing::SampleShoot() / "truth" / "mesh.obj");
  m.corner_uvs.clear();
  m = DecimateMesh(m, 20000);
  const UvAtlasReport report = BuildUvAtlas(&m);
  ASSERT_EQ(m.corner_uvs.size(), 3 * m.faces.size());
  for (const glm::vec2& uv : m.corner_uvs)
    ASSERT_TRUE(uv.x >= 0 && uv.x <= 1 && uv.y >= 0 && uv.y <= 1);
  size_t flipped = 0;
  EXPECT_EQ(OverlappingTexels(m, 2048, &flipped), 0u);
  EXPECT_EQ(flipped, 0u);
  EXPECT_GT(report.utilisation, 0.2);
}

TEST(MeshCleanupTest, DecimationHitsTheFaceCountAndKeepsTheShape) {
  const Mesh sphere = Sphere(0.1f, glm::vec3(0), 80, 160);
  const Mesh small = DecimateMesh(sphere, 2000);
  EXPECT_LE(small.FaceCount(), 2000u);
  EXPECT_GE(small.FaceCount(), 1900u);
  EXPECT_EQ(CountBoundaryEdges(small), 0u);
  const ChamferResult d = MeasureChamfer(small, sphere, 20000);
  EXPECT_LT(d.chamfer, 0.001);  // < 1 mm on a 10 cm sphere
}

TEST(MeshCleanupTest, SmallHolesAreClosedLargeOnesReported) {
  Mesh m = Sphere(0.1f);
  // Cut the north cap (one ring: an 80-edge hole) and one single face (a 3-edge hole).
  std::vector<glm::uvec3> kept(m.faces.begin() + 80, m.faces.end());
  kept.erase(kept.begin() + 1000);
  m.faces = kept;
  m.ComputeNormals();
  ASSERT_GT(CountBoundaryEdges(m), 0u);
  size_t left = 0;
  Mesh a = m;
  EXPECT_EQ(FillSmallHoles(&a, 20, &left), 1u);
  EXPECT_EQ(left, 1u);
  Mesh b = m;
  EXPECT_EQ(FillSmallHoles(&b, 200, &left), 2u);
  EXPECT_EQ(left, 0u);
  EXPECT_EQ(CountBoundaryEdges(b), 0u);
  b.Check("filled sphere");
}

TEST(MeshCleanupTest, LargestComponentAndTrimming) {
  Mesh big = Sphere(0.1f), little = Sphere(0.02f, glm::vec3(0.5f, 0, 0));
  Mesh both = big;
  const uint32_t base = uint32_t(both.positions.size());
  both.positions.insert(both.positions.end(), little.positions.begin(), little.positions.end());
  for (glm::uvec3 f : little.faces) both.faces.push_back(f + base);
  both.ComputeNormals();
  size_t removed = 0;
  const Mesh kept = KeepLargestComponents(both, 0.1, &removed);
  EXPECT_EQ(kept.FaceCount(), big.FaceCount());
  EXPECT_EQ(removed, little.FaceCount());
  // The small sphere has 4 % of the big one's area: a lower ratio keeps it.
  EXPECT_EQ(KeepLargestComponents(both, 0.03, &removed).FaceCount(), both.FaceCount());
  EXPECT_EQ(removed, 0u);
  // Points only on the upper half: trimming keeps about half of the faces.
  std::vector<glm::vec3> points;
  for (const glm::vec3& p : SampleSurface(big, 20000)) {
    if (p.z > 0) points.push_back(p);
  }
  const Mesh trimmed = TrimFarFromPoints(big, points, 0.005, &removed);
  EXPECT_NEAR(double(trimmed.FaceCount()) / big.FaceCount(), 0.5, 0.1);
  for (const glm::vec3& p : trimmed.positions) EXPECT_GT(p.z, -0.02f);
  // A predicate keeps far faces it accepts (the visual hull's in a masked shoot): the lower
  // half's x > 0 side stays, about three quarters in all.
  const Mesh hull_kept =
      TrimFarFromPoints(big, points, 0.005, &removed,
                        [](const glm::vec3& c, const glm::vec3& n) { return c.x > 0 && n.x > 0; });
  EXPECT_NEAR(double(hull_kept.FaceCount()) / big.FaceCount(), 0.75, 0.1);
  EXPECT_NEAR(double(removed) / big.FaceCount(), 0.25, 0.1);
  for (const glm::vec3& p : hull_kept.positions) EXPECT_TRUE(p.z > -0.02f || p.x > -0.02f);
}

// `m` with every vertex moved along its radius from `c` by Gaussian noise of `sigma`.
Mesh RadialNoise(Mesh m, float sigma, uint32_t seed, glm::vec3 c = glm::vec3(0)) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> noise(0.0f, sigma);
  for (glm::vec3& p : m.positions) p += glm::normalize(p - c) * noise(rng);
  m.ComputeNormals();
  return m;
}

double MeanRadius(const Mesh& m) {
  double sum = 0;
  for (const glm::vec3& p : m.positions) sum += glm::length(p);
  return sum / double(m.positions.size());
}

TEST(MeshSmoothingTest, TaubinRemovesBumpsWithoutShrinking) {
  const float r = 0.1f;
  const Mesh sphere = Sphere(r, glm::vec3(0), 80, 160);
  const Mesh noisy = RadialNoise(sphere, 0.0004f, 7);  // 0.4 mm on a 10 cm sphere
  Mesh smooth = noisy;
  TaubinOptions options;
  options.iterations = 40;
  SmoothTaubin(&smooth, options);
  const ChamferResult before = MeasureChamfer(noisy, sphere, 20000);
  const ChamferResult after = MeasureChamfer(smooth, sphere, 20000);
  EXPECT_GT(before.normal_deg_a_to_b.mean, 3.0);
  EXPECT_LT(after.normal_deg_a_to_b.mean, 0.4 * before.normal_deg_a_to_b.mean);
  EXPECT_LT(after.a_to_b.mean, 0.6 * before.a_to_b.mean);
  // λ|μ does not shrink: the mean radius stays within 0.1 %; λ steps alone would shrink it.
  EXPECT_NEAR(MeanRadius(smooth), r, 1e-4);
  EXPECT_EQ(smooth.FaceCount(), noisy.FaceCount());
  options.iterations = 0;
  Mesh unchanged = noisy;
  SmoothTaubin(&unchanged, options);
  EXPECT_EQ(unchanged.positions, noisy.positions);
}

TEST(MeshSmoothingTest, BoundaryStaysAndBadOptionsAreRefused) {
  Mesh open = RadialNoise(Sphere(0.1f), 0.0005f, 3);
  open.faces.erase(open.faces.begin(), open.faces.begin() + 80);  // the north cap: a hole
  Mesh smooth = open;
  TaubinOptions options;
  options.iterations = 5;
  SmoothTaubin(&smooth, options);
  size_t moved = 0;
  for (size_t v = 1; v <= 80; ++v) {  // the first ring: now the hole's boundary
    EXPECT_EQ(smooth.positions[v], open.positions[v]);
  }
  for (size_t v = 81; v < open.positions.size() - 1; ++v) {
    moved += smooth.positions[v] != open.positions[v];
  }
  EXPECT_GT(moved, open.positions.size() / 2);
  options.mu = -0.4f;  // |μ| < λ shrinks: refused
  EXPECT_THROW(SmoothTaubin(&smooth, options), Error);
  options = TaubinOptions{};
  options.iterations = -1;
  EXPECT_THROW(SmoothTaubin(&smooth, options), Error);
}

// A grid folded along x = 0 into two planes at a right angle (z = |x|), `n` cells a side.
Mesh Fold(int n, float size) {
  Mesh m;
  for (int j = 0; j <= n; ++j) {
    for (int i = 0; i <= n; ++i) {
      const float x = size * (float(i) / float(n) - 0.5f), y = size * float(j) / float(n);
      m.positions.emplace_back(x, y, std::abs(x));
    }
  }
  auto at = [&](int i, int j) { return uint32_t(j * (n + 1) + i); };
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) {
      m.faces.push_back({at(i, j), at(i + 1, j + 1), at(i + 1, j)});
      m.faces.push_back({at(i, j), at(i, j + 1), at(i + 1, j + 1)});
    }
  }
  m.ComputeNormals();
  return m;
}

TEST(MeshSmoothingTest, BilateralFilterSmoothsBumpsAndKeepsCreases) {
  const Mesh sphere = Sphere(0.1f, glm::vec3(0), 40, 80);
  const Mesh noisy = RadialNoise(sphere, 0.0004f, 11);
  Mesh filtered = noisy;
  BilateralNormalOptions options;
  options.normal_iterations = 5;
  options.sigma_r = 0.2f;
  FilterNormalsBilateral(&filtered, options);
  const double before = MeasureChamfer(noisy, sphere, 20000).normal_deg_a_to_b.mean;
  const double after = MeasureChamfer(filtered, sphere, 20000).normal_deg_a_to_b.mean;
  EXPECT_LT(after, 0.6 * before) << before << " -> " << after;
  // A right-angled crease: its two sides' normals differ by 1.41 ≫ σ_r, so the filter keeps
  // them apart and the crease stays where it is; Taubin's smoothing rounds it off.
  const Mesh fold = Fold(20, 0.1f);
  Mesh bilateral = fold, taubin = fold;
  FilterNormalsBilateral(&bilateral, options);
  TaubinOptions smoothing;
  smoothing.iterations = 10;
  SmoothTaubin(&taubin, smoothing);
  const uint32_t crease = 10 * 21 + 10;  // (i, j) = (10, 10): on x = 0, inside the grid
  ASSERT_NEAR(fold.positions[crease].x, 0.0f, 1e-7f);
  EXPECT_LT(glm::length(bilateral.positions[crease] - fold.positions[crease]), 1e-6f);
  EXPECT_GT(glm::length(taubin.positions[crease] - fold.positions[crease]), 5e-4f);
  options.sigma_r = 0;
  EXPECT_THROW(FilterNormalsBilateral(&filtered, options), Error);
}

// Views of a sphere of radius r at the origin from 24 cameras 0.6 m away (three rings), with
// the masks it casts: a pixel is inside when the ray through its centre meets the sphere.
std::vector<SilhouetteView> SphereSilhouettes(double r) {
  std::vector<SilhouetteView> views;
  for (int ring = -1; ring <= 1; ++ring) {
    for (int k = 0; k < 8; ++k) {
      const double elevation = ring * M_PI / 6, azimuth = 2 * M_PI * (k + 0.5 * ring) / 8;
      const glm::dvec3 centre =
          0.6 * glm::dvec3(std::cos(elevation) * std::cos(azimuth),
                           std::cos(elevation) * std::sin(azimuth), std::sin(elevation));
      const glm::dvec3 z = glm::normalize(-centre);
      const glm::dvec3 x = glm::normalize(glm::cross(z, glm::dvec3(0, 0, 1)));
      const glm::dvec3 y = glm::cross(z, x);
      SilhouetteView v;
      v.camera.intrinsics = {320, 240, 400, 400, 160, 120};
      v.camera.R = glm::transpose(glm::dmat3(x, y, z));  // rows: the camera's axes
      v.camera.t = -(v.camera.R * centre);
      v.inside.resize(320 * 240);
      for (int py = 0; py < 240; ++py) {
        for (int px = 0; px < 320; ++px) {
          const glm::dvec3 d = v.camera.PixelRay({px + 0.5, py + 0.5});
          const double along = -glm::dot(centre, d);  // closest approach to the origin
          v.inside[py * 320 + px] = glm::length(centre + along * d) < r;
        }
      }
      views.push_back(std::move(v));
    }
  }
  return views;
}

TEST(MeshSilhouetteTest, AShrunkSphereGrowsBackToItsMasks) {
  const double r = 0.1;
  const std::vector<SilhouetteView> views = SphereSilhouettes(r);
  const SilhouetteAgreement exact =
      MeasureSilhouettes(Sphere(float(r), glm::vec3(0), 80, 160), views, 1);
  EXPECT_LT(exact.missed, 0.005);
  EXPECT_LT(exact.extra, 0.005);
  Mesh small = Sphere(float(0.98 * r), glm::vec3(0), 80, 160);  // 2 mm inside: ~1.3 px
  const SilhouetteAgreement before = MeasureSilhouettes(small, views, 1);
  EXPECT_GT(before.missed, 0.02);
  SilhouetteFitOptions options;
  options.iterations = 5;
  const SilhouetteFitReport report = FitToSilhouettes(&small, views, options);
  EXPECT_GT(report.contour_vertices, small.positions.size() / 10);
  EXPECT_GT(report.mean_offset_px, 0.8);
  const SilhouetteAgreement after = MeasureSilhouettes(small, views, 1);
  EXPECT_LT(after.missed, 0.25 * before.missed);
  EXPECT_LT(after.extra, 0.01);
  EXPECT_NEAR(MeanRadius(small), r, 0.005 * r);
  options.grazing_deg = 60;
  EXPECT_THROW(FitToSilhouettes(&small, views, options), Error);
}

TEST(MeshSilhouetteTest, ASphereOnItsMasksStaysThere) {
  // Vertices near a contour but not outermost on it project inside the silhouette: measured
  // from the vertices, ten iterations grew this sphere by 0.29 % and 0.44 % of its masks' area.
  const double r = 0.1;
  const std::vector<SilhouetteView> views = SphereSilhouettes(r);
  Mesh sphere = Sphere(float(r), glm::vec3(0), 80, 160);
  SilhouetteFitOptions options;
  options.iterations = 10;
  FitToSilhouettes(&sphere, views, options);
  EXPECT_NEAR(MeanRadius(sphere), r, 2e-4 * r);
  const SilhouetteAgreement after = MeasureSilhouettes(sphere, views, 1);
  EXPECT_LT(after.missed, 1e-4);
  EXPECT_LT(after.extra, 1e-4);
}

// The largest difference in distance from the origin between the two ends of an edge.
double LargestRadialStep(const Mesh& m) {
  double step = 0;
  for (const auto& f : m.faces) {
    for (int k = 0; k < 3; ++k) {
      step = std::max(step, double(std::abs(glm::length(m.positions[f[k]]) -
                                            glm::length(m.positions[f[(k + 1) % 3]]))));
    }
  }
  return step;
}

TEST(MeshSilhouetteTest, AFalloffEndsTheMovedBandWithoutAStep) {
  // One view sees the shrunk sphere's contour: the band about that great circle moves out,
  // and the rest of the sphere, which no view's contour touches, stays.
  const double r = 0.1;
  const std::vector<SilhouetteView> views = {SphereSilhouettes(r)[8]};
  const Mesh small = Sphere(float(0.98 * r), glm::vec3(0), 80, 160);
  SilhouetteFitOptions options;
  options.iterations = 5;
  options.falloff_rings = 0;
  Mesh plateau = small, smooth = small;
  FitToSilhouettes(&plateau, views, options);
  options.falloff_rings = 4;
  FitToSilhouettes(&smooth, views, options);
  const double before = MeasureSilhouettes(small, views, 1).missed;
  EXPECT_LT(MeasureSilhouettes(plateau, views, 1).missed, 0.25 * before);
  EXPECT_LT(MeasureSilhouettes(smooth, views, 1).missed, 0.25 * before);
  // The plateau ends in a step of millimetres from one ring to the next (3.4 mm here).
  EXPECT_GT(LargestRadialStep(plateau), 0.001);
  EXPECT_LT(LargestRadialStep(smooth), 0.5 * LargestRadialStep(plateau));
  options.falloff_rings = -1;
  EXPECT_THROW(FitToSilhouettes(&smooth, views, options), Error);
}

TEST(MeshDistanceTest, ConcentricSpheresAreTheirRadiusGapApart) {
  const Mesh a = Sphere(0.1f, glm::vec3(0), 60, 120), b = Sphere(0.102f, glm::vec3(0), 60, 120);
  const ChamferResult r = MeasureChamfer(a, b, 20000);
  EXPECT_NEAR(r.a_to_b.mean, 0.002, 0.0002);
  EXPECT_NEAR(r.b_to_a.median, 0.002, 0.0002);
  EXPECT_NEAR(r.chamfer, 0.002, 0.0002);
  EXPECT_LT(MeasureChamfer(a, a, 5000).chamfer, 1e-6);
  // Concentric spheres share their normals along every radius.
  EXPECT_LT(r.normal_deg_a_to_b.mean, 0.5);
  EXPECT_LT(r.normal_deg_b_to_a.p95, 1.0);
}

TEST(MeshPlyTest, RoundTripKeepsFacesAndUvs) {
  Mesh m = Sphere(0.1f, glm::vec3(0), 10, 20);
  BuildUvAtlas(&m);
  const auto dir = testing::TempDir("mesh_ply");
  WriteMeshPly(dir / "m.ply", m);
  const Mesh r = ReadMesh(dir / "m.ply");
  ASSERT_EQ(r.FaceCount(), m.FaceCount());
  ASSERT_TRUE(r.HasUVs());
  for (size_t c = 0; c < m.corner_uvs.size(); ++c) {
    EXPECT_NEAR(r.corner_uvs[c].x, m.corner_uvs[c].x, 1e-6f);
    EXPECT_NEAR(r.corner_uvs[c].y, m.corner_uvs[c].y, 1e-6f);
    const glm::vec3 p = m.positions[m.faces[c / 3][c % 3]], q = r.positions[r.faces[c / 3][c % 3]];
    EXPECT_LT(glm::length(p - q), 1e-7f);
  }
}

TEST(MeshSilhouetteTest, ALumpySurfaceIsSmoothedBeforeItIsFitted) {
  // Stereo's bumps (0.8 mm here) on a surface 1.5 % small: fitted as they are, the outermost
  // bumps meet the masks' edges and the valleys between them stay inside.
  const double r = 0.1;
  const std::vector<SilhouetteView> views = SphereSilhouettes(r);
  const Mesh exact = Sphere(float(r), glm::vec3(0), 80, 160);
  const Mesh small = Sphere(float(0.985 * r), glm::vec3(0), 80, 160);
  const Mesh lumpy = RadialNoise(small, 0.0008f, 11);
  SurfaceRefinementOptions options;
  options.smooth_before_fit = false;
  Mesh fitted_lumpy = lumpy;
  RefineSurface(&fitted_lumpy, views, options);
  options.smooth_before_fit = true;
  Mesh fitted_smooth = lumpy;
  const SilhouetteFitReport report = RefineSurface(&fitted_smooth, views, options);
  EXPECT_GT(report.contour_vertices, lumpy.positions.size() / 10);
  EXPECT_LT(MeanRadius(fitted_lumpy), 0.995 * r);
  EXPECT_NEAR(MeanRadius(fitted_smooth), r, 0.002 * r);
  const double chamfer_lumpy = MeasureChamfer(fitted_lumpy, exact, 20000).chamfer;
  EXPECT_LT(MeasureChamfer(fitted_smooth, exact, 20000).chamfer, 0.3 * chamfer_lumpy);
  EXPECT_LT(MeasureSilhouettes(fitted_smooth, views, 1).missed, 0.003);
  // Without views (no masks) it only smooths.
  Mesh smoothed = lumpy;
  EXPECT_EQ(RefineSurface(&smoothed, {}, options).contour_vertices, 0u);
  EXPECT_LT(MeasureChamfer(smoothed, small, 20000).normal_deg_a_to_b.mean,
            0.5 * MeasureChamfer(lumpy, small, 20000).normal_deg_a_to_b.mean);
  options.smoothing.iterations = -1;
  EXPECT_THROW(RefineSurface(&smoothed, views, options), Error);
}

}  // namespace
}  // namespace relume
