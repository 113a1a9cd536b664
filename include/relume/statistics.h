// Order statistics of a sample, so every median and percentile relume reports means the same.
#pragma once

#include <utility>
#include <vector>

namespace relume {

// The nearest-rank p-quantile (p in [0, 1]: element round(p·(n−1)) of the sorted values);
// NaN for an empty sample.
double Percentile(std::vector<double> values, double p);

// The upper median (element n/2 of the sorted values); NaN for an empty sample.
inline double Median(std::vector<double> values) { return Percentile(std::move(values), 0.5); }

}  // namespace relume
