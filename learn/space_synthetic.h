#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <string>

#include "learn/space_map.h"

namespace bodyspace::learn {

// A stand-in for a babbling log's TCP points, for tests and benchmarks that must not depend on
// the simulator: continuous movements between random goals inside a box, sampled every
// min_step..max_step along the path, in time order (like successive samples of one arm's
// movements).
struct SyntheticBabbleOptions {
  // The region babbled, m. Default: the TX90L's original map (cell.md).
  Eigen::AlignedBox3d box =
      Eigen::AlignedBox3d(Eigen::Vector3d(-0.17, 0.03, 0.014), Eigen::Vector3d(0.40, 0.49, 0.141));
  int num_points = 10000;
  double min_step = 0.03;  // m between successive samples
  double max_step = 0.06;  // m
  std::uint64_t seed = 1;

  bool IsValid(std::string* error) const;
};

// The TX90L's and the RX130B's original map extents (cell.md), for synthetic two-arm scenes.
Eigen::AlignedBox3d OriginalTxMapBox();
Eigen::AlignedBox3d OriginalRxMapBox();

// `options` must be valid.
Points3 SyntheticBabble(const SyntheticBabbleOptions& options);

}  // namespace bodyspace::learn
