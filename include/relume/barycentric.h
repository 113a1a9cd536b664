// Barycentric coordinates in a 2D (UV-space) triangle, as the atlas rasteriser and the
// export's tangent-space baking both need them.
#pragma once

#include <glm/glm.hpp>

namespace relume {

// Barycentrics (w0, w1, w2) of p in the triangle (a, b, c); false when it is degenerate.
bool Barycentric2D(glm::vec2 p, glm::vec2 a, glm::vec2 b, glm::vec2 c, glm::vec3* w);

// The barycentrics of the triangle's closest point to p (p itself when inside): texels in an
// atlas gutter take the nearest surface point.
glm::vec3 ClosestBarycentric(glm::vec2 p, glm::vec2 a, glm::vec2 b, glm::vec2 c);

}  // namespace relume
