// Barycentric coordinates in a 2D (UV-space) triangle, as the atlas rasteriser and the
// export's tangent-space baking both need them.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <vector>

#include <glm/glm.hpp>

namespace relume {

// Barycentrics (w0, w1, w2) of p in the triangle (a, b, c); false when it is degenerate.
bool Barycentric2D(glm::vec2 p, glm::vec2 a, glm::vec2 b, glm::vec2 c, glm::vec3* w);

// The barycentrics of the triangle's closest point to p (p itself when inside): texels in an
// atlas gutter take the nearest surface point.
glm::vec3 ClosestBarycentric(glm::vec2 p, glm::vec2 a, glm::vec2 b, glm::vec2 c);

// Which triangle covers each texel of a resolution x resolution atlas, and where. Pass 0
// takes texels whose centre lies inside a triangle; pass 1 gives texels within 1.5 texels of
// a chart, outside it (the gutter), the chart's closest point, so bilinear lookups at chart
// borders never blend in empty texels. `uv_texel(face, corner)` is a corner in texel units.
struct UvCoverage {
  std::vector<int64_t> face;    // per texel, row-major; -1 when uncovered
  std::vector<glm::vec3> bary;  // barycentrics in that face
  std::vector<uint8_t> inside;  // 1: inside the face; 0: gutter (or uncovered)
};
UvCoverage RasterizeUvTriangles(size_t face_count, int resolution,
                                const std::function<glm::vec2(size_t, int)>& uv_texel);

}  // namespace relume
