// Distances between two surfaces: area-uniform samples on one, exact point-to-triangle
// distance to the other through a uniform grid of its triangles; the symmetric (Chamfer)
// summary that the geometry evaluation reports.
#pragma once

#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

#include "relume/mesh.h"

namespace relume {

// `count` points spread uniformly by area over the mesh (deterministic for a seed); `faces`,
// when given, receives the face each point lies on.
std::vector<glm::vec3> SampleSurface(const Mesh& mesh, size_t count, uint64_t seed = 1,
                                     std::vector<uint32_t>* faces = nullptr);

class TriangleGrid {
 public:
  explicit TriangleGrid(const Mesh& mesh);
  // Distance from p to the nearest point of the surface.
  float Distance(const glm::vec3& p) const;
  // The same, with the face holding that nearest point and its barycentrics there (u, v as
  // Mesh::PositionAt takes them).
  float Closest(const glm::vec3& p, uint32_t* face, glm::vec2* uv) const;

 private:
  const Mesh& mesh_;
  glm::vec3 origin_{0.0f};
  float cell_ = 1;
  glm::ivec3 dims_{1};
  std::vector<uint32_t> start_;  // CSR: triangles of cell c are ids_[start_[c]..start_[c+1])
  std::vector<uint32_t> ids_;
};

struct DistanceStats {
  double mean = 0, median = 0, p95 = 0, max = 0;
  size_t samples = 0;
};

DistanceStats Summarise(std::vector<float> distances);

struct ChamferResult {
  DistanceStats a_to_b, b_to_a;
  double chamfer = 0;  // mean of the two means
  // Angle (degrees) between the normal at each sample and the other surface's at its closest
  // point, in the same two directions.
  DistanceStats normal_deg_a_to_b, normal_deg_b_to_a;
};

ChamferResult MeasureChamfer(const Mesh& a, const Mesh& b, size_t samples_per_mesh,
                             uint64_t seed = 1);

}  // namespace relume
