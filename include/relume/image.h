// Float images read and written through OpenImageIO; sRGB <-> linear; bilinear lookup.
#pragma once

#include <cstdint>
#include <filesystem>
#include <vector>

#include <glm/glm.hpp>

namespace relume {

struct Image {
  int width = 0;
  int height = 0;
  int channels = 0;
  std::vector<float> pixels;  // row-major, row 0 = top, interleaved channels

  Image() = default;
  Image(int w, int h, int c, float fill = 0.0f);
  bool Empty() const { return pixels.empty(); }
  float& At(int x, int y, int c) { return pixels[(size_t(y) * width + x) * channels + c]; }
  float At(int x, int y, int c) const { return pixels[(size_t(y) * width + x) * channels + c]; }
  glm::vec3 Rgb(int x, int y) const {  // inline: the inner loop of every lookup
    const float* p = &pixels[(size_t(y) * width + x) * channels];
    return channels >= 3 ? glm::vec3(p[0], p[1], p[2]) : glm::vec3(p[0]);
  }
  void SetRgb(int x, int y, const glm::vec3& rgb);
  // Bilinear lookup at a continuous pixel position (pixel centres at +0.5), clamped to edges.
  glm::vec3 BilinearRgb(double x, double y) const;
  float Bilinear(double x, double y, int c) const;
  // Catmull–Rom bicubic lookup: sharper than bilinear, for resampling photos onto texels.
  glm::vec3 CubicRgb(double x, double y) const;
};

// Rec. 709 (sRGB primaries) luminance of a linear colour.
inline float Luminance(const glm::vec3& linear) {
  return 0.2126f * linear.x + 0.7152f * linear.y + 0.0722f * linear.z;
}

float SrgbToLinear(float v);
float LinearToSrgb(float v);
// One value of a PNG/JPEG: 8-bit sRGB of the clipped linear value (alpha: linear).
uint8_t EncodeSrgb8(float linear, bool is_alpha = false);

// Photo::saturated and Observation::saturated: every channel clipped.
constexpr uint8_t kAllChannelsClipped = 7;

// A photo as the pipeline sees it: linear radiance, plus which pixels were clipped.
struct Photo {
  Image linear;  // RGB, linear
  // Per pixel, bit c set where channel c reached the top of the encoding (a grey photo sets
  // all three): a highlight on a blue glaze clips blue long before red.
  std::vector<uint8_t> saturated;
};

// Reads any image OpenImageIO reads. 8-bit and 16-bit files are treated as sRGB-encoded
// unless `assume_linear`; float files (EXR) as linear. Errors name the file.
Image ReadImage(const std::filesystem::path& path, bool assume_linear = false);
Photo ReadPhoto(const std::filesystem::path& path);
// Image size without reading the pixels.
glm::ivec2 ReadImageSize(const std::filesystem::path& path);

// Writes by extension: .exr as linear half (or float when `full_float`), .png/.jpg as 8-bit
// sRGB of the clipped linear values. Atomic: temporary name, then rename.
void WriteImage(const std::filesystem::path& path, const Image& image, bool full_float = false);

}  // namespace relume
