#include "relume/texel_fill.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <utility>

#include <tbb/parallel_for.h>

#include "relume/error.h"
#include "relume/point_grid.h"
#include "relume/statistics.h"

namespace relume {

size_t FillFromNearestTexels(const TexelAtlas& atlas, const std::vector<uint8_t>& has_data,
                             int neighbours, MaterialMaps* maps) {
  std::vector<glm::vec3> points;
  std::vector<uint32_t> data_texels, empty_texels;
  for (size_t t = 0; t < atlas.Count(); ++t) {
    if (has_data[t]) {
      points.push_back(atlas.positions[t]);
      data_texels.push_back(uint32_t(t));
    } else {
      empty_texels.push_back(uint32_t(t));
    }
  }
  if (neighbours <= 0 || points.empty() || empty_texels.empty()) return 0;
  const PointGrid grid(points, 4.0f * TexelSpacing(atlas));
  const int res = atlas.resolution;
  auto xy = [res, &atlas](uint32_t t) {
    const uint32_t texel = atlas.texel_of_index[t];
    return glm::ivec2(int(texel % res), int(texel / res));
  };
  tbb::parallel_for(size_t(0), empty_texels.size(), [&](size_t e) {
    const uint32_t t = empty_texels[e];
    const std::vector<uint32_t> near = grid.Nearest(atlas.positions[t], size_t(neighbours));
    // Seven values per texel: albedo RGB, F0 RGB, alpha.
    std::array<std::vector<double>, 7> values;
    for (uint32_t i : near) {
      const glm::ivec2 p = xy(data_texels[i]);
      const Material m = maps->At(p.x, p.y);
      for (int c = 0; c < 3; ++c) {
        values[size_t(c)].push_back(m.diffuse_albedo[c]);
        values[size_t(c) + 3].push_back(m.specular_f0[c]);
      }
      values[6].push_back(m.alpha);
    }
    std::array<float, 7> median;
    for (size_t v = 0; v < values.size(); ++v) median[v] = float(Median(values[v]));
    const glm::ivec2 p = xy(t);
    maps->diffuse_albedo.SetRgb(p.x, p.y, {median[0], median[1], median[2]});
    maps->specular_f0.SetRgb(p.x, p.y, {median[3], median[4], median[5]});
    maps->ggx_alpha.At(p.x, p.y, 0) = median[6];
  });
  return empty_texels.size();
}

void FillGutterFromInside(const TexelAtlas& atlas, Image* map, int rings) {
  const int res = atlas.resolution;
  if (map->width != res || map->height != res || map->channels > 4) {
    Fail("gutter fill: a {}x{}x{} map for a {} atlas", map->width, map->height, map->channels, res);
  }
  const float spacing = TexelSpacing(atlas);
  std::vector<uint8_t> done(atlas.inside.begin(), atlas.inside.end());
  // A pass writes only texels not yet done and reads only done ones: no copy of the map.
  for (int ring = 0; ring < rings; ++ring) {
    std::vector<uint8_t> next = done;
    tbb::parallel_for(size_t(0), atlas.Count(), [&](size_t t) {
      if (done[t]) return;
      auto take = [&](size_t k, int dx, int dy) {
        return done[k] != 0 &&
               SameStretchOfSurface(atlas, t, k, std::hypot(float(dx), float(dy)), spacing);
      };
      if (SetToMeanOfAtlasNeighbours(atlas, t, take, map)) next[t] = 1;
    });
    done = std::move(next);
  }
}

}  // namespace relume
