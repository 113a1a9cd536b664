// The shading normal a renderer may use where an interpolated (smooth) normal and the flat
// triangle under it disagree.
#pragma once

#include <glm/glm.hpp>

namespace relume {

// Turns the interpolated normal n towards the geometric normal ng just enough that the mirror
// reflection of the view direction v (unit, towards the viewer) leaves the flat surface at
// least min(0.9 ng.v, 0.01) above it; returns n where it already does. This is what Blender
// Cycles does to every closure's normal (`ensure_valid_reflection`, after Keller et al. 2017,
// "The Iray Light Transport Simulation and Rendering System", A.3), and the synthetic shoots
// are its renders: along a silhouette, where a smooth normal tilts away from the viewer, a
// reflection below the surface would otherwise go dark. ng may face either side; it is turned
// towards v first.
glm::vec3 ValidReflectionNormal(glm::vec3 ng, const glm::vec3& v, const glm::vec3& n);

}  // namespace relume
