#include "relume/tone_map.h"

#include <algorithm>
#include <cmath>

#include "relume/error.h"

namespace relume {

ToneCurve ParseToneCurve(const std::string& name) {
  if (name == "srgb") return ToneCurve::kClip;
  if (name == "filmic") return ToneCurve::kFilmic;
  Fail("unknown tone curve \"{}\" (srgb or filmic)", name);
}

const char* ToneCurveName(ToneCurve curve) {
  return curve == ToneCurve::kFilmic ? "filmic" : "srgb";
}

void DisplayOptions::Check() const {
  if (!(std::abs(exposure) <= 30)) Fail("--exposure must be in [-30, 30] EV");
}

float FilmicCurve(float x) {
  // Narkowicz's rational fit of the ACES reference rendering transform, on display-linear
  // output (the sRGB transfer curve follows in WriteImage). The 0.6 brings ACES' exposure
  // convention back to ours, so that mid-grey 0.18 maps near where the clipped curve has it.
  x = std::max(0.0f, x) * 0.6f;
  constexpr float a = 2.51f, b = 0.03f, c = 2.43f, d = 0.59f, e = 0.14f;
  return std::clamp(x * (a * x + b) / (x * (c * x + d) + e), 0.0f, 1.0f);
}

Image ToDisplay(const Image& rgba, const DisplayOptions& options) {
  if (rgba.channels != 4) Fail("ToDisplay expects an RGBA rendering");
  const int channels = options.transparent ? 4 : 3;
  Image out(rgba.width, rgba.height, channels);
  const float scale = float(std::exp2(options.exposure));
  for (int y = 0; y < rgba.height; ++y) {
    for (int x = 0; x < rgba.width; ++x) {
      glm::vec3 rgb = rgba.Rgb(x, y) * scale;
      const float alpha = std::clamp(rgba.At(x, y, 3), 0.0f, 1.0f);
      // A rendering's colour is premultiplied by its coverage; a PNG's alpha is straight.
      if (options.transparent && alpha > 0) rgb /= alpha;
      for (int c = 0; c < 3; ++c) {
        const float v = std::isfinite(rgb[c]) ? rgb[c] : 0.0f;
        rgb[c] = options.curve == ToneCurve::kFilmic ? FilmicCurve(v) : std::clamp(v, 0.0f, 1.0f);
      }
      out.SetRgb(x, y, rgb);
      if (options.transparent) out.At(x, y, 3) = alpha;
    }
  }
  return out;
}

}  // namespace relume
