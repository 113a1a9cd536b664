// The mesh stage's geometry tools on synthetic meshes: UV atlas validity, decimation,
// hole filling, component selection, trimming, surface distance and the PLY round trip.
#include <gtest/gtest.h>

#include <cmath>
#include <map>

#include "relume/mesh.h"
#include "relume/mesh_cleanup.h"
#include "relume/mesh_distance.h"
#include "relume/mesh_ply.h"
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

}  // namespace
}  // namespace relume
