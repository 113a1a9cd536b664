// Silhouette (contour) points: where stereo finds no depth, the masks still say where the
// surface is. A ray through a mask's boundary grazes the object, and the other views' masks
// confine the part of it inside the visual hull to a short segment around the point where it
// touches (the contour generator; Cipolla & Giblin, "Visual Motion of Curves and Surfaces").
// Polished metal under a camera flash is black but for its highlight, so PatchMatch leaves it
// without depth; its silhouettes are still sharp.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "relume/camera.h"
#include "relume/mvs_fusion.h"
#include "relume/mvs_views.h"
#include "relume/shoot.h"

namespace relume {

// A photo's camera at its mask's resolution (with the lens distortion: no resampling) and
// the mask itself, 1 = object.
struct SilhouetteView {
  Camera camera;
  std::vector<uint8_t> inside;
  std::vector<uint8_t> inside_dilated;  // by one pixel: the tolerance of other views' tests
  double depth_min = 0, depth_max = 0;  // along the optical axis, from the MVS view
};

// The masks of the MVS views (empty when the shoot has none), at full resolution.
std::vector<SilhouetteView> LoadSilhouettes(const Shoot& shoot, const CameraSet& cameras,
                                            const std::vector<MvsView>& views);

// Whether x projects inside every view's (dilated) mask but `skip`'s, and at least
// `min_seeing` of those views see it: inside the visual hull. Views it falls outside of, or
// behind, do not carve; where fewer than `min_seeing` see it, nothing confines it.
bool InVisualHull(const std::vector<SilhouetteView>& views, const glm::dvec3& x,
                  size_t skip = size_t(-1), int min_seeing = 0);

struct ContourOptions {
  int pixel_step = 2;  // every n-th boundary pixel of a mask
  // The longest hull segment a point is taken from. A ray tangent to a surface of radius R
  // stays within a pixel of it for ~2·sqrt(2·R·pixel): centimetres. But that error lies
  // along the ray, in the tangent plane; the midpoint is within ~0.15 mm of torus_metal.
  double max_interval_voxels = 40;
  // Gaps up to this long between two stretches of a ray inside the visual hull are closed (0:
  // none). A grazing ray runs along the hull's boundary, and the other masks' pixel staircases
  // let it out and in again: 60 % of torus_metal's rays from its photos, nearly all gaps 1-4
  // voxels.
  double max_gap_voxels = 4;
  // A point on a ray is in the hull only where at least this many other views (or all, if
  // there are fewer) see it. Near the ray's camera, out of the others' frames, no mask
  // confines it: with the truth cameras' wide depth ranges (no sparse points), 6 in 7 of
  // torus_metal's rays that entered the hull twice did so there, seen by 0 or 1 views; every
  // point on the surface was seen by all 79.
  int min_seeing_views = 3;
  // Added only where no fused point is this close. On the truth rigs the silhouette points
  // are as accurate as stereo's (0.15 mm median): at a third of a voxel all but duplicates go
  // in (torus_metal 0.57 -> 0.54 mm Chamfer against 2 voxels; suzanne from photos 0.64 -> 0.62).
  double fill_radius_voxels = 0.3;
  void Check() const;
};

struct ContourResult {
  OrientedPoints points;  // one per voxel, normals outward
  size_t rays = 0;        // boundary rays cast
  size_t confined = 0;    // of those, with one hull segment short enough
  size_t crossing = 0;    // rejected: the ray enters the visual hull more than once
  size_t too_long = 0;    // rejected: its one hull segment is longer than the limit
  size_t added = 0;       // points that filled a gap in the fused points
};

// Contour points where `fused` has none within the fill radius. `voxel` (metres) sets the
// step along each ray and the scale of the options.
ContourResult ContourPoints(const std::vector<SilhouetteView>& views, const OrientedPoints& fused,
                            double voxel, const ContourOptions& options);

}  // namespace relume
