#include "relume/point_grid.h"

#include <algorithm>
#include <cmath>
#include <utility>

namespace relume {

PointGrid::PointGrid(const std::vector<glm::vec3>& points, float cell) : points_(points) {
  glm::vec3 hi(0.0f);
  if (!points.empty()) lo_ = hi = points.front();
  for (const glm::vec3& p : points) {
    lo_ = glm::min(lo_, p);
    hi = glm::max(hi, p);
  }
  const glm::vec3 extent = hi - lo_;
  cell_ = std::max({cell, std::max({extent.x, extent.y, extent.z}) / 256.0f, 1e-6f});
  dims_ = glm::ivec3(glm::floor(extent / cell_)) + 1;
  const size_t cells = size_t(dims_.x) * size_t(dims_.y) * size_t(dims_.z);
  starts_.assign(cells + 1, 0);
  std::vector<uint32_t> cell_of(points.size());
  for (size_t i = 0; i < points.size(); ++i) {
    cell_of[i] = uint32_t(Index(CellOf(points[i])));
    ++starts_[cell_of[i] + 1];
  }
  for (size_t c = 0; c < cells; ++c) starts_[c + 1] += starts_[c];
  items_.resize(points.size());
  std::vector<uint32_t> next(starts_.begin(), starts_.end() - 1);
  for (size_t i = 0; i < points.size(); ++i) items_[next[cell_of[i]]++] = uint32_t(i);
}

glm::ivec3 PointGrid::CellOf(const glm::vec3& p) const {
  return glm::clamp(glm::ivec3(glm::floor((p - lo_) / cell_)), glm::ivec3(0), dims_ - 1);
}

size_t PointGrid::Index(const glm::ivec3& c) const {
  return (size_t(c.z) * size_t(dims_.y) + size_t(c.y)) * size_t(dims_.x) + size_t(c.x);
}

std::vector<uint32_t> PointGrid::Nearest(const glm::vec3& q, size_t k, float max_distance,
                                         const std::function<bool(uint32_t)>& accept) const {
  std::vector<std::pair<float, uint32_t>> best;  // (squared distance, index), nearest first
  if (k == 0 || points_.empty()) return {};
  const float max_d2 = max_distance * max_distance;
  const glm::ivec3 c = CellOf(q);
  const int max_ring = std::max({dims_.x, dims_.y, dims_.z});
  auto visit = [&](size_t cell) {
    for (uint32_t s = starts_[cell]; s < starts_[cell + 1]; ++s) {
      const uint32_t i = items_[s];
      const glm::vec3 d = points_[i] - q;
      const float d2 = glm::dot(d, d);
      if (d2 > max_d2 || (best.size() == k && d2 >= best.back().first)) continue;
      if (accept && !accept(i)) continue;
      best.insert(std::upper_bound(best.begin(), best.end(), std::make_pair(d2, i)), {d2, i});
      if (best.size() > k) best.pop_back();
    }
  };
  for (int r = 0; r <= max_ring; ++r) {
    // The cells at Chebyshev distance exactly r from c: whole rows on the ring's faces, the two
    // ends of each row inside it.
    const glm::ivec3 lo = glm::max(c - r, glm::ivec3(0)), hi = glm::min(c + r, dims_ - 1);
    for (int z = lo.z; z <= hi.z; ++z) {
      for (int y = lo.y; y <= hi.y; ++y) {
        if (std::abs(z - c.z) == r || std::abs(y - c.y) == r) {
          for (int x = lo.x; x <= hi.x; ++x) visit(Index({x, y, z}));
        } else {
          if (c.x - r >= 0) visit(Index({c.x - r, y, z}));
          if (r > 0 && c.x + r < dims_.x) visit(Index({c.x + r, y, z}));
        }
      }
    }
    // A point beyond ring r is farther than r cells from q: none can displace what was found.
    const float reach = float(r) * cell_;
    if ((best.size() == k && best.back().first <= reach * reach) || reach > max_distance) break;
  }
  std::vector<uint32_t> out;
  out.reserve(best.size());
  for (const auto& b : best) out.push_back(b.second);
  return out;
}

}  // namespace relume
