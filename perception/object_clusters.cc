#include "perception/object_clusters.h"

#include "io/error.h"
#include "perception/pcl_baseline.h"

namespace bodyspace::perception {

bool ClusterOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& m) {
    if (error != nullptr) *error = m;
    return false;
  };
  if (!(tolerance > 0.0 && tolerance < 0.1)) {
    return fail("tolerance = " + std::to_string(tolerance) + ": must be in (0, 0.1) m");
  }
  if (min_points < 1) return fail("min_points = " + std::to_string(min_points) + ": must be >= 1");
  if (max_points < min_points) {
    return fail("max_points = " + std::to_string(max_points) + ": must be >= min_points");
  }
  return true;
}

std::vector<std::vector<int>> ClusterObjectPoints(const ClusterOptions& options,
                                                  const io::Points3& points_in_tray) {
  std::string error;
  if (!options.IsValid(&error)) throw Error("cluster options: " + error);
  std::vector<std::vector<int>> clusters;
  if (points_in_tray.rows() == 0) return clusters;
  CheckPclFirewall();
  std::vector<baseline::Xyz> footprint(static_cast<std::size_t>(points_in_tray.rows()));
  for (Eigen::Index i = 0; i < points_in_tray.rows(); ++i) {
    footprint[static_cast<std::size_t>(i)] = {static_cast<float>(points_in_tray(i, 0)),
                                              static_cast<float>(points_in_tray(i, 1)), 0.0f};
  }
  clusters = baseline::EuclideanClusters(footprint, options.tolerance, options.min_points,
                                         options.max_points);
  return clusters;
}

}  // namespace bodyspace::perception
