// Tangent space for glTF normal maps: per-vertex tangents from the UVs (MikkTSpace-like:
// angle-weighted per-triangle tangents, Gram–Schmidt against the vertex normal, handedness in
// w), and the bundle's world-space normal map re-expressed in the frame of the interpolated
// vertex normal and tangent at every atlas texel.
#pragma once

#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

#include "relume/image.h"
#include "relume/texel_samples.h"

namespace relume {

// A triangle mesh with one normal and UV per vertex (seams already split).
struct IndexedMesh {
  std::vector<glm::vec3> positions, normals;  // normals unit length
  std::vector<glm::vec2> uvs;                 // relume's v-up UVs
  std::vector<uint32_t> indices;              // 3 per triangle
};

// Unit tangents along +u, orthogonal to each vertex normal; w = ±1 such that the bitangent
// cross(normal, tangent) * w points along +v (relume's v up, glTF's t down: glTF's convention
// for normalTexture, +Y = up in the image). Vertices whose UVs are degenerate get an
// arbitrary perpendicular with w = 1.
std::vector<glm::vec4> ComputeTangents(const IndexedMesh& mesh);

// The world-space unit normals of `world` (RGB, atlas resolution) as glTF tangent-space normal
// texture values in [0, 1]: ((n·T, n·B, n·N) + 1) / 2 in the orthonormalised frame of the
// barycentric interpolation of `mesh`'s normals and `tangents` at each texel centre (texels of
// the atlas's gutter take their chart's closest point, as the atlas does). Texels the atlas
// does not cover, or with no finite normal, are the flat (0.5, 0.5, 1).
Image TangentSpaceNormals(const Image& world, const TexelAtlas& atlas, const IndexedMesh& mesh,
                          const std::vector<glm::vec4>& tangents);

// Inverse of one texel of TangentSpaceNormals: the world normal of encoded value `rgb` in the
// frame (normal, tangent) — used by tests and to check an export.
glm::vec3 TangentToWorld(const glm::vec3& rgb, const glm::vec3& normal, const glm::vec4& tangent);

}  // namespace relume
