#include "relume/pixel_filter.h"

#include <algorithm>
#include <cmath>

#include "relume/brdf.h"
#include "relume/error.h"

namespace relume {

namespace {

// The four-term Blackman–Harris window's coefficients.
constexpr double kA0 = 0.35875, kA1 = 0.48829, kA2 = 0.14128, kA3 = 0.01168;

// The window's phase at offset d: 0 at -radius, 2 pi at +radius.
double Phase(double d, double radius) { return kPi * (d / radius + 1.0); }

// The window over [-radius, radius], 1 at the centre.
double BlackmanHarris(double d, double radius) {
  if (std::abs(d) >= radius) return 0.0;
  const double t = Phase(d, radius);
  return kA0 - kA1 * std::cos(t) + kA2 * std::cos(2 * t) - kA3 * std::cos(3 * t);
}

}  // namespace

PixelFilter::PixelFilter(float radius) : radius_(radius) {
  if (!(radius > 0.0f && radius <= kMaxRadius)) {
    Fail("pixel filter radius {} px is not in (0, {}]", radius, kMaxRadius);
  }
  // The CDF is monotone and known in closed form: each quantile's offset by bisection.
  inverse_cdf_.front() = -radius_;
  inverse_cdf_.back() = radius_;
  for (int k = 1; k < kTableSize; ++k) {
    const double q = double(k) / kTableSize;
    double lo = -radius_, hi = radius_;
    for (int iteration = 0; iteration < 48; ++iteration) {
      const double mid = 0.5 * (lo + hi);
      (Cdf(mid) < q ? lo : hi) = mid;
    }
    inverse_cdf_[size_t(k)] = float(0.5 * (lo + hi));
  }
}

double PixelFilter::Cdf(double d) const {
  if (d <= -radius_) return 0.0;
  if (d >= radius_) return 1.0;
  // The window's integral in its phase t (dd = radius / pi dt), over its whole, 2 pi kA0.
  const double t = Phase(d, radius_);
  return (kA0 * t - kA1 * std::sin(t) + kA2 * std::sin(2 * t) / 2 - kA3 * std::sin(3 * t) / 3) /
         (2 * kPi * kA0);
}

float PixelFilter::Offset(float u) const {
  const float x = std::clamp(u, 0.0f, 1.0f) * kTableSize;
  const int k = std::min(int(x), kTableSize - 1);
  const float f = x - float(k);
  return inverse_cdf_[k] + f * (inverse_cdf_[k + 1] - inverse_cdf_[k]);
}

float PixelFilter::Weight(float d) const {
  // The window's integral over [-r, r] is kA0 * 2r (the cosines span whole periods).
  return float(BlackmanHarris(d, radius_) / (kA0 * 2.0 * radius_));
}

}  // namespace relume
