#pragma once

// Order statistics the benchmarks report (distributions, not only means).

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <nlohmann/json.hpp>
#include <vector>

namespace bodyspace::bench {

// The p-quantile (p in [0, 1]) by nearest rank below; NaN for no values.
inline double Percentile(std::vector<double> v, double p) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(std::clamp(p, 0.0, 1.0) * (v.size() - 1))];
}

// Median, 99th percentile and maximum of `v` times `scale` (e.g. 1e3 for m -> mm), and the count.
inline nlohmann::json Distribution(const std::vector<double>& v, double scale) {
  return {{"median", Percentile(v, 0.5) * scale},
          {"p99", Percentile(v, 0.99) * scale},
          {"max", Percentile(v, 1.0) * scale},
          {"count", v.size()}};
}

}  // namespace bodyspace::bench
