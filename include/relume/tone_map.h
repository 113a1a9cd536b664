// From a linear rendering to what a screen shows: exposure, a tone curve, and the background's
// alpha. The EXR a render writes stays scene-linear; these only shape the PNG and video frames.
#pragma once

#include <string>

#include "relume/image.h"

namespace relume {

enum class ToneCurve {
  kClip,    // linear values clipped to [0, 1], as a camera's sRGB JPEG
  kFilmic,  // ACES filmic (Narkowicz 2015 fit): highlights roll off instead of clipping
};
ToneCurve ParseToneCurve(const std::string& name);  // "srgb" or "filmic"
const char* ToneCurveName(ToneCurve curve);

struct DisplayOptions {
  double exposure = 0.0;  // EV: linear values are scaled by 2^exposure
  ToneCurve curve = ToneCurve::kClip;
  bool transparent = false;  // keep alpha (PNG with a transparent background)

  void Check() const;
};

// The ACES filmic curve on one linear value: 0 -> 0, monotone, asymptote 1 (x -> inf).
float FilmicCurve(float x);

// Display-linear RGB (or RGBA with `transparent`, straight alpha) in [0, 1] from a linear,
// premultiplied RGBA rendering, for WriteImage's sRGB encoding.
Image ToDisplay(const Image& rgba, const DisplayOptions& options);

}  // namespace relume
