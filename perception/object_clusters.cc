#include "perception/object_clusters.h"

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/search/kdtree.h>
#include <pcl/segmentation/extract_clusters.h>

#include "io/error.h"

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
  pcl::PointCloud<pcl::PointXYZ>::Ptr footprint(new pcl::PointCloud<pcl::PointXYZ>);
  footprint->resize(static_cast<std::size_t>(points_in_tray.rows()));
  for (Eigen::Index i = 0; i < points_in_tray.rows(); ++i) {
    (*footprint)[static_cast<std::size_t>(i)] = pcl::PointXYZ(
        static_cast<float>(points_in_tray(i, 0)), static_cast<float>(points_in_tray(i, 1)), 0.0f);
  }
  pcl::search::KdTree<pcl::PointXYZ>::Ptr tree(new pcl::search::KdTree<pcl::PointXYZ>);
  tree->setInputCloud(footprint);
  pcl::EuclideanClusterExtraction<pcl::PointXYZ> ec;
  ec.setClusterTolerance(options.tolerance);
  ec.setMinClusterSize(options.min_points);
  ec.setMaxClusterSize(options.max_points);
  ec.setSearchMethod(tree);
  ec.setInputCloud(footprint);
  std::vector<pcl::PointIndices> found;
  ec.extract(found);
  for (const auto& f : found) clusters.emplace_back(f.indices.begin(), f.indices.end());
  return clusters;
}

}  // namespace bodyspace::perception
