#pragma once

#include <string>
#include <vector>

#include "io/point_cloud.h"

namespace bodyspace::perception {

struct ClusterOptions {
  // m between footprint points (x, y on the tray) of one object: about three pixel pitches at
  // the camera's distance, well below the 30 mm the scene generator keeps between objects.
  double tolerance = 0.005;
  int min_points = 15;       // smaller clusters are sensor noise
  int max_points = 1000000;  // larger ones are dropped as well (nothing on a tray is that big)

  bool IsValid(std::string* error) const;
};

// Groups object points (tray frame) with PCL's EuclideanClusterExtraction on their footprint
// (x, y; z set to 0). Clustering the footprint rather than 3-D points keeps a part standing in
// a hole with its stand, although a 26 mm step separates the part's top from the stand's, and
// keeps a well's floor with its stand. Clusters come largest first, as point indices.
std::vector<std::vector<int>> ClusterObjectPoints(const ClusterOptions& options,
                                                  const io::Points3& points_in_tray);

}  // namespace bodyspace::perception
