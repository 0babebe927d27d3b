#include "learn/space_metrics.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

namespace bodyspace::learn {

double Quantile(std::vector<double>* values, double p) {
  if (values->empty()) return 0.0;
  std::sort(values->begin(), values->end());
  const double pos = std::clamp(p, 0.0, 1.0) * static_cast<double>(values->size() - 1);
  const auto lo = static_cast<size_t>(std::floor(pos));
  const size_t hi = std::min(lo + 1, values->size() - 1);
  const double t = pos - static_cast<double>(lo);
  return (*values)[lo] * (1.0 - t) + (*values)[hi] * t;
}

SpaceMapMetrics ComputeSpaceMapMetrics(const SpaceMap& map, const Points3& points) {
  SpaceMapMetrics m;
  m.neurons = map.num_neurons();
  m.edges = map.num_edges();
  map.ComponentLabels(&m.components);
  m.mean_degree = map.MeanDegree();
  std::vector<double> lengths = map.EdgeLengths();
  m.median_edge_length = Quantile(&lengths, 0.5);
  if (m.neurons >= 2) {
    std::vector<double> spacing(static_cast<size_t>(m.neurons));
    for (int i = 0; i < m.neurons; ++i) {
      double best = std::numeric_limits<double>::infinity();
      for (int j = 0; j < m.neurons; ++j) {
        if (j != i) best = std::min(best, (map.weights().row(i) - map.weights().row(j)).norm());
      }
      spacing[i] = best;
    }
    m.median_neighbour_spacing = Quantile(&spacing, 0.5);
  }

  m.samples = static_cast<int>(points.rows());
  if (m.samples == 0 || map.empty()) return m;
  std::vector<double> distances(static_cast<size_t>(m.samples));
  double sum = 0.0;
  int disconnected = 0;
  for (int k = 0; k < m.samples; ++k) {
    int first, second;
    double d1;
    map.TwoNearest(points.row(k).transpose(), &first, &second, &d1);
    distances[k] = d1;
    sum += d1;
    if (second >= 0 && !map.Connected(first, second)) ++disconnected;
  }
  m.quantisation_error = sum / m.samples;
  m.topographic_error = static_cast<double>(disconnected) / m.samples;
  m.coverage_p95 = Quantile(&distances, 0.95);
  m.max_distance = distances.back();  // sorted by Quantile
  return m;
}

nlohmann::json SpaceMapMetrics::ToJson() const {
  return {{"neurons", neurons},
          {"edges", edges},
          {"components", components},
          {"mean_degree", mean_degree},
          {"median_edge_length_m", median_edge_length},
          {"median_neighbour_spacing_m", median_neighbour_spacing},
          {"samples", samples},
          {"quantisation_error_m", quantisation_error},
          {"topographic_error", topographic_error},
          {"coverage_p95_m", coverage_p95},
          {"max_distance_m", max_distance}};
}

std::string SpaceMapMetrics::BriefReport() const {
  char buf[256];
  std::snprintf(buf, sizeof(buf),
                "%d neurons, %d edges (degree %.2f, median %.1f mm), QE %.1f mm, TE %.1f %%, "
                "p95 %.1f mm over %d points",
                neurons, edges, mean_degree, 1e3 * median_edge_length, 1e3 * quantisation_error,
                100.0 * topographic_error, 1e3 * coverage_p95, samples);
  return buf;
}

}  // namespace bodyspace::learn
