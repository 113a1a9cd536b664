// Tangent space for glTF normal maps: tangent direction and handedness from the UVs (also on
// mirrored UVs), and world normals that survive the round trip through the texture encoding.
#include "relume/tangent_space.h"

#include <gtest/gtest.h>

namespace relume {
namespace {

// A 1 m x 1 m quad in z = 0 covering uv [0.25, 0.75]^2; `mirror` flips u (x -> 1 - u).
struct Quad {
  Mesh mesh;
  IndexedMesh indexed;
};

Quad MakeQuad(bool mirror) {
  Quad q;
  q.mesh.positions = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  q.mesh.faces = {{0, 1, 2}, {0, 2, 3}};
  for (const glm::vec3& p : q.mesh.positions) {
    const float u = mirror ? 1.0f - p.x : p.x;
    q.indexed.positions.push_back(p);
    q.indexed.normals.push_back({0, 0, 1});
    q.indexed.uvs.push_back(glm::vec2(0.25f + 0.5f * u, 0.25f + 0.5f * p.y));
  }
  q.indexed.indices = {0, 1, 2, 0, 2, 3};
  for (const glm::uvec3& f : q.mesh.faces) {
    for (int k = 0; k < 3; ++k) q.mesh.corner_uvs.push_back(q.indexed.uvs[f[k]]);
  }
  q.mesh.ComputeNormals();
  return q;
}

TEST(TangentSpace, TangentAlongUAndHandedness) {
  for (bool mirror : {false, true}) {
    const Quad q = MakeQuad(mirror);
    const std::vector<glm::vec4> t = ComputeTangents(q.indexed);
    ASSERT_EQ(t.size(), 4u);
    for (const glm::vec4& v : t) {
      EXPECT_NEAR(v.x, mirror ? -1.0f : 1.0f, 1e-5f);
      EXPECT_NEAR(v.y, 0.0f, 1e-5f);
      EXPECT_NEAR(v.z, 0.0f, 1e-5f);
      // The bitangent cross(N, T) * w must point along +v, which is world +y in both cases.
      const glm::vec3 b = glm::cross(glm::vec3(0, 0, 1), glm::vec3(v)) * v.w;
      EXPECT_NEAR(b.y, 1.0f, 1e-5f) << "mirror " << mirror;
    }
  }
}

TEST(TangentSpace, DegenerateUvsStillGiveAUnitPerpendicular) {
  Quad q = MakeQuad(false);
  for (glm::vec2& uv : q.indexed.uvs) uv = glm::vec2(0.5f);
  for (const glm::vec4& v : ComputeTangents(q.indexed)) {
    EXPECT_NEAR(glm::length(glm::vec3(v)), 1.0f, 1e-5f);
    EXPECT_NEAR(v.z, 0.0f, 1e-5f);  // perpendicular to the +z normal
    EXPECT_EQ(std::abs(v.w), 1.0f);
  }
}

TEST(TangentSpace, WorldNormalsRoundTrip) {
  const int r = 32;
  for (bool mirror : {false, true}) {
    const Quad q = MakeQuad(mirror);
    const TexelAtlas atlas = RasterizeAtlas(q.mesh, r);
    const std::vector<glm::vec4> tangents = ComputeTangents(q.indexed);
    // World normals tilted toward world +x on the left half, toward +y on the right.
    Image world(r, r, 3);
    for (int y = 0; y < r; ++y) {
      for (int x = 0; x < r; ++x) {
        world.SetRgb(x, y,
                     glm::normalize(x < r / 2 ? glm::vec3(0.3f, 0, 1) : glm::vec3(0, 0.3f, 1)));
      }
    }
    const Image encoded = TangentSpaceNormals(world, atlas, q.indexed, tangents);
    int covered = 0;
    for (int y = 0; y < r; ++y) {
      for (int x = 0; x < r; ++x) {
        const glm::vec3 rgb = encoded.Rgb(x, y);
        if (atlas.Lookup(x, y) < 0) {
          EXPECT_EQ(rgb, glm::vec3(0.5f, 0.5f, 1.0f)) << x << "," << y;
          continue;
        }
        ++covered;
        const glm::vec3 back = TangentToWorld(rgb, {0, 0, 1}, tangents[0]);
        EXPECT_LT(glm::length(back - world.Rgb(x, y)), 1e-4f) << x << "," << y;
        if (x < r / 2) {
          // World +x is +u (red up) unless the UVs are mirrored.
          EXPECT_EQ(rgb.x > 0.5f, !mirror) << x << "," << y;
          EXPECT_NEAR(rgb.y, 0.5f, 1e-5f);
        } else {
          EXPECT_GT(rgb.y, 0.6f);  // world +y is +v: green up, mirrored or not
          EXPECT_NEAR(rgb.x, 0.5f, 1e-5f);
        }
      }
    }
    EXPECT_GT(covered, r * r / 5);
  }
}

TEST(TangentSpace, UnrefinedNormalsAreFlat) {
  const int r = 16;
  const Quad q = MakeQuad(false);
  const TexelAtlas atlas = RasterizeAtlas(q.mesh, r);
  Image world(r, r, 3);
  for (size_t k = 0; k < atlas.Count(); ++k) {
    const uint32_t t = atlas.texel_of_index[k];
    world.SetRgb(int(t % r), int(t / r), atlas.normals[k]);
  }
  const Image encoded = TangentSpaceNormals(world, atlas, q.indexed, ComputeTangents(q.indexed));
  for (int y = 0; y < r; ++y) {
    for (int x = 0; x < r; ++x) {
      EXPECT_LT(glm::length(encoded.Rgb(x, y) - glm::vec3(0.5f, 0.5f, 1.0f)), 1e-5f);
    }
  }
}

}  // namespace
}  // namespace relume
