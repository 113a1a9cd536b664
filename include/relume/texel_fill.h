// Texels the photos never saw (or saw too rarely to fit) get their material from the nearest
// fitted surface. Their atlas neighbours are no help: an unseen band (the underside of an
// object on a turntable) can be wider than any window, and across a UV seam the atlas
// neighbour is another part of the object. The nearest texels in 3D are the same surface.
#pragma once

#include <cstdint>
#include <vector>

#include "relume/material_maps.h"
#include "relume/texel_samples.h"

namespace relume {

// For every atlas texel with `has_data[t] == 0`, sets its diffuse albedo, F0 and alpha to the
// per-channel median of the `neighbours` nearest texels (3D distance) with data; the normal,
// error and confidence maps are left as they are (confidence 0 says the values are borrowed).
// Returns how many texels were filled; none when no texel has data or `neighbours` is 0.
size_t FillFromNearestTexels(const TexelAtlas& atlas, const std::vector<uint8_t>& has_data,
                             int neighbours, MaterialMaps* maps);

// A gutter texel (its centre outside every triangle: atlas.inside 0) stands for its
// triangle's closest point, on the chart's edge, so its samples saw the seam and the surface
// beyond it, which another chart holds; yet only a render's bilinear lookup along the edge
// reads it, as this chart's. It takes its own chart's values from inside: ring by ring
// outwards (at most `rings`), the mean of its atlas neighbours on the same stretch of surface
// (SameStretchOfSurface) inside triangles or already filled. Texels inside triangles, and
// gutter texels with no such neighbour, keep their values.
void FillGutterFromInside(const TexelAtlas& atlas, Image* map, int rings = 4);

}  // namespace relume
