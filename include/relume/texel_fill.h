// Texels the photos never saw (or saw too rarely to fit) get their material from the nearest
// fitted surface. Their atlas neighbours are no help: an unseen band (the underside of an
// object on a turntable) can be wider than any window, and across a UV seam the atlas
// neighbour is another part of the object. The nearest texels in 3D are the same surface.
#pragma once

#include <array>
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

// Sets texel t of `map` (at most 4 channels) to the mean of the texels of its 3 x 3 atlas
// window that `take(k, dx, dy)` accepts (k their atlas index, at offset dx, dy; t itself is
// offered too, at 0, 0); returns false, t unchanged, when it accepts none. The ring passes of
// the gutter fill and the seam band differ only in whom they take.
template <typename Take>
bool SetToMeanOfAtlasNeighbours(const TexelAtlas& atlas, size_t t, const Take& take, Image* map) {
  const uint32_t res = uint32_t(atlas.resolution);
  const int cx = int(atlas.texel_of_index[t] % res), cy = int(atlas.texel_of_index[t] / res);
  std::array<float, 4> sum{};
  int count = 0;
  for (int dy = -1; dy <= 1; ++dy) {
    for (int dx = -1; dx <= 1; ++dx) {
      const int k = atlas.Lookup(cx + dx, cy + dy);
      if (k < 0 || !take(size_t(k), dx, dy)) continue;
      for (int c = 0; c < map->channels; ++c) sum[size_t(c)] += map->At(cx + dx, cy + dy, c);
      ++count;
    }
  }
  if (count == 0) return false;
  for (int c = 0; c < map->channels; ++c) map->At(cx, cy, c) = sum[size_t(c)] / float(count);
  return true;
}

}  // namespace relume
