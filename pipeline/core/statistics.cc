#include "relume/statistics.h"

#include <algorithm>
#include <cmath>

namespace relume {

double Percentile(std::vector<double> values, double p) {
  if (values.empty()) return std::nan("");
  const size_t k = std::min(values.size() - 1, size_t(p * double(values.size() - 1) + 0.5));
  std::nth_element(values.begin(), values.begin() + long(k), values.end());
  return values[k];
}

}  // namespace relume
