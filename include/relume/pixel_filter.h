// How a rendered pixel gathers light around its centre: a Blackman–Harris window, the family of
// Cycles' default filter, by which the synthetic shoots' renders were made. Its radius matters at
// silhouettes, where a narrower filter than the truth's draws every slanted edge as a staircase
// against the truth's smooth ramp (RenderOptions::pixel_filter_radius says how it was chosen).
#pragma once

#include <array>

namespace relume {

class PixelFilter {
 public:
  // The widest window accepted (px): wider ones blur more than any renderer's default filter.
  static constexpr float kMaxRadius = 4.0f;
  // The window over [-radius, radius] px, along each axis (the filter is separable); fails
  // unless radius is in (0, kMaxRadius].
  explicit PixelFilter(float radius);
  // The sub-pixel offset (px, one axis) at quantile u in [0, 1]: offsets drawn through it from
  // uniform u are distributed as the window, so every camera ray weighs alike (importance
  // sampling, as Cycles does, rather than weighting uniform rays by the window).
  float Offset(float u) const;
  float Radius() const { return radius_; }
  // The window at offset d (px), normalised to integrate to 1; zero beyond the radius.
  float Weight(float d) const;
  // The window's integral from -radius to d, in closed form: 0 before the window, 1 after it.
  double Cdf(double d) const;

 private:
  static constexpr int kTableSize = 512;
  float radius_;
  std::array<float, kTableSize + 1> inverse_cdf_{};
};

}  // namespace relume
