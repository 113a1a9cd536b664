// Per atlas texel, which directions of its upper hemisphere leave the object unoccluded: 64
// cells of a hemispherical octahedral map in the texel's tangent frame, one Embree ray through
// each cell's centre, computed on first use. The image-based method looks up here whether a
// photo's reflected direction (METHOD §5) is shadowed: a shadow ray per photo sample per
// pixel would cost a hundred rays a pixel.
#pragma once

#include <cstdint>

#include <glm/glm.hpp>

#include "relume/lazy_table.h"
#include "relume/raycast.h"
#include "relume/texel_samples.h"

namespace relume {

class VisibilityMask {
 public:
  static constexpr int kSide = 8;  // cells per side of the octahedral square

  VisibilityMask(const TexelAtlas& atlas, const RayScene& scene);

  // One texel's mask with its tangent frame, for testing many directions from that texel.
  struct Texel {
    uint64_t bits = 0;
    glm::vec3 n{0.0f}, t{0.0f}, b{0.0f};
    // Whether `direction` (world, unit) escapes; false below the texel's horizon.
    bool Visible(const glm::vec3& direction) const;
  };

  // Atlas texel `texel`'s mask, computed on first use. Thread-safe.
  Texel ForTexel(int texel) const;
  bool Visible(int texel, const glm::vec3& direction) const {
    return ForTexel(texel).Visible(direction);
  }

  // The cell of a local direction (z along the normal, z >= 0), and a cell's centre direction.
  static int Cell(const glm::vec3& local);
  static glm::vec3 CellDirection(int cell);

 private:
  uint64_t Compute(int texel) const;

  const TexelAtlas& atlas_;
  const RayScene& scene_;
  LazyTable<uint64_t> bits_;
};

}  // namespace relume
