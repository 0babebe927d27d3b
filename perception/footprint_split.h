#pragma once

#include <string>
#include <vector>

#include "io/point_cloud.h"

namespace bodyspace::perception {

// Splitting a cluster of touching objects.
struct SplitOptions {
  double cell = 0.001;  // m, raster of the footprint
  // m; a seed (one object's core) must reach this far inside the footprint: half the smallest
  // object's half-width keeps noise bumps of the outline from becoming objects.
  double min_seed_depth = 0.0025;
  // m; a seed's deepest point must lie this far above the level that separates it.
  double min_prominence = 0.001;

  bool IsValid(std::string* error) const;
};

// Splits the footprint of `cluster` where it narrows: the distance transform of the footprint
// (OpenCV) is thresholded at increasing levels, the level with the most prominent separate
// cores gives the seeds (a watershed by flooding from the inside), and every point joins the
// nearest seed. Touching fuses meet at a neck near zero width, a fuse touching a stand likewise.
// Returns the cluster itself when it has one core.
std::vector<std::vector<int>> SplitFootprint(const SplitOptions& options,
                                             const io::Points3& points_in_tray,
                                             const std::vector<int>& cluster);

}  // namespace bodyspace::perception
