// The diffuse albedo a fit recovers is the surface seen through the photos: every sample is a
// photo pixel, which integrates the surface over the camera's point-spread function (pixel
// filter, lens, demosaicing). A render of the map applies its own pixel filter on top, so edges
// between paints come out blurred twice. Deblurring takes the photos' blur back out.
#pragma once

#include "relume/camera.h"
#include "relume/image.h"
#include "relume/texel_samples.h"

namespace relume {

// The median size of a photo's pixel on the surface, in texels, over the samples: the distance
// over the focal length, stretched by the foreshortening (the square root: one axis of two).
// 0 where there are no samples.
double PhotoPixelInTexels(const TexelAtlas& atlas, const SampleStack& samples,
                          const CameraSet& cameras);

// A photo pixel on a chart's edge also sees the surface beyond it, which the atlas keeps in
// another chart (or nowhere): the texels within `band` steps of the edge (an empty atlas
// neighbour, or one elsewhere on the surface: SameStretchOfSurface) take, ring by ring from
// the inside out, the mean of their neighbours one ring further in. A texture that runs on
// across the seam loses nothing; one that does not (a map painted in UV space, or an
// occluding edge) no longer bleeds into the chart. band 0 leaves the map as it is.
void ReplaceSeamBand(const TexelAtlas& atlas, int band, Image* map);

// The texels whose centre lies inside a triangle within `reach` of each texel in 3D, facing
// within 60 degrees of it, whatever chart of the atlas holds them, at most `max_count` (the
// nearest first), with their distances. A gutter texel stands for its triangle's closest point,
// on the chart's edge, which the texels inside already cover, and holds what the photos saw of
// the seam: it is never a neighbour.
struct SurfaceNeighbour {
  uint32_t texel;
  float distance;
};
std::vector<std::vector<SurfaceNeighbour>> SurfaceNeighbours(const TexelAtlas& atlas, float reach,
                                                             size_t max_count);

// The bounds a sharpening keeps each texel within: the range of its own value and its
// neighbours' within kBoundsReachTexels texel spacings (`spacing`, TexelSpacing) on the surface
// in `values` (one per atlas texel, as `neighbours`: SurfaceNeighbours' lists, nearest first),
// and within [0, 1]. An edge between paints steepens inside them, while a texel brighter or
// darker than all around it is not made more so.
constexpr float kBoundsReachTexels = 1.5f;  // a texel's 3 x 3 neighbours
struct ValueRanges {
  std::vector<glm::vec3> low, high;
};
ValueRanges NeighbourRanges(const std::vector<std::vector<SurfaceNeighbour>>& neighbours,
                            const std::vector<glm::vec3>& values, float spacing);

// Undoes a Gaussian blur of `sigma` texels (standard deviation) of `albedo` (the atlas's map)
// by Van Cittert's iteration, rho_{k+1} = rho_k + (rho_0 - G * rho_k): its first step,
// rho_0 + (rho_0 - G * rho_0), cancels the blur to second order (G * rho = rho + sigma^2 / 2
// Laplacian(rho) + O(sigma^4)), each further one to a higher order. The photos blurred the
// surface, not the atlas: the Gaussian reaches the texels inside triangles within 2.5 sigma on
// the surface (sigma in texel spacings, TexelSpacing) that face the same way, in whatever chart
// holds them, so an edge between paints along a seam sharpens from both sides. After every step
// each value is put back within the range of its neighbours within 1.5 texels on the surface in
// the map as given, and in [0, 1]: no overshoot, and no texel-to-texel noise made worse. Gutter
// texels then take their own chart's paint from inside. sigma 0 or no iterations leave the map
// as it is.
void DeblurAlbedo(const TexelAtlas& atlas, float sigma, int iterations, Image* albedo);

}  // namespace relume
