// Fitting a reconstructed surface to the masks' silhouettes. Stereo is weakest where the
// surface turns away from the camera, and Poisson closes the surface a little inside there:
// the reconstructed mesh of suzanne_dielectric covers 0.65 % less of its masks than the
// object does, with the truth's cameras. Near a view's contour generator (the normal
// perpendicular to the ray), the mesh's rendered silhouette edge belongs on the mask's: the
// signed distance between the two edges at a vertex's projection, in pixels, times depth /
// focal length is how far the vertex must move along its normal.
#pragma once

#include <cstddef>
#include <vector>

#include "relume/mesh.h"
#include "relume/mesh_smoothing.h"
#include "relume/mvs_contours.h"

namespace relume {

struct SilhouetteFitOptions {
  int iterations = 0;          // 0 leaves the mesh as it is
  double grazing_deg = 8;      // on a contour: normal within this of perpendicular to the ray
  double max_offset_px = 2.5;  // farther off the edge: another contour (an ear before a head)
  int spread_steps = 2;        // one-ring averaging steps that carry a move to the neighbours
  double step = 0.8;           // share of the measured offset moved per iteration
  // The moves are carried off the contours as the smooth field that matches the contour
  // vertices' and falls off over about this many rings (a screened membrane). 0: by
  // `spread_steps` averaging steps instead, a plateau that ends in a step, whose lumps turned
  // suzanne's highlights to stripes (from its photos, key light 35.3 dB against 36.3 at 4).
  // 8 rings and 8° above, once the offsets were measured at the mesh's edge: suzanne's key
  // light 38.6 dB against 38.0 at 4 and 4°, torus_metal's Chamfer 0.36 mm against 0.40.
  double falloff_rings = 8;
  void Check() const;
};

// How well a mesh's projections fill the masks (every `view_step`-th view, every pixel).
struct SilhouetteAgreement {
  double missed = 0;  // share of mask pixels the mesh does not cover
  double extra = 0;   // mesh pixels outside the masks, as a share of the mask pixels
};
SilhouetteAgreement MeasureSilhouettes(const Mesh& mesh, const std::vector<SilhouetteView>& views,
                                       size_t view_step = 4);

struct SilhouetteFitReport {
  size_t contour_vertices = 0;  // on some view's contour, in the last iteration
  double mean_offset_px = 0;    // their mean |offset| before the first iteration
};
SilhouetteFitReport FitToSilhouettes(Mesh* mesh, const std::vector<SilhouetteView>& views,
                                     const SilhouetteFitOptions& options);

// The surface's last refinement (the mesh stage's step 6): with views, the silhouette fit
// between two passes of bilateral normal filtering and Taubin smoothing (without views, with
// no fit iterations, or `!smooth_before_fit`: one pass, after it). Fitted unsmoothed, a lumpy
// surface's outermost bumps set its silhouette and the valleys between them stay inside: a noisy
// sphere 1.5 % too small ends 0.72 % small, 0.12 % when smoothed before the fit as well (the test);
// torus_metal from its photos: underside 0.6 -> 0.5 mm inside the truth, normals 3.9 -> 3.3°.
struct SurfaceRefinementOptions {
  BilateralNormalOptions bilateral{5, 10, 0.2f};
  TaubinOptions smoothing{20};
  SilhouetteFitOptions silhouette_fit{5};
  bool smooth_before_fit = true;  // the filters run before the fit too (with views)
  void Check() const;
};
SilhouetteFitReport RefineSurface(Mesh* mesh, const std::vector<SilhouetteView>& views,
                                  const SurfaceRefinementOptions& options);

}  // namespace relume
