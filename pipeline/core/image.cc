// Image I/O through OpenImageIO. Integer files are decoded from sRGB with a lookup table (8-bit)
// or the exact curve (16-bit); float files pass through. Writes go to a temporary sibling that
// keeps the real extension (OIIO picks the format from it), then are renamed into place.
#include "relume/image.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <memory>
#include <string>
#include <system_error>

#include <OpenImageIO/imageio.h>
#include <spdlog/spdlog.h>

#include "relume/error.h"
#include "relume/files.h"
#include "relume/oiio_open.h"

namespace relume {
namespace {

namespace fs = std::filesystem;

constexpr int kMaxSide = 30000;
constexpr uint64_t kMaxPixels = 400'000'000;

// Decoded 8-bit sRGB values; built once, thread-safe by static initialisation.
const std::array<float, 256>& Srgb8Table() {
  static const std::array<float, 256> table = [] {
    std::array<float, 256> t{};
    for (int i = 0; i < 256; ++i) t[i] = SrgbToLinear(i / 255.0f);
    return t;
  }();
  return table;
}

// Pixels as stored in the file (before any decoding), so that ReadPhoto can test the
// encoded values for clipping and ReadImage can decode 8-bit data through the table.
struct RawImage {
  int width = 0, height = 0, channels = 0;
  int alpha = -1;              // alpha channel index: never sRGB-decoded
  OIIO::TypeDesc type;         // UINT8, UINT16 or FLOAT
  std::vector<uint8_t> bytes;  // width * height * channels values of `type`
  size_t Count() const { return size_t(width) * height * channels; }
};

std::string OiioError() {
  std::string message = OIIO::geterror();
  return message.empty() ? "unknown OpenImageIO error" : message;
}

// Opens `path` and validates its header; every failure names the file.
std::unique_ptr<OIIO::ImageInput> OpenChecked(const fs::path& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) Fail("image {}: file does not exist", path.string());
  if (!fs::is_regular_file(path, ec)) Fail("image {}: not a regular file", path.string());
  const auto size = fs::file_size(path, ec);
  if (ec) Fail("image {}: cannot read file size: {}", path.string(), ec.message());
  if (size == 0) Fail("image {}: file is empty (0 bytes)", path.string());
  // Keep PNG/TIFF colour straight (unassociated): OIIO would otherwise premultiply by alpha.
  OIIO::ImageSpec config;
  config.attribute("oiio:UnassociatedAlpha", 1);
  auto input = OpenImageInput(path, &config);
  if (!input) Fail("image {}: cannot open as an image: {}", path.string(), OiioError());
  const OIIO::ImageSpec& spec = input->spec();
  if (spec.width <= 0 || spec.height <= 0 || spec.nchannels <= 0) {
    Fail("image {}: empty image ({}x{}, {} channels)", path.string(), spec.width, spec.height,
         spec.nchannels);
  }
  if (spec.width > kMaxSide || spec.height > kMaxSide ||
      uint64_t(spec.width) * uint64_t(spec.height) > kMaxPixels || spec.nchannels > 64) {
    Fail("image {}: refusing absurd size {}x{} with {} channels", path.string(), spec.width,
         spec.height, spec.nchannels);
  }
  return input;
}

RawImage ReadRaw(const fs::path& path) {
  auto input = OpenChecked(path);
  const OIIO::ImageSpec& spec = input->spec();
  RawImage raw;
  raw.width = spec.width;
  raw.height = spec.height;
  raw.channels = spec.nchannels;
  raw.alpha = spec.alpha_channel;
  if (raw.alpha < 0 && (raw.channels == 2 || raw.channels == 4)) raw.alpha = raw.channels - 1;
  const OIIO::TypeDesc::BASETYPE base = OIIO::TypeDesc::BASETYPE(spec.format.basetype);
  if (base == OIIO::TypeDesc::UINT8 || base == OIIO::TypeDesc::INT8) {
    raw.type = OIIO::TypeDesc::UINT8;
  } else if (base == OIIO::TypeDesc::UINT16 || base == OIIO::TypeDesc::INT16) {
    raw.type = OIIO::TypeDesc::UINT16;
  } else {
    raw.type = OIIO::TypeDesc::FLOAT;  // half, float, double, and 32-bit ints (OIIO-normalised)
  }
  raw.bytes.resize(raw.Count() * raw.type.size());
  if (!input->read_image(0, 0, 0, raw.channels, raw.type, raw.bytes.data())) {
    Fail("image {}: cannot read pixels (truncated or corrupt?): {}", path.string(),
         input->geterror());
  }
  // Some readers (libjpeg on a truncated file) fill in the rest and only record an error.
  if (input->has_error()) {
    Fail("image {}: corrupt or truncated: {}", path.string(), input->geterror());
  }
  input->close();
  return raw;
}

bool IsEncoded(const RawImage& raw) { return raw.type != OIIO::TypeDesc::FLOAT; }

// Normalised encoded value of element i (integer types / max; float as stored).
float EncodedValue(const RawImage& raw, size_t i) {
  switch (raw.type.basetype) {
    case OIIO::TypeDesc::UINT8:
      return raw.bytes[i] / 255.0f;
    case OIIO::TypeDesc::UINT16: {
      uint16_t v;
      std::memcpy(&v, raw.bytes.data() + 2 * i, 2);
      return v / 65535.0f;
    }
    default: {
      float v;
      std::memcpy(&v, raw.bytes.data() + 4 * i, 4);
      return v;
    }
  }
}

// Linear value of element i: integer data is sRGB-decoded unless `linear` (alpha always is).
float LinearValue(const RawImage& raw, size_t i, bool linear) {
  if (raw.type == OIIO::TypeDesc::UINT8 && !linear) return Srgb8Table()[raw.bytes[i]];
  const float v = EncodedValue(raw, i);
  return IsEncoded(raw) && !linear ? SrgbToLinear(v) : v;
}

std::string LowerExtension(const fs::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return char(std::tolower(c)); });
  return ext;
}

void SetChannelNames(OIIO::ImageSpec* spec) {
  if (spec->nchannels == 1) spec->channelnames = {"Y"};
  if (spec->nchannels == 2) {
    spec->channelnames = {"Y", "A"};
    spec->alpha_channel = 1;
  }
}

// Shared by Bilinear and BilinearRgb: the four neighbouring element offsets and weights.
struct BilinearTaps {
  size_t index[4];
  float weight[4];
};

BilinearTaps ComputeTaps(const Image& image, double x, double y) {
  const double fx = x - 0.5, fy = y - 0.5;
  const double x0f = std::floor(fx), y0f = std::floor(fy);
  const float wx = float(fx - x0f), wy = float(fy - y0f);
  auto clamp_x = [&](double v) { return size_t(std::clamp(v, 0.0, double(image.width - 1))); };
  auto clamp_y = [&](double v) { return size_t(std::clamp(v, 0.0, double(image.height - 1))); };
  const size_t x0 = clamp_x(x0f), x1 = clamp_x(x0f + 1), y0 = clamp_y(y0f), y1 = clamp_y(y0f + 1);
  const size_t w = size_t(image.width), c = size_t(image.channels);
  return {{(y0 * w + x0) * c, (y0 * w + x1) * c, (y1 * w + x0) * c, (y1 * w + x1) * c},
          {(1 - wx) * (1 - wy), wx * (1 - wy), (1 - wx) * wy, wx * wy}};
}

}  // namespace

Image::Image(int w, int h, int c, float fill)
    : width(w),
      height(h),
      channels(c),
      pixels(size_t(std::max(w, 0)) * std::max(h, 0) * std::max(c, 0), fill) {}

void Image::SetRgb(int x, int y, const glm::vec3& rgb) {
  float* p = &pixels[(size_t(y) * width + x) * channels];
  if (channels >= 3) {
    p[0] = rgb.x;
    p[1] = rgb.y;
    p[2] = rgb.z;
  } else {
    p[0] = (rgb.x + rgb.y + rgb.z) / 3.0f;
  }
}

float Image::Bilinear(double x, double y, int c) const {
  if (Empty()) return 0.0f;
  const BilinearTaps taps = ComputeTaps(*this, x, y);
  float sum = 0.0f;
  for (int k = 0; k < 4; ++k) sum += taps.weight[k] * pixels[taps.index[k] + c];
  return sum;
}

glm::vec3 Image::BilinearRgb(double x, double y) const {
  if (Empty()) return glm::vec3(0.0f);
  const BilinearTaps taps = ComputeTaps(*this, x, y);
  glm::vec3 sum(0.0f);
  for (int k = 0; k < 4; ++k) {
    const float* p = &pixels[taps.index[k]];
    sum += taps.weight[k] * (channels >= 3 ? glm::vec3(p[0], p[1], p[2]) : glm::vec3(p[0]));
  }
  return sum;
}

glm::vec3 Image::CubicRgb(double x, double y) const {
  if (Empty()) return glm::vec3(0.0f);
  const double fx = x - 0.5, fy = y - 0.5;
  const int x0 = int(std::floor(fx)), y0 = int(std::floor(fy));
  const float tx = float(fx - x0), ty = float(fy - y0);
  auto weights = [](float t, float w[4]) {  // Catmull–Rom (a = -0.5)
    const float t2 = t * t, t3 = t2 * t;
    w[0] = -0.5f * t3 + t2 - 0.5f * t;
    w[1] = 1.5f * t3 - 2.5f * t2 + 1.0f;
    w[2] = -1.5f * t3 + 2.0f * t2 + 0.5f * t;
    w[3] = 0.5f * t3 - 0.5f * t2;
  };
  float wx[4], wy[4];
  weights(tx, wx);
  weights(ty, wy);
  glm::vec3 sum(0.0f);
  for (int j = 0; j < 4; ++j) {
    const int py = std::clamp(y0 - 1 + j, 0, height - 1);
    for (int i = 0; i < 4; ++i) {
      const int px = std::clamp(x0 - 1 + i, 0, width - 1);
      const float* p = &pixels[(size_t(py) * width + px) * channels];
      sum += wx[i] * wy[j] * (channels >= 3 ? glm::vec3(p[0], p[1], p[2]) : glm::vec3(p[0]));
    }
  }
  return sum;
}

float SrgbToLinear(float v) {
  return v <= 0.04045f ? v / 12.92f : std::pow((v + 0.055f) / 1.055f, 2.4f);
}

float LinearToSrgb(float v) {
  return v <= 0.0031308f ? v * 12.92f : 1.055f * std::pow(v, 1.0f / 2.4f) - 0.055f;
}

uint8_t EncodeSrgb8(float linear, bool is_alpha) {
  if (!(linear > 0.0f)) return 0;  // also maps NaN to 0
  const float v = is_alpha ? std::min(linear, 1.0f) : LinearToSrgb(std::min(linear, 1.0f));
  return uint8_t(std::lround(v * 255.0f));
}

Image ReadImage(const fs::path& path, bool assume_linear) {
  const RawImage raw = ReadRaw(path);
  Image image(raw.width, raw.height, raw.channels);
  const size_t n = raw.Count();
  if (raw.type == OIIO::TypeDesc::FLOAT) {
    std::memcpy(image.pixels.data(), raw.bytes.data(), n * sizeof(float));
  } else {
    for (size_t i = 0; i < n; ++i) {
      const bool is_alpha = int(i % raw.channels) == raw.alpha;
      image.pixels[i] = LinearValue(raw, i, assume_linear || is_alpha);
    }
  }
  return image;
}

Photo ReadPhoto(const fs::path& path) {
  const RawImage raw = ReadRaw(path);
  // Grey (+alpha) photos are replicated to RGB; extra channels (alpha) are dropped.
  const int colour = raw.channels >= 3 ? 3 : 1;
  const float top = raw.type == OIIO::TypeDesc::FLOAT ? 0.999f : 254.0f / 255.0f - 1e-6f;
  Photo photo;
  photo.linear = Image(raw.width, raw.height, 3);
  photo.saturated.assign(size_t(raw.width) * raw.height, 0);
  const size_t pixel_count = photo.saturated.size();
  for (size_t p = 0; p < pixel_count; ++p) {
    const size_t base = p * raw.channels;
    float* out = &photo.linear.pixels[p * 3];
    uint8_t clipped = 0;
    for (int c = 0; c < colour; ++c) {
      if (EncodedValue(raw, base + c) >= top) clipped |= uint8_t(1u << c);
      out[c] = LinearValue(raw, base + c, false);
    }
    if (colour == 1) {
      out[1] = out[2] = out[0];
      clipped = clipped ? kAllChannelsClipped : 0;
    }
    photo.saturated[p] = clipped;
  }
  return photo;
}

glm::ivec2 ReadImageSize(const fs::path& path) {
  auto input = OpenChecked(path);
  const OIIO::ImageSpec& spec = input->spec();
  const glm::ivec2 size(spec.width, spec.height);
  // Cameras (relume's, COLMAP's, Metashape's) refer to the stored pixel grid; EXIF that says
  // otherwise is reported, not obeyed.
  const int orientation = spec.get_int_attribute("Orientation", 1);
  if (orientation != 1) {
    spdlog::warn(
        "image {}: EXIF orientation {} is ignored; cameras refer to the stored {}x{} "
        "pixels",
        path.string(), orientation, size.x, size.y);
  }
  const int exif_w = spec.get_int_attribute("Exif:PixelXDimension", 0);
  const int exif_h = spec.get_int_attribute("Exif:PixelYDimension", 0);
  if (exif_w > 0 && exif_h > 0 && (exif_w != size.x || exif_h != size.y)) {
    spdlog::warn("image {}: EXIF says {}x{} but the image is {}x{}; using the pixels",
                 path.string(), exif_w, exif_h, size.x, size.y);
  }
  input->close();
  return size;
}

void WriteImage(const fs::path& path, const Image& image, bool full_float) {
  if (image.width <= 0 || image.height <= 0 || image.channels <= 0 ||
      image.pixels.size() != size_t(image.width) * image.height * image.channels) {
    Fail("image {}: cannot write an empty or inconsistent image ({}x{}, {} channels, {} values)",
         path.string(), image.width, image.height, image.channels, image.pixels.size());
  }
  const std::string ext = LowerExtension(path);
  const bool exr = ext == ".exr";
  const bool jpeg = ext == ".jpg" || ext == ".jpeg";
  if (!exr && !jpeg && ext != ".png") {
    Fail("image {}: unsupported output extension '{}' (use .exr, .png or .jpg)", path.string(),
         ext);
  }
  // JPEG has no alpha: keep colour only (grey for 1-2 channels, RGB otherwise).
  const int channels = !jpeg ? image.channels : image.channels >= 3 ? 3 : 1;
  const int alpha = channels == 4 ? 3 : channels == 2 ? 1 : -1;
  OIIO::ImageSpec spec(
      image.width, image.height, channels,
      exr ? (full_float ? OIIO::TypeDesc::FLOAT : OIIO::TypeDesc::HALF) : OIIO::TypeDesc::UINT8);
  SetChannelNames(&spec);
  if (exr) {
    spec.attribute("compression", "zip");
    // OpenImageIO stamps the write time otherwise: same pixels must give the same bytes
    // (bit-identical bundles, up-to-date checks by checksum).
    spec.attribute("DateTime", "1970:01:01 00:00:00");
  }
  if (jpeg) spec.attribute("Compression", "jpeg:95");
  if (!exr) {
    spec.attribute("oiio:ColorSpace", "sRGB");
    spec.attribute("oiio:UnassociatedAlpha", 1);  // our colour is straight, not premultiplied
  }

  const size_t pixel_count = size_t(image.width) * image.height;
  std::vector<uint8_t> byte_data;
  const void* data = image.pixels.data();
  OIIO::TypeDesc data_type = OIIO::TypeDesc::FLOAT;
  if (!exr) {
    byte_data.resize(pixel_count * channels);
    for (size_t p = 0; p < pixel_count; ++p) {
      for (int c = 0; c < channels; ++c) {
        byte_data[p * channels + c] = EncodeSrgb8(image.pixels[p * image.channels + c], c == alpha);
      }
    }
    data = byte_data.data();
    data_type = OIIO::TypeDesc::UINT8;
  }

  // OIIO chooses the writer by extension, so the temporary name must end with the real one.
  fs::path temp = TemporarySibling(path);
  if (temp.extension() != path.extension()) temp += path.extension();
  auto output = OIIO::ImageOutput::create(temp.string());
  if (!output) Fail("image {}: no writer for this format: {}", path.string(), OiioError());
  bool ok =
      output->open(temp.string(), spec) && output->write_image(data_type, data) && output->close();
  if (!ok) {
    const std::string message = output->geterror();
    output.reset();
    std::error_code ec;
    fs::remove(temp, ec);
    Fail("image {}: write failed: {}", path.string(), message);
  }
  output.reset();
  std::error_code ec;
  fs::rename(temp, path, ec);
  if (ec) {
    std::error_code ignored;
    fs::remove(temp, ignored);
    Fail("image {}: cannot rename temporary file into place: {}", path.string(), ec.message());
  }
}

}  // namespace relume
