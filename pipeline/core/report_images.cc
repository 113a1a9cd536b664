#include "relume/report_images.h"

#include <algorithm>
#include <cmath>

#include <tbb/parallel_for.h>

#include "relume/raycast.h"

namespace relume::report {

Image Resize(const Image& image, int width, int height) {
  Image out(width, height, image.channels);
  const double sx = double(image.width) / width, sy = double(image.height) / height;
  tbb::parallel_for(0, height, [&](int y) {
    const int y0 = int(std::floor(y * sy)), y1 = std::max(y0 + 1, int(std::ceil((y + 1) * sy)));
    for (int x = 0; x < width; ++x) {
      const int x0 = int(std::floor(x * sx)), x1 = std::max(x0 + 1, int(std::ceil((x + 1) * sx)));
      for (int c = 0; c < image.channels; ++c) {
        double sum = 0;
        int n = 0;
        for (int yy = y0; yy < std::min(y1, image.height); ++yy) {
          for (int xx = x0; xx < std::min(x1, image.width); ++xx) {
            sum += image.At(xx, yy, c);
            ++n;
          }
        }
        out.At(x, y, c) = n ? float(sum / n) : 0.0f;
      }
    }
  });
  return out;
}

Image Crop(const Image& image, int x, int y, int w, int h) {
  Image out(w, h, image.channels);
  for (int yy = 0; yy < h; ++yy) {
    for (int xx = 0; xx < w; ++xx) {
      for (int c = 0; c < image.channels; ++c) out.At(xx, yy, c) = image.At(x + xx, y + yy, c);
    }
  }
  return out;
}

glm::ivec2 FitSize(int width, int height, int max_side) {
  if (max_side <= 0 || std::max(width, height) <= max_side) return {width, height};
  const double s = double(max_side) / std::max(width, height);
  return {std::max(1, int(std::lround(width * s))), std::max(1, int(std::lround(height * s)))};
}

glm::vec3 Ramp(float t) {
  // Viridis at 5 stops, linearly interpolated (display values).
  static const glm::vec3 stops[] = {{0.267f, 0.005f, 0.329f},
                                    {0.231f, 0.322f, 0.545f},
                                    {0.128f, 0.567f, 0.551f},
                                    {0.369f, 0.789f, 0.383f},
                                    {0.993f, 0.906f, 0.144f}};
  if (!std::isfinite(t)) return glm::vec3(0.85f);
  const float f = std::clamp(t, 0.0f, 1.0f) * 4.0f;
  const int i = std::min(int(f), 3);
  return glm::mix(stops[i], stops[i + 1], f - float(i));
}

void WriteDisplayPng(const std::filesystem::path& path, const Image& display) {
  Image linear = display;
  for (size_t i = 0; i < linear.pixels.size(); ++i) {
    // Alpha (4th channel) is not colour-encoded.
    if (linear.channels == 4 && i % 4 == 3) continue;
    linear.pixels[i] = SrgbToLinear(std::clamp(linear.pixels[i], 0.0f, 1.0f));
  }
  WriteImage(path, linear);
}

Image AtlasScalarImage(const TexelAtlas& atlas, const std::vector<float>& values, float lo,
                       float hi) {
  Image out(atlas.resolution, atlas.resolution, 3, 0.92f);
  for (size_t i = 0; i < atlas.Count() && i < values.size(); ++i) {
    const uint32_t texel = atlas.texel_of_index[i];
    const float t = (values[i] - lo) / std::max(hi - lo, 1e-12f);
    out.SetRgb(int(texel % atlas.resolution), int(texel / atlas.resolution), Ramp(t));
  }
  return out;
}

Image RenderPainted(const Mesh& mesh, const Camera& camera, int width, const Image& paint) {
  // Rendered at 3x the asked size, cropped to the object, then averaged down to `width`: the
  // object fills the picture, with anti-aliased edges.
  const glm::ivec2 size = {
      3 * width, 3 * width * camera.intrinsics.height / std::max(camera.intrinsics.width, 1)};
  Camera view = camera;
  view.intrinsics = camera.intrinsics.Rescaled(size.x, size.y);
  const RayScene scene(mesh);
  Image out(size.x, size.y, 3, 1.0f);
  std::vector<uint8_t> hits(size_t(size.x) * size.y, 0);
  const glm::vec3 origin(view.Center());
  tbb::parallel_for(0, size.y, [&](int y) {
    for (int x = 0; x < size.x; ++x) {
      const glm::vec3 dir(view.PixelRay({x + 0.5, y + 0.5}));
      const RayHit hit = scene.Intersect(origin, dir);
      if (!hit.hit) continue;
      const glm::vec3 n = mesh.NormalAt(hit.face, hit.u, hit.v);
      const float shade = 0.35f + 0.65f * std::abs(glm::dot(n, dir));
      glm::vec3 colour(0.75f);
      if (!paint.Empty() && mesh.HasUVs()) {
        const glm::vec2 t = UvToTexel(mesh.UvAt(hit.face, hit.u, hit.v), paint.width);
        colour = paint.Rgb(std::clamp(int(t.x), 0, paint.width - 1),
                           std::clamp(int(t.y), 0, paint.height - 1));
      }
      out.SetRgb(x, y, colour * shade);
      hits[size_t(y) * size.x + x] = 1;
    }
  });
  // Crop to the object with a margin, so it fills the picture.
  int x0 = size.x, y0 = size.y, x1 = -1, y1 = -1;
  for (int y = 0; y < size.y; ++y) {
    for (int x = 0; x < size.x; ++x) {
      if (!hits[size_t(y) * size.x + x]) continue;
      x0 = std::min(x0, x), x1 = std::max(x1, x), y0 = std::min(y0, y), y1 = std::max(y1, y);
    }
  }
  if (x1 < 0) return out;
  const int margin = std::max(4, (std::max(x1 - x0, y1 - y0)) / 12);
  x0 = std::max(0, x0 - margin), y0 = std::max(0, y0 - margin);
  x1 = std::min(size.x - 1, x1 + margin), y1 = std::min(size.y - 1, y1 + margin);
  const Image crop = Crop(out, x0, y0, x1 - x0 + 1, y1 - y0 + 1);
  const glm::ivec2 shown = FitSize(crop.width, crop.height, width);
  return Resize(crop, shown.x, shown.y);
}

Image ContactSheet(const std::vector<Image>& thumbnails, int columns, int cell_width,
                   int cell_height) {
  const int gap = 4;
  const int rows = int((thumbnails.size() + columns - 1) / columns);
  Image sheet(columns * (cell_width + gap) + gap, std::max(rows, 1) * (cell_height + gap) + gap, 3,
              1.0f);
  for (size_t i = 0; i < thumbnails.size(); ++i) {
    const Image& t = thumbnails[i];
    const int ox = gap + int(i % columns) * (cell_width + gap) + (cell_width - t.width) / 2;
    const int oy = gap + int(i / columns) * (cell_height + gap) + (cell_height - t.height) / 2;
    for (int y = 0; y < t.height && oy + y < sheet.height; ++y) {
      for (int x = 0; x < t.width && ox + x < sheet.width; ++x) {
        sheet.SetRgb(ox + x, oy + y, t.Rgb(x, y));
      }
    }
  }
  return sheet;
}

}  // namespace relume::report
