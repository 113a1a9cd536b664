// Clean-up of a reconstructed surface with OpenMesh: trim what no measurement supports, keep
// the object (the largest connected piece), close small holes and decimate with quadrics.
#pragma once

#include <cstddef>
#include <functional>
#include <vector>

#include <glm/glm.hpp>

#include "relume/mesh.h"

namespace relume {

// Removes faces whose centroid is farther than `distance` from every point (Poisson's
// extrapolated skin over unobserved space), then unreferenced vertices. A far face that
// `keep_unsupported` accepts (given its centroid and unit normal) stays: in a masked shoot,
// one inside the visual hull.
using FaceTest = std::function<bool(const glm::vec3& centroid, const glm::vec3& normal)>;
Mesh TrimFarFromPoints(const Mesh& mesh, const std::vector<glm::vec3>& points, double distance,
                       size_t* removed = nullptr, const FaceTest& keep_unsupported = nullptr);

// The connected components (faces sharing vertices) whose area is at least `min_ratio` of the
// largest one's: the object, without the small floating pieces stereo leaves around it (a
// ratio below 1 keeps a statue's base when a thin ankle split it from the body).
Mesh KeepLargestComponents(const Mesh& mesh, double min_ratio, size_t* removed_faces = nullptr);

// Closes boundary loops of at most `max_edges` edges with a fan around their centroid.
// Returns the number of holes filled; `left` receives the number of larger holes left open.
size_t FillSmallHoles(Mesh* mesh, size_t max_edges, size_t* left = nullptr);

// Quadric-error decimation (Garland & Heckbert 1997, OpenMesh's Decimater with ModQuadric and
// a normal-flip guard) down to `target_faces`. Drops UVs; normals are recomputed.
Mesh DecimateMesh(const Mesh& mesh, size_t target_faces);

// Boundary edges (used by one face) of a mesh: 0 means closed.
size_t CountBoundaryEdges(const Mesh& mesh);

}  // namespace relume
