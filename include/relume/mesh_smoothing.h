// Low-pass smoothing of a reconstructed surface: Taubin's λ|μ filter (Taubin 1995, "A signal
// processing approach to fair surface design"). Stereo leaves bumps a few edges wide that turn
// the surface normals by several degrees, and a flash highlight moves with the normal; a
// shrinking Laplacian step (λ > 0) followed by an inflating one (μ < −λ) removes them without
// shrinking the object as plain Laplacian smoothing does.
#pragma once

#include <cstdint>
#include <vector>

#include "relume/mesh.h"

namespace relume {

// Each vertex's one-ring neighbours (CSR: ring[start[v]..start[v+1])), and whether it lies on
// the surface's boundary (an edge used by one face).
struct VertexRings {
  std::vector<uint32_t> start, ring;
  std::vector<uint8_t> boundary;
};
VertexRings BuildVertexRings(const Mesh& mesh);

struct TaubinOptions {
  int iterations = 0;   // λ|μ pairs; 0 leaves the mesh as it is
  float lambda = 0.5f;  // shrinking step
  float mu = -0.53f;    // inflating step; pass band k_PB = 1/λ + 1/μ ≈ 0.11
  void Check() const;
};

// Moves every vertex that lies inside the surface (a boundary vertex stays) by the umbrella
// Laplacian of its one-ring, alternately with λ and μ; recomputes the corner normals.
void SmoothTaubin(Mesh* mesh, const TaubinOptions& options);

// Bilateral filtering of the face normals (Zheng et al. 2011, "Bilateral normal filtering for
// mesh denoising"): each face normal becomes the mean of its neighbours' (the faces sharing a
// vertex), weighted by area, by a Gaussian of the centroids' distance (σ_s: their mean
// spacing) and by one of the normals' difference (σ_r), so that a crease — a nose's ridge,
// an ear's rim — is not rounded off as the bumps are; then the vertices move to fit the
// filtered normals (Sun et al. 2007).
struct BilateralNormalOptions {
  int normal_iterations = 0;  // 0 leaves the mesh as it is
  int vertex_iterations = 10;
  float sigma_r = 0.35f;  // |n_i − n_j|: 0.35 is about 20°
  void Check() const;
};

void FilterNormalsBilateral(Mesh* mesh, const BilateralNormalOptions& options);

}  // namespace relume
