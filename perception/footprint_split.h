#pragma once

#include <string>
#include <vector>

#include "io/point_cloud.h"

namespace bodyspace::perception {

// Splitting a cluster of touching objects.
struct SplitOptions {
  double cell = 0.0005;         // m, raster of the footprint
  double splat_radius = 0.001;  // m; every point covers a disc this wide (pixel pitch ~1.7 mm)
  // m; a core (one object's inside) must reach this deep into the footprint: half the smallest
  // object's radius keeps bumps of a noisy outline from becoming objects.
  double min_seed_depth = 0.0025;
  // A neck separates two cores only when it is at most this share of each core's depth: the
  // neck between touching cylinders is about 0.5 of their radius after the splat, while the
  // ridge of a box, flat and noisy, breaks into pieces at 0.9 or more.
  double max_neck_ratio = 0.65;

  bool IsValid(std::string* error) const;
};

// Splits the footprint of `cluster` where it narrows: the distance transform of the footprint
// (OpenCV) is thresholded at increasing levels, the level with the most separate cores deep
// enough beyond it gives the seeds (a watershed by flooding from the inside), and every point
// joins the nearest seed. Touching fuses meet at a narrow neck, a fuse touching a stand
// likewise. Returns the cluster itself when it has one core.
std::vector<std::vector<int>> SplitFootprint(const SplitOptions& options,
                                             const io::Points3& points_in_tray,
                                             const std::vector<int>& cluster);

// The cluster's points in `parts` groups by k-means of their (x, y) (OpenCV, k-means++ seeds,
// deterministic): touching objects of one size. Empty groups are dropped.
std::vector<std::vector<int>> KMeansFootprint(const io::Points3& points_in_tray,
                                              const std::vector<int>& cluster, int parts);

}  // namespace bodyspace::perception
