// A uniform grid over 3D points for nearest-neighbour queries: the texels of an atlas that are
// nearest on the surface, whatever chart of the atlas they lie in.
#pragma once

#include <cstdint>
#include <functional>
#include <limits>
#include <vector>

#include <glm/glm.hpp>

namespace relume {

class PointGrid {
 public:
  // `points` must outlive the grid. Cells are `cell` wide, but at most 256 a side, so that
  // memory stays bounded whatever the points' density.
  PointGrid(const std::vector<glm::vec3>& points, float cell);

  // Indices of the (up to) k points nearest to q that `accept(index)` takes, within
  // `max_distance`, nearest first.
  std::vector<uint32_t> Nearest(const glm::vec3& q, size_t k,
                                float max_distance = std::numeric_limits<float>::infinity(),
                                const std::function<bool(uint32_t)>& accept = nullptr) const;

 private:
  glm::ivec3 CellOf(const glm::vec3& p) const;
  size_t Index(const glm::ivec3& c) const;

  const std::vector<glm::vec3>& points_;
  glm::vec3 lo_{0.0f};
  float cell_ = 1.0f;
  glm::ivec3 dims_{1};
  std::vector<uint32_t> starts_, items_;  // compressed rows: the points of each cell
};

}  // namespace relume
