// The fit's second pass (METHOD §2): what a texel's fit is pulled towards, taken from the first
// pass's fits of its neighbours — the same stretch of surface, or the same material seen better.
#pragma once

#include <vector>

#include "relume/fitting.h"
#include "relume/texel_samples.h"

namespace relume {

// The second pass's prior for texel t from the first pass's `fits`: the median F0 and alpha
// of its fitted neighbours, and the normal of a plane fitted to their normals, over
// neighbours on the same stretch of surface only (`spacing`: TexelSpacing). `base` where
// there are too few.
TexelPrior NeighbourhoodPrior(const TexelAtlas& atlas, const std::vector<TexelFit>& fits, size_t t,
                              float spacing, const FitOptions& options, const TexelPrior& base);

// The region prior of a texel whose own samples missed its specular peak: `local` with the
// median F0 and alpha of the well-sampled texels of its diffuse albedo within
// `region_radius` (FitOptions), as a metal where theirs is. False where it has none.
bool RegionPrior(const TexelAtlas& atlas, const std::vector<TexelFit>& fits, size_t t,
                 const FitOptions& options, const TexelPrior& local, TexelPrior* prior);

}  // namespace relume
