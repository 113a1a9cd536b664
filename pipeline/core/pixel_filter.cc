#include "relume/pixel_filter.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "relume/brdf.h"
#include "relume/error.h"

namespace relume {

namespace {

// The four-term Blackman–Harris window over [-radius, radius], 1 at the centre.
double BlackmanHarris(double d, double radius) {
  if (std::abs(d) >= radius) return 0.0;
  const double t = 2.0 * kPi * (d / (2.0 * radius) + 0.5);
  return 0.35875 - 0.48829 * std::cos(t) + 0.14128 * std::cos(2 * t) - 0.01168 * std::cos(3 * t);
}

}  // namespace

PixelFilter::PixelFilter(float radius) : radius_(radius) {
  if (!(radius > 0.0f && radius <= 4.0f)) {
    Fail("pixel filter radius {} px is not in (0, 4]", radius);
  }
  // The CDF on a fine grid by the trapezoid rule, then inverted at kTableSize + 1 quantiles.
  constexpr int kGrid = 8192;
  std::vector<double> cdf(kGrid + 1, 0.0);
  const double step = 2.0 * radius_ / kGrid;
  for (int i = 1; i <= kGrid; ++i) {
    const double a = -radius_ + (i - 1) * step, b = a + step;
    cdf[i] = cdf[i - 1] + 0.5 * step * (BlackmanHarris(a, radius_) + BlackmanHarris(b, radius_));
  }
  for (double& c : cdf) c /= cdf.back();
  int i = 0;
  for (int k = 0; k <= kTableSize; ++k) {
    const double q = double(k) / kTableSize;
    while (i < kGrid - 1 && cdf[i + 1] < q) ++i;
    const double span = cdf[i + 1] - cdf[i];
    const double f = span > 0.0 ? std::clamp((q - cdf[i]) / span, 0.0, 1.0) : 0.0;
    inverse_cdf_[k] = float(-radius_ + (i + f) * step);
  }
}

float PixelFilter::Offset(float u) const {
  const float x = std::clamp(u, 0.0f, 1.0f) * kTableSize;
  const int k = std::min(int(x), kTableSize - 1);
  const float f = x - float(k);
  return inverse_cdf_[k] + f * (inverse_cdf_[k + 1] - inverse_cdf_[k]);
}

float PixelFilter::Weight(float d) const {
  // The window's integral over [-r, r] is 0.35875 * 2r (the cosines span whole periods).
  return float(BlackmanHarris(d, radius_) / (0.35875 * 2.0 * radius_));
}

}  // namespace relume
