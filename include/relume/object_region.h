// Where the object is in a shoot without masks. A photographer circles the object, so it lies
// inside the convex hull of the camera centres, while the room behind it (walls, floor, the
// next display case) lies outside. The hull is kept as a k-DOP: the slab between the extreme
// camera centres along each of a fixed set of directions, pushed out by a margin so that a
// base the lowest cameras look down on stays in.
#pragma once

#include <string>
#include <vector>

#include <glm/glm.hpp>

namespace relume {

class ObjectRegion {
 public:
  // The whole space (no restriction).
  ObjectRegion() = default;

  // The hull of `centres` over `num_directions` directions spread evenly on the sphere, each
  // bound moved out by `margin` times the hull's median width. Fails (Fail) with fewer than
  // four centres.
  static ObjectRegion AroundCameras(const std::vector<glm::dvec3>& centres, double margin,
                                    int num_directions = 100);

  bool Unbounded() const { return directions_.empty(); }
  bool Contains(const glm::dvec3& x) const;
  // The smallest and largest width of the hull (before the margin): a flat hull (every
  // camera at one height) cannot say where the object is above or below it.
  double MinWidth() const { return min_width_; }
  double MaxWidth() const { return max_width_; }

 private:
  std::vector<glm::dvec3> directions_;
  std::vector<double> lower_, upper_;  // lower <= d·x <= upper
  double min_width_ = 0, max_width_ = 0;
};

}  // namespace relume
