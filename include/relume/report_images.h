// Images for the validation report: resizing, false-colour ramps, PNGs of display values,
// atlas maps as pictures, and a plain ray-cast rendering of the mesh painted with an atlas map.
#pragma once

#include <filesystem>
#include <vector>

#include <glm/glm.hpp>

#include "relume/camera.h"
#include "relume/image.h"
#include "relume/mesh.h"
#include "relume/texel_samples.h"

namespace relume::report {

// Area-average resize (for downscaling; the first 3 channels and alpha when present).
Image Resize(const Image& image, int width, int height);
// The w x h rectangle at (x, y) of an image (inside it).
Image Crop(const Image& image, int x, int y, int w, int h);
// The size that fits `image` inside max_side x max_side, keeping its aspect (never larger).
glm::ivec2 FitSize(int width, int height, int max_side);

// A perceptual colour ramp (viridis-like) for t in [0,1], display (sRGB) values.
glm::vec3 Ramp(float t);

// Writes an image of display (sRGB-encoded) values as PNG: WriteImage encodes linear values,
// so the display values are linearised first.
void WriteDisplayPng(const std::filesystem::path& path, const Image& display);

// A per-texel scalar (`values[i]` for atlas texel index i, NaN = none) as an atlas-sized
// display image through the ramp over [lo, hi]; texels without surface are light grey.
Image AtlasScalarImage(const TexelAtlas& atlas, const std::vector<float>& values, float lo,
                       float hi);

// The mesh seen from `camera`, cropped to the object and at most `width` on its long side:
// each hit painted with the atlas-sized display image `paint` (nearest texel; empty: mid
// grey) and shaded by |n.v| so the shape reads; background white. Display values.
Image RenderPainted(const Mesh& mesh, const Camera& camera, int width, const Image& paint);

// Thumbnails of `photos` (display values) in a grid `columns` wide, each `cell` pixels wide.
Image ContactSheet(const std::vector<Image>& thumbnails, int columns, int cell_width,
                   int cell_height);

}  // namespace relume::report
