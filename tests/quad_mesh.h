// Flat test geometry with UVs: quads appended to a mesh, each mapped onto a rectangle of the
// atlas, so that a test can say where a surface lies in the world and where in UV space.
#pragma once

#include <array>
#include <cstdint>

#include <glm/glm.hpp>

#include "relume/mesh.h"

namespace relume::testing {

// Appends the quad corners[0..3] as the triangles (0, 1, 2) and (0, 2, 3), which face the side
// from which the corners run counter-clockwise. Corner 0 takes the UV uv0, corner 2 uv1, and
// corners 1 and 3 (uv1.x, uv0.y) and (uv0.x, uv1.y). Normals are left to the caller
// (Mesh::ComputeNormals once the mesh is complete).
inline void AppendQuad(Mesh* mesh, const std::array<glm::vec3, 4>& corners, glm::vec2 uv0,
                       glm::vec2 uv1) {
  const auto base = uint32_t(mesh->positions.size());
  for (const glm::vec3& p : corners) mesh->positions.push_back(p);
  const glm::vec2 uv[4] = {uv0, {uv1.x, uv0.y}, uv1, {uv0.x, uv1.y}};
  for (const glm::uvec3 f : {glm::uvec3(0, 1, 2), glm::uvec3(0, 2, 3)}) {
    mesh->faces.push_back(f + base);
    for (int k = 0; k < 3; ++k) mesh->corner_uvs.push_back(uv[f[k]]);
  }
}

// The corners of the square of side 2 * half centred at `centre` in the plane z = centre.z,
// counter-clockwise seen from +z: appended with AppendQuad it faces +z.
inline std::array<glm::vec3, 4> SquareCorners(glm::vec3 centre, float half) {
  return {centre + glm::vec3(-half, -half, 0), centre + glm::vec3(half, -half, 0),
          centre + glm::vec3(half, half, 0), centre + glm::vec3(-half, half, 0)};
}

// One such square, facing +z, with its normals computed.
inline Mesh SquareMesh(glm::vec3 centre, float half, glm::vec2 uv0, glm::vec2 uv1) {
  Mesh mesh;
  AppendQuad(&mesh, SquareCorners(centre, half), uv0, uv1);
  mesh.ComputeNormals();
  return mesh;
}

// Two squares of side 2 * half facing +z that meet along x = 0 on the surface, the left one
// (x < 0) on UV [0, 0.25] x [0, 0.5] and the right one on [0.5, 0.75] x [0, 0.5]: two charts
// apart in the atlas whose shared edge is a seam.
inline Mesh TwoChartsAlongASeam(float half) {
  Mesh mesh;
  const float h = half;
  AppendQuad(&mesh, {glm::vec3(-h, -h, 0), {0, -h, 0}, {0, h, 0}, {-h, h, 0}}, {0, 0},
             {0.25f, 0.5f});
  AppendQuad(&mesh, {glm::vec3(0, -h, 0), {h, -h, 0}, {h, h, 0}, {0, h, 0}}, {0.5f, 0},
             {0.75f, 0.5f});
  mesh.ComputeNormals();
  return mesh;
}

}  // namespace relume::testing
