#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "learn/space_map.h"

namespace bodyspace::learn {

// How well a map represents a set of points, and the shape of its graph. Distances in m.
struct SpaceMapMetrics {
  // Graph.
  int neurons = 0;
  int edges = 0;
  int components = 0;  // connected components of the lateral connections
  double mean_degree = 0.0;
  double median_edge_length = 0.0;
  double median_neighbour_spacing = 0.0;  // median distance of a neuron to its nearest neuron

  // Against the points (empty when none were given).
  int samples = 0;
  double quantisation_error = 0.0;  // mean distance to the best-matching unit
  // Share of points whose best and second-best units are not connected (Kiviluoto 1996).
  double topographic_error = 0.0;
  double coverage_p95 = 0.0;  // 95th percentile of the best-matching-unit distance
  double max_distance = 0.0;  // largest best-matching-unit distance

  nlohmann::json ToJson() const;
  std::string BriefReport() const;
};

SpaceMapMetrics ComputeSpaceMapMetrics(const SpaceMap& map, const Points3& points);

// The p-quantile (0..1, linear interpolation) of `values`, which it reorders; 0 when empty.
double Quantile(std::vector<double>* values, double p);

}  // namespace bodyspace::learn
