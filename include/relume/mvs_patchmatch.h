// Per-view depth and normal maps by PatchMatch stereo (Bleyer et al. 2011; the red-black
// parallel schedule and best-k view aggregation of Galliani et al., "Gipuma", 2015): every pixel
// holds a slanted plane, starts random, takes its neighbours' planes when they match better
// and refines itself by shrinking random perturbations. The matching cost is 1 - bilaterally
// weighted NCC between the reference window and its plane-induced homography into each
// neighbour view.
#pragma once

#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

#include "relume/mvs_views.h"

namespace relume {

struct DepthNormalMap {
  int width = 0, height = 0;
  std::vector<float> depth;       // camera z; 0 = no estimate
  std::vector<glm::vec3> normal;  // camera frame, facing the camera
  std::vector<float> cost;        // aggregated 1 - NCC, in [0, 2]

  float Depth(int x, int y) const { return depth[size_t(y) * width + x]; }
};

struct PatchMatchOptions {
  int window_radius = 4;  // half window size in pixels
  int window_step = 2;    // sample every n-th pixel of the window (Gipuma's sparse window)
  int iterations = 4;     // red + black sweeps each
  int best_k = 3;         // cost = mean of the best k neighbour views' costs (occlusions)
  float sigma_color = 0.2f;
  float max_cost = 0.55f;  // estimates costlier than this are dropped
  uint64_t seed = 1;
};

// The depth and normal map of views[ref] against its neighbours (views[ref].neighbours).
// Pixels outside the view's mask stay empty. Parallel over rows (TBB); deterministic.
DepthNormalMap PatchMatchView(const std::vector<MvsView>& views, size_t ref,
                              const PatchMatchOptions& options);

}  // namespace relume
