#include "relume/raycast.h"

#include <gtest/gtest.h>

#include <atomic>
#include <thread>
#include <vector>

#include "relume/error.h"

namespace relume {
namespace {

// Axis-aligned cube [0,1]^3, outward-facing triangles.
Mesh UnitCube() {
  Mesh mesh;
  for (int i = 0; i < 8; ++i) mesh.positions.emplace_back(i & 1, (i >> 1) & 1, (i >> 2) & 1);
  const unsigned quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                                {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& q : quads) {
    mesh.faces.emplace_back(q[0], q[1], q[2]);
    mesh.faces.emplace_back(q[0], q[2], q[3]);
  }
  mesh.ComputeNormals();
  return mesh;
}

TEST(RayCastTest, TriangleHitDistanceAndBarycentrics) {
  Mesh mesh;
  mesh.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  mesh.faces = {{0, 1, 2}};
  mesh.ComputeNormals();
  const RayScene scene(mesh);
  const RayHit hit = scene.Intersect({0.2f, 0.3f, 2.0f}, {0, 0, -1});
  ASSERT_TRUE(hit.hit);
  EXPECT_EQ(hit.face, 0u);
  EXPECT_NEAR(hit.distance, 2.0f, 1e-6f);
  EXPECT_NEAR(hit.u, 0.2f, 1e-6f);
  EXPECT_NEAR(hit.v, 0.3f, 1e-6f);
  const glm::vec3 p = mesh.PositionAt(hit.face, hit.u, hit.v);
  EXPECT_NEAR(glm::distance(p, glm::vec3(0.2f, 0.3f, 0.0f)), 0.0f, 1e-6f);
  EXPECT_FALSE(scene.Intersect({0.8f, 0.8f, 2.0f}, {0, 0, -1}).hit);              // outside
  EXPECT_FALSE(scene.Intersect({0.2f, 0.3f, 2.0f}, {0, 0, 1}).hit);               // pointing away
  EXPECT_FALSE(scene.Intersect({0.2f, 0.3f, 2.0f}, {0, 0, -1}, 0.0f, 1.5f).hit);  // too short
}

TEST(RayCastTest, CubeFirstHitAndOcclusion) {
  const Mesh mesh = UnitCube();
  const RayScene scene(mesh);
  EXPECT_NEAR(scene.Epsilon(), 1e-5f * std::sqrt(3.0f), 1e-9f);
  const RayHit hit = scene.Intersect({0.5f, 0.25f, -3.0f}, {0, 0, 1});
  ASSERT_TRUE(hit.hit);
  EXPECT_NEAR(hit.distance, 3.0f, 1e-5f);
  EXPECT_NEAR(glm::distance(mesh.PositionAt(hit.face, hit.u, hit.v), glm::vec3(0.5f, 0.25f, 0)),
              0.0f, 1e-5f);
  EXPECT_NEAR(mesh.FaceNormal(hit.face).z, -1.0f, 1e-6f);
  // From inside, the far wall is hit.
  EXPECT_NEAR(scene.Intersect({0.5f, 0.5f, 0.5f}, {1, 0, 0}).distance, 0.5f, 1e-6f);
  EXPECT_TRUE(scene.Occluded({0.5f, 0.5f, -1.0f}, {0, 0, 1}, 0.0f, 10.0f));
  EXPECT_FALSE(scene.Occluded({0.5f, 0.5f, -1.0f}, {0, 0, 1}, 0.0f, 0.9f));
  EXPECT_FALSE(scene.Occluded({2.0f, 0.5f, -1.0f}, {0, 0, 1}, 0.0f, 10.0f));
}

TEST(RayCastTest, VisibleFromTheSurface) {
  const Mesh mesh = UnitCube();
  const RayScene scene(mesh);
  const glm::vec3 top(0.5f, 0.5f, 1.0f), up(0, 0, 1);
  EXPECT_TRUE(scene.Visible(top, up, {0.5f, 0.5f, 5.0f}));
  EXPECT_TRUE(scene.Visible(top, up, {3.0f, -2.0f, 1.5f}));
  EXPECT_FALSE(scene.Visible(top, up, {0.5f, 0.5f, -5.0f}));  // behind the surface
  // A second cube stacked 1 above the first blocks the view straight up from the top face.
  Mesh two = UnitCube();
  const size_t n = two.positions.size();
  for (size_t i = 0; i < n; ++i) two.positions.push_back(two.positions[i] + glm::vec3(0, 0, 2));
  for (size_t f = 0, count = two.faces.size(); f < count; ++f) {
    two.faces.push_back(two.faces[f] + glm::uvec3(n));
  }
  two.ComputeNormals();
  const RayScene stacked(two);
  EXPECT_FALSE(stacked.Visible(top, up, {0.5f, 0.5f, 5.0f}));  // the upper cube blocks it
  EXPECT_TRUE(stacked.Visible(top, up, {5.0f, 0.5f, 1.5f}));   // the gap between them is free
  // A target exactly on another surface still counts as visible (t_far stops short).
  EXPECT_TRUE(stacked.Visible(top, up, {0.5f, 0.5f, 2.0f}));
}

TEST(RayCastTest, ConcurrentQueriesAgree) {
  const RayScene scene(UnitCube());
  std::atomic<int> wrong{0};
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t) {
    threads.emplace_back([&, t] {
      for (int i = 0; i < 2000; ++i) {
        const float x = 0.05f + 0.9f * float((i * 7 + t) % 100) / 100.0f;
        const RayHit hit = scene.Intersect({x, 0.5f, 4.0f}, {0, 0, -1});
        if (!hit.hit || std::abs(hit.distance - 3.0f) > 1e-5f) ++wrong;
      }
    });
  }
  for (auto& thread : threads) thread.join();
  EXPECT_EQ(wrong.load(), 0);
}

TEST(RayCastTest, BadMeshIsAnError) {
  Mesh mesh;
  mesh.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  mesh.faces = {{0, 1, 7}};
  EXPECT_THROW(RayScene scene(mesh), Error);
  const RayScene empty{Mesh{}};
  EXPECT_FALSE(empty.Intersect({0, 0, 0}, {0, 0, 1}).hit);
}

}  // namespace
}  // namespace relume
