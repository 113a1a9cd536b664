// Display transforms: the filmic curve's shape, exposure, and straight alpha for PNGs.
#include "relume/tone_map.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "relume/error.h"

namespace relume {
namespace {

TEST(ToneMap, FilmicIsMonotoneFromZeroAndNeverClipsEarly) {
  EXPECT_EQ(FilmicCurve(0.0f), 0.0f);
  EXPECT_EQ(FilmicCurve(-1.0f), 0.0f);
  float previous = 0.0f;
  for (float x = 0.01f; x < 64.0f; x *= 1.1f) {
    const float y = FilmicCurve(x);
    if (x < 8.0f) {
      EXPECT_GT(y, previous) << x;
    } else {
      EXPECT_GE(y, previous) << x;  // white from about 14 on
    }
    previous = y;
  }
  // Highlights roll off: 1.0 (where the clipped curve saturates) is still below white, and
  // mid-grey stays within a stop of where the clipped curve puts it.
  EXPECT_LT(FilmicCurve(1.0f), 0.9f);
  EXPECT_GT(FilmicCurve(0.18f), 0.09f);
  EXPECT_LT(FilmicCurve(0.18f), 0.18f);
}

TEST(ToneMap, ExposureAndTransparency) {
  Image rgba(2, 1, 4);
  rgba.SetRgb(0, 0, {0.1f, 0.2f, 0.3f});
  rgba.At(0, 0, 3) = 1.0f;
  rgba.SetRgb(1, 0, {0.1f, 0.05f, std::numeric_limits<float>::quiet_NaN()});  // half covered
  rgba.At(1, 0, 3) = 0.5f;

  DisplayOptions o;
  const Image plain = ToDisplay(rgba, o);
  ASSERT_EQ(plain.channels, 3);
  EXPECT_FLOAT_EQ(plain.At(0, 0, 1), 0.2f);
  EXPECT_FLOAT_EQ(plain.At(1, 0, 2), 0.0f);  // NaN becomes black

  o.exposure = 1.0;
  const Image bright = ToDisplay(rgba, o);
  EXPECT_FLOAT_EQ(bright.At(0, 0, 1), 0.4f);
  EXPECT_FLOAT_EQ(bright.At(0, 0, 2), 0.6f);

  o.exposure = 0.0;
  o.transparent = true;
  const Image straight = ToDisplay(rgba, o);
  ASSERT_EQ(straight.channels, 4);
  EXPECT_FLOAT_EQ(straight.At(1, 0, 0), 0.2f);  // premultiplied 0.1 at coverage 0.5
  EXPECT_FLOAT_EQ(straight.At(1, 0, 3), 0.5f);

  EXPECT_EQ(ParseToneCurve("filmic"), ToneCurve::kFilmic);
  EXPECT_THROW(ParseToneCurve("log"), Error);
  o.exposure = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(o.Check(), Error);
}

}  // namespace
}  // namespace relume
