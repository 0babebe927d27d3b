#include "perception/pcl_baseline.h"

#include <pcl/ModelCoefficients.h>
#include <pcl/PointIndices.h>
#include <pcl/common/centroid.h>
#include <pcl/common/eigen.h>
#include <pcl/common/transforms.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/registration/icp.h>
#include <pcl/registration/transformation_estimation_2D.h>
#include <pcl/sample_consensus/method_types.h>
#include <pcl/sample_consensus/model_types.h>
#include <pcl/search/kdtree.h>
#include <pcl/segmentation/extract_clusters.h>
#include <pcl/segmentation/sac_segmentation.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <limits>

namespace bodyspace::perception::baseline {

// Debian's PCL is built for baseline x86-64, where Eigen allocates with plain malloc and free.
// PCL frees blocks that this library allocated and the reverse, so it must be compiled the same
// way (CMakeLists.txt); the heap broke inside PCL's RANSAC when it was not.
static_assert(EIGEN_MAX_ALIGN_BYTES <= 16 && EIGEN_MALLOC_ALREADY_ALIGNED,
              "perception's baseline library must allocate like Debian's PCL (baseline x86-64)");

using Cloud = pcl::PointCloud<pcl::PointXYZ>;

namespace {

Cloud::Ptr ToCloud(const std::vector<Xyz>& points) {
  Cloud::Ptr cloud(new Cloud);
  cloud->resize(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    (*cloud)[i] = pcl::PointXYZ(points[i].x, points[i].y, points[i].z);
  }
  return cloud;
}

// PCL's ICP counts its iterations in a protected member; this exposes the count for the fit's
// report.
class CountingIcp : public pcl::IterativeClosestPoint<pcl::PointXYZ, pcl::PointXYZ> {
 public:
  int iterations() const { return nr_iterations_; }
};

// Exact nearest model point by bucketing: the model cloud is fixed per kind, so its points are
// sorted once into cubic buckets, and a query scans the buckets around it shell by shell until
// no unscanned bucket can hold a nearer point. With surface points 1 mm apart and 2 mm buckets a
// query near the surface reads a few dozen points, about 15 times faster than FLANN's k-d tree
// on this model (3 us a query there, which made ICP of a stand cost 50 ms). It replaces the
// k-d tree in ICP's correspondence search, which calls nearestKSearch(point, 1, ...) for every
// source point; other searches go to the k-d tree of the base class.
class BucketNearestSearch : public pcl::search::KdTree<pcl::PointXYZ> {
 public:
  BucketNearestSearch(const Cloud::ConstPtr& cloud, float bucket, float max_radius)
      : cloud_(cloud), bucket_(bucket) {
    setInputCloud(cloud);  // the base's k-d tree, for anything but single nearest neighbours
    Eigen::Vector3f lo = Eigen::Vector3f::Constant(std::numeric_limits<float>::max());
    Eigen::Vector3f hi = -lo;
    for (const auto& p : *cloud) {
      lo = lo.cwiseMin(p.getVector3fMap());
      hi = hi.cwiseMax(p.getVector3fMap());
    }
    origin_ = lo - Eigen::Vector3f::Constant(max_radius + bucket);
    const Eigen::Vector3f extent = hi + Eigen::Vector3f::Constant(max_radius + bucket) - origin_;
    for (int a = 0; a < 3; ++a) size_[a] = static_cast<int>(std::ceil(extent[a] / bucket)) + 1;
    max_ring_ = static_cast<int>(std::ceil(max_radius / bucket)) + 1;
    std::vector<int> count(static_cast<std::size_t>(size_[0]) * size_[1] * size_[2] + 1, 0);
    std::vector<int> bucket_of(cloud->size());
    for (std::size_t i = 0; i < cloud->size(); ++i) {
      bucket_of[i] = Flat(Cell((*cloud)[i].getVector3fMap()));
      ++count[static_cast<std::size_t>(bucket_of[i]) + 1];
    }
    for (std::size_t b = 1; b < count.size(); ++b) count[b] += count[b - 1];
    start_ = count;
    order_.resize(cloud->size());
    for (std::size_t i = 0; i < cloud->size(); ++i) {
      order_[static_cast<std::size_t>(count[static_cast<std::size_t>(bucket_of[i])]++)] =
          static_cast<int>(i);
    }
  }

  int nearestKSearch(const pcl::PointXYZ& point, int k, pcl::Indices& k_indices,
                     std::vector<float>& k_sqr_distances) const override {
    if (k != 1)
      return pcl::search::KdTree<pcl::PointXYZ>::nearestKSearch(point, k, k_indices,
                                                                k_sqr_distances);
    const Eigen::Vector3f q = point.getVector3fMap();
    k_indices.assign(1, 0);
    k_sqr_distances.assign(1, std::numeric_limits<float>::max());
    // The grid reaches max_radius beyond the model: a point outside it has no neighbour within.
    const Eigen::Vector3f rel = q - origin_;
    for (int a = 0; a < 3; ++a) {
      if (!(rel[a] >= 0.0f && rel[a] < bucket_ * static_cast<float>(size_[a]))) return 0;
    }
    const Eigen::Vector3i c = Cell(q);
    float best = std::numeric_limits<float>::max();
    int best_index = -1;
    for (int ring = 0; ring <= max_ring_; ++ring) {
      for (int x = c.x() - ring; x <= c.x() + ring; ++x) {
        for (int y = c.y() - ring; y <= c.y() + ring; ++y) {
          for (int z = c.z() - ring; z <= c.z() + ring; ++z) {
            // Only the shell of this ring: the inside was read before.
            if (std::max({std::abs(x - c.x()), std::abs(y - c.y()), std::abs(z - c.z())}) != ring)
              continue;
            if (x < 0 || y < 0 || z < 0 || x >= size_[0] || y >= size_[1] || z >= size_[2])
              continue;
            const int b = Flat(Eigen::Vector3i(x, y, z));
            for (int j = start_[static_cast<std::size_t>(b)];
                 j < start_[static_cast<std::size_t>(b) + 1]; ++j) {
              const int i = order_[static_cast<std::size_t>(j)];
              const float d =
                  ((*cloud_)[static_cast<std::size_t>(i)].getVector3fMap() - q).squaredNorm();
              if (d < best) {
                best = d;
                best_index = i;
              }
            }
          }
        }
      }
      // Every point not yet read lies beyond the scanned cube's faces.
      const Eigen::Vector3f lo =
          origin_ + bucket_ * (c - Eigen::Vector3i::Constant(ring)).cast<float>();
      const Eigen::Vector3f hi =
          lo + Eigen::Vector3f::Constant(bucket_ * static_cast<float>(2 * ring + 1));
      const float margin = std::min((q - lo).minCoeff(), (hi - q).minCoeff());
      if (best_index >= 0 && margin > 0.0f && best <= margin * margin) break;
    }
    if (best_index < 0) return 0;
    k_indices[0] = best_index;
    k_sqr_distances[0] = best;
    return 1;
  }

 private:
  Eigen::Vector3i Cell(const Eigen::Vector3f& p) const {
    Eigen::Vector3i c;
    for (int a = 0; a < 3; ++a) {
      c[a] =
          std::clamp(static_cast<int>(std::floor((p[a] - origin_[a]) / bucket_)), 0, size_[a] - 1);
    }
    return c;
  }
  int Flat(const Eigen::Vector3i& c) const { return (c.x() * size_[1] + c.y()) * size_[2] + c.z(); }

  Cloud::ConstPtr cloud_;
  float bucket_;
  Eigen::Vector3f origin_;
  int size_[3] = {1, 1, 1};
  int max_ring_ = 1;
  std::vector<int> start_;  // bucket b holds order_[start_[b] .. start_[b + 1])
  std::vector<int> order_;
};

}  // namespace

int RansacPlane(const std::vector<Xyz>& points, const RansacPlaneSettings& settings,
                double coefficients[4]) {
  pcl::SACSegmentation<pcl::PointXYZ> seg;
  seg.setOptimizeCoefficients(true);
  seg.setModelType(pcl::SACMODEL_PERPENDICULAR_PLANE);
  seg.setMethodType(pcl::SAC_RANSAC);
  seg.setAxis(Eigen::Vector3f::UnitZ());
  seg.setEpsAngle(settings.max_tilt);
  seg.setDistanceThreshold(settings.threshold);
  seg.setMaxIterations(settings.iterations);
  seg.setInputCloud(ToCloud(points));
  pcl::PointIndices inliers;
  pcl::ModelCoefficients found;
  seg.segment(inliers, found);
  if (inliers.indices.empty() || found.values.size() != 4) return 0;
  for (int i = 0; i < 4; ++i) coefficients[i] = found.values[static_cast<std::size_t>(i)];
  return static_cast<int>(inliers.indices.size());
}

void PlaneLeastSquares(const std::vector<Xyz>& points, const std::vector<int>& indices,
                       double normal[3], double centroid[3]) {
  const Cloud::Ptr cloud = ToCloud(points);
  const pcl::Indices near(indices.begin(), indices.end());
  Eigen::Matrix3d covariance;
  Eigen::Vector4d mean;
  pcl::computeMeanAndCovarianceMatrix(*cloud, near, covariance, mean);
  double eigenvalue = 0.0;
  Eigen::Vector3d n;
  pcl::eigen33(covariance, eigenvalue, n);
  for (int a = 0; a < 3; ++a) normal[a] = n[a], centroid[a] = mean[a];
}

std::vector<std::vector<int>> EuclideanClusters(const std::vector<Xyz>& points, double tolerance,
                                                int min_points, int max_points) {
  const Cloud::Ptr footprint = ToCloud(points);
  pcl::search::KdTree<pcl::PointXYZ>::Ptr tree(new pcl::search::KdTree<pcl::PointXYZ>);
  tree->setInputCloud(footprint);
  pcl::EuclideanClusterExtraction<pcl::PointXYZ> ec;
  ec.setClusterTolerance(tolerance);
  ec.setMinClusterSize(min_points);
  ec.setMaxClusterSize(max_points);
  ec.setSearchMethod(tree);
  ec.setInputCloud(footprint);
  std::vector<pcl::PointIndices> found;
  ec.extract(found);
  std::vector<std::vector<int>> clusters;
  for (const auto& f : found) clusters.emplace_back(f.indices.begin(), f.indices.end());
  return clusters;
}

class IcpModel {
 public:
  IcpModel(const std::vector<Xyz>& points, float bucket, float max_radius)
      : cloud(ToCloud(points)), tree(new BucketNearestSearch(cloud, bucket, max_radius)) {}
  Cloud::Ptr cloud;
  pcl::search::KdTree<pcl::PointXYZ>::Ptr tree;
};

void IcpModelDeleter::operator()(IcpModel* model) const { delete model; }

IcpModelPtr MakeIcpModel(const std::vector<Xyz>& points, float bucket, float max_radius) {
  return IcpModelPtr(new IcpModel(points, bucket, max_radius));
}

int NearestModelPoint(const IcpModel& model, const Xyz& q, float* d2) {
  // One scratch pair per thread: the search runs once per observed point.
  thread_local pcl::Indices index(1);
  thread_local std::vector<float> distance(1);
  if (model.tree->nearestKSearch(pcl::PointXYZ(q.x, q.y, q.z), 1, index, distance) < 1) return -1;
  *d2 = distance[0];
  return index[0];
}

IcpOutcome AlignIcp(const IcpModel& model, const std::vector<Xyz>& source,
                    const IcpSettings& settings) {
  CountingIcp icp;
  icp.setTransformationEstimation(
      pcl::registration::TransformationEstimation2D<pcl::PointXYZ, pcl::PointXYZ>::Ptr(
          new pcl::registration::TransformationEstimation2D<pcl::PointXYZ, pcl::PointXYZ>));
  icp.setInputSource(ToCloud(source));
  icp.setInputTarget(model.cloud);
  icp.setSearchMethodTarget(model.tree, true);
  icp.setMaximumIterations(settings.max_iterations);
  icp.setTransformationEpsilon(settings.transformation_epsilon);
  icp.setTransformationRotationEpsilon(settings.rotation_epsilon);
  icp.setEuclideanFitnessEpsilon(1e-14);
  Cloud aligned;
  icp.setMaxCorrespondenceDistance(settings.max_correspondence);
  icp.align(aligned);
  IcpOutcome out{};
  out.iterations = icp.iterations();
  const Eigen::Matrix4f first = icp.getFinalTransformation();
  icp.setMaxCorrespondenceDistance(settings.final_correspondence);
  icp.align(aligned, first);
  out.iterations += icp.iterations();
  out.converged = icp.hasConverged() ? 1 : 0;
  Eigen::Map<Eigen::Matrix4f>(out.transform) = icp.getFinalTransformation();
  return out;
}

std::vector<Xyz> TransformPoints(const std::vector<Xyz>& points, const float transform[16]) {
  Cloud moved;
  const Eigen::Matrix4f t = Eigen::Map<const Eigen::Matrix4f>(transform);
  pcl::transformPointCloud(*ToCloud(points), moved, t);
  std::vector<Xyz> out(moved.size());
  for (std::size_t i = 0; i < moved.size(); ++i) out[i] = {moved[i].x, moved[i].y, moved[i].z};
  return out;
}

io::IsaWorld World() { return BODYSPACE_THIS_ISA_WORLD("perception baseline", kInterfaceBytes); }

}  // namespace bodyspace::perception::baseline
