// relume's own UV atlas: charts grown over faces within a normal cone around each seed,
// each chart projected orthographically onto the plane of its mean normal (no face flips: every
// face faces the projection axis), rotated to its principal axes and packed by shelves
// (tallest first) into the unit square with a margin, at one texel density for the whole mesh.
#pragma once

#include <cstddef>

#include "relume/mesh.h"

namespace relume {

struct UvAtlasOptions {
  double max_cone_deg = 55;    // largest angle of a face normal to its chart's axis
  int resolution_hint = 1024;  // texels per side the atlas is meant for (sets the margin)
  double margin_texels = 3;    // empty texels around every chart
};

struct UvAtlasReport {
  size_t charts = 0;
  double utilisation = 0;  // charts' UV area / unit square
};

// Fills mesh->corner_uvs (3 per face, every UV in [0,1]); charts never overlap.
UvAtlasReport BuildUvAtlas(Mesh* mesh, const UvAtlasOptions& options = {});

}  // namespace relume
