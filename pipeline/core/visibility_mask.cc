#include "relume/visibility_mask.h"

#include <algorithm>
#include <cmath>

#include "relume/brdf.h"

namespace relume {

int VisibilityMask::Cell(const glm::vec3& local) {
  // The hemisphere onto the diamond |p.x| + |p.y| <= 1, turned 45° onto the square [-1, 1]².
  const float z = std::max(local.z, 0.0f);
  const float norm = std::abs(local.x) + std::abs(local.y) + z;
  const glm::vec2 p = norm > 0 ? glm::vec2(local.x, local.y) / norm : glm::vec2(0.0f);
  const glm::vec2 square(p.x + p.y, p.x - p.y);
  const int i = std::clamp(int((square.x + 1.0f) * 0.5f * kSide), 0, kSide - 1);
  const int j = std::clamp(int((square.y + 1.0f) * 0.5f * kSide), 0, kSide - 1);
  return j * kSide + i;
}

glm::vec3 VisibilityMask::CellDirection(int cell) {
  const int column = cell % kSide, row = cell / kSide;
  const glm::vec2 square((float(column) + 0.5f) / kSide * 2.0f - 1.0f,
                         (float(row) + 0.5f) / kSide * 2.0f - 1.0f);
  const glm::vec2 p = 0.5f * glm::vec2(square.x + square.y, square.x - square.y);
  return glm::normalize(glm::vec3(p, 1.0f - std::abs(p.x) - std::abs(p.y)));
}

VisibilityMask::VisibilityMask(const TexelAtlas& atlas, const RayScene& scene)
    : atlas_(atlas),
      scene_(scene),
      bits_(atlas.Count()) {
  static_assert(kSide * kSide == 64, "one bit per cell in a uint64_t");
}

uint64_t VisibilityMask::Compute(int texel) const {
  const glm::vec3 n = atlas_.normals[texel];
  glm::vec3 t, b;
  OrthonormalBasis(n, &t, &b);
  const glm::vec3 origin = atlas_.positions[texel] + n * (scene_.Epsilon() * 4.0f);
  uint64_t bits = 0;
  for (int cell = 0; cell < kSide * kSide; ++cell) {
    const glm::vec3 d = CellDirection(cell);
    if (!scene_.Occluded(origin, d.x * t + d.y * b + d.z * n, 0.0f, 1e30f)) {
      bits |= uint64_t(1) << cell;
    }
  }
  return bits;
}

VisibilityMask::Texel VisibilityMask::ForTexel(int texel) const {
  Texel view;
  view.bits = bits_.Get(size_t(texel), [&] { return Compute(texel); });
  view.n = atlas_.normals[texel];
  OrthonormalBasis(view.n, &view.t, &view.b);
  return view;
}

bool VisibilityMask::Texel::Visible(const glm::vec3& direction) const {
  const float z = glm::dot(direction, n);
  if (z <= 0) return false;
  return (bits >> Cell({glm::dot(direction, t), glm::dot(direction, b), z})) & 1;
}

}  // namespace relume
