#pragma once

#include <vector>

namespace bodyspace::io {

// Order statistics of a sample for reports: NaN for an empty sample.
// The median, the mean of the two middle values for an even count.
double Median(std::vector<double> values);
// The p-quantile, p in [0, 1], linearly interpolated between order statistics.
double Quantile(std::vector<double> values, double p);

}  // namespace bodyspace::io
