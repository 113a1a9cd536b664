// Aligning a reconstructed surface onto a reference one: point-to-plane ICP (Chen & Medioni
// 1992) with a scale. A reconstruction from photos alone is known only up to a similarity; the
// one fitted to reference camera centres leaves what the cameras' intrinsics got wrong (a
// focal length 0.6 % long shrinks the object against the rig by as much), which misregisters
// every rendered pixel. Evaluations against a truth mesh refine the frame with this.
#pragma once

#include <cstddef>

#include "relume/mesh.h"
#include "relume/similarity.h"

namespace relume {

struct MeshAlignmentOptions {
  size_t samples = 100000;             // points on the aligned mesh
  size_t reference_samples = 1500000;  // points (with their face's plane) on the reference
  int max_iterations = 50;
  // Each iteration fits the closest `keep_fraction` of the correspondences within
  // `max_distance` (metres): holes and stray surfaces of a reconstruction have no counterpart.
  double keep_fraction = 0.9;
  double max_distance = 0.01;
  void Check() const;
};

struct MeshAlignment {
  Similarity similarity;                 // mesh -> reference
  double rms_before = 0, rms_after = 0;  // point-to-plane, over the kept correspondences (m)
  int iterations = 0;
  size_t matched = 0;  // correspondences kept in the last iteration
};

MeshAlignment AlignMeshToReference(const Mesh& mesh, const Mesh& reference,
                                   const MeshAlignmentOptions& options = {});

// Positions mapped by s, normals turned by its rotation; UVs and faces unchanged.
Mesh TransformMesh(const Mesh& mesh, const Similarity& s);

}  // namespace relume
