// Embree (v3) ray queries against one mesh: first hits and occlusion. Thread-safe queries.
#pragma once

#include <cstdint>
#include <memory>

#include <glm/glm.hpp>

#include "relume/mesh.h"

namespace relume {

struct RayHit {
  bool hit = false;
  uint32_t face = 0;
  float u = 0, v = 0;  // barycentrics, Embree convention
  float distance = 0;  // the ray parameter t (a distance for unit directions)
};

class RayScene {
 public:
  explicit RayScene(const Mesh& mesh);
  ~RayScene();
  RayScene(const RayScene&) = delete;
  RayScene& operator=(const RayScene&) = delete;

  RayHit Intersect(const glm::vec3& origin, const glm::vec3& direction, float t_near = 0.0f,
                   float t_far = 1e30f) const;
  bool Occluded(const glm::vec3& origin, const glm::vec3& direction, float t_near,
                float t_far) const;
  // Whether the segment from a surface point (offset along its normal) to `target` is free.
  bool Visible(const glm::vec3& surface_point, const glm::vec3& normal,
               const glm::vec3& target) const;
  // A ray-origin offset that scales with the scene, for leaving a surface without self-hits.
  float Epsilon() const { return epsilon_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  float epsilon_ = 1e-5f;
};

// Rays (first-hit and occlusion queries) the calling thread has traced so far, through any
// RayScene: a difference over a piece of work done on one thread counts that work's rays.
uint64_t ThreadRayCount();

}  // namespace relume
