// Triangle meshes with per-corner UVs and normals (seams keep their own UVs), read from OBJ
// (relume's own reader keeps every corner's vt/vn) and PLY (OpenMesh).
#pragma once

#include <filesystem>
#include <vector>

#include <glm/glm.hpp>

namespace relume {

struct Mesh {
  std::vector<glm::vec3> positions;
  std::vector<glm::uvec3> faces;          // vertex indices
  std::vector<glm::vec2> corner_uvs;      // 3 per face, or empty
  std::vector<glm::vec3> corner_normals;  // 3 per face

  bool HasUVs() const { return !corner_uvs.empty(); }
  size_t FaceCount() const { return faces.size(); }
  // Smooth (angle-weighted) vertex normals into corner_normals.
  void ComputeNormals();
  glm::vec3 FaceNormal(size_t face) const;
  // Axis-aligned bounds of the positions; false (and nothing written) when there are none.
  bool Bounds(glm::vec3* lo, glm::vec3* hi) const;
  // Interpolated position / normal / uv at barycentric (u, v) of a face (Embree convention:
  // p = (1-u-v) p0 + u p1 + v p2).
  glm::vec3 PositionAt(size_t face, float u, float v) const;
  glm::vec3 NormalAt(size_t face, float u, float v) const;
  glm::vec2 UvAt(size_t face, float u, float v) const;
  void Check(const std::string& what) const;  // indices in range, finite values
};

Mesh ReadMesh(const std::filesystem::path& path);
// ReadMesh for a surface another program computed: vertices with a non-finite coordinate are
// removed with the faces that use them (PoissonRecon can emit one where its implicit function
// is flat) instead of refusing the file; `dropped`, when given, receives how many.
Mesh ReadMeshDroppingNonFinite(const std::filesystem::path& path, size_t* dropped = nullptr);
void WriteMeshObj(const std::filesystem::path& path, const Mesh& mesh);

}  // namespace relume
