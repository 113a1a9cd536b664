// Inline SVG plots for the validation report (no JavaScript libraries): histograms and the
// camera positions around the object seen from above and from the side.
#pragma once

#include <string>
#include <vector>

#include <glm/glm.hpp>

namespace relume::report {

struct HistogramSpec {
  std::string title;
  std::string x_label;
  double lo = 0, hi = 1;  // values outside are counted in the first / last bin
  int bins = 40;
  std::string colour = "#4a78b5";
};
// Empty `values` give a plot that says "no values".
std::string Histogram(const std::vector<double>& values, const HistogramSpec& spec);

struct CameraMark {
  glm::dvec3 center{0.0};
  glm::dvec3 forward{0.0, 0.0, 1.0};
  int state = 0;  // 0 registered (used), 1 held out, 2 other
};
// Plan (x, y) and elevation (x, z) views of the cameras with the object's bounding box
// (skipped when `box_min` > `box_max`), Z up.
std::string CameraPlot(const std::vector<CameraMark>& cameras, const glm::dvec3& box_min,
                       const glm::dvec3& box_max);

}  // namespace relume::report
