#include "perception/pose_refinement.h"

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/registration/icp.h>
#include <pcl/registration/transformation_estimation_2D.h>
#include <pcl/search/kdtree.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>

#include "io/error.h"
#include "perception/model_cloud.h"

namespace bodyspace::perception {

bool PoseRefinementOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& field, double value, const std::string& rule) {
    if (error != nullptr) *error = field + " = " + std::to_string(value) + ": " + rule;
    return false;
  };
  if (!(model_spacing > 1e-5 && model_spacing < 0.01)) {
    return fail("model_spacing", model_spacing, "must be in (1e-5, 0.01) m");
  }
  if (max_iterations < 1) return fail("max_iterations", max_iterations, "must be >= 1");
  if (!(max_correspondence > 0.0)) {
    return fail("max_correspondence", max_correspondence, "must be positive");
  }
  if (!(final_correspondence > 0.0 && final_correspondence <= max_correspondence)) {
    return fail("final_correspondence", final_correspondence, "must be in (0, max_correspondence]");
  }
  if (!(transformation_epsilon >= 0.0)) {
    return fail("transformation_epsilon", transformation_epsilon, "must be >= 0");
  }
  if (!(rotation_epsilon > 0.0 && rotation_epsilon < 1.0)) {
    return fail("rotation_epsilon", rotation_epsilon, "must be in (0, 1) (a cosine)");
  }
  if (max_source_points < 10) return fail("max_source_points", max_source_points, "must be >= 10");
  if (!(interior_band > 0.0)) return fail("interior_band", interior_band, "must be positive");
  if (interior_stride < 1) return fail("interior_stride", interior_stride, "must be >= 1");
  if (!(above_top_cut >= 0.0)) return fail("above_top_cut", above_top_cut, "must be >= 0 m");
  return true;
}

using Cloud = pcl::PointCloud<pcl::PointXYZ>;

namespace {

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

struct PoseRefiner::Impl {
  struct Model {
    Cloud::Ptr cloud;
    pcl::search::KdTree<pcl::PointXYZ>::Ptr tree;
  };
  std::map<std::string, Model> models;
};

PoseRefiner::PoseRefiner(const io::Catalogue& catalogue, const PoseRefinementOptions& options)
    : impl_(std::make_unique<Impl>()), options_(options) {
  std::string error;
  if (!options_.IsValid(&error)) throw Error("pose refinement options: " + error);
  for (const io::ObjectKind& kind : catalogue.kinds) {
    const io::Points3 surface = SampleModelSurface(kind, options_.model_spacing);
    Impl::Model m;
    m.cloud.reset(new Cloud);
    m.cloud->resize(static_cast<std::size_t>(surface.rows()));
    for (Eigen::Index i = 0; i < surface.rows(); ++i) {
      (*m.cloud)[static_cast<std::size_t>(i)].getVector3fMap() =
          surface.row(i).transpose().cast<float>();
    }
    m.tree.reset(
        new BucketNearestSearch(m.cloud, 0.002f, static_cast<float>(options_.max_correspondence)));
    impl_->models.emplace(kind.name, m);
  }
}

PoseRefiner::~PoseRefiner() = default;

PoseFit PoseRefiner::Refine(const io::ObjectKind& kind, const io::Points3& points,
                            const std::vector<int>& indices, const PlanarPose& initial) const {
  const auto it = impl_->models.find(kind.name);
  if (it == impl_->models.end())
    throw Error("pose refinement: no model of kind \"" + kind.name + "\"");
  const Impl::Model& model = it->second;
  const auto start = std::chrono::steady_clock::now();
  const bool cylinder = kind.shape == io::ShapeKind::kCylinder;

  // The observed points in the initial guess's frame: ICP then starts at the identity and its
  // result is a small correction, well conditioned in float.
  const double c = std::cos(initial.yaw), s = std::sin(initial.yaw);
  // Which points to use. On a box's top, away from its edges and holes, a point's nearest model
  // point lies straight below or above it: it tells the height, which the tray fixes already,
  // and nothing about (x, y, yaw). Those points are thinned to one in `interior_stride`; points
  // near edges, on walls and in wells, which carry the pose, are all kept.
  std::vector<int> usable;
  std::vector<Eigen::Vector3f> in_guess_frame;
  int interior = 0;
  for (const int i : indices) {
    if (!cylinder && points(i, 2) > kind.height + options_.above_top_cut) continue;
    const double dx = points(i, 0) - initial.xy.x(), dy = points(i, 1) - initial.xy.y();
    const Eigen::Vector3f p(static_cast<float>(c * dx + s * dy),
                            static_cast<float>(-s * dx + c * dy), static_cast<float>(points(i, 2)));
    if (!cylinder && p.z() > kind.height - options_.interior_band) {
      double margin =
          std::min(0.5 * kind.length - std::abs(p.x()), 0.5 * kind.width - std::abs(p.y()));
      for (const io::HoleSpec& h : kind.holes) {
        margin =
            std::min(margin, std::abs(std::hypot(p.x() - h.local_x, p.y()) - 0.5 * h.diameter));
      }
      if (margin > options_.interior_band && interior++ % options_.interior_stride != 0) continue;
    }
    usable.push_back(i);
    in_guess_frame.push_back(p);
  }
  const std::size_t stride =
      (in_guess_frame.size() + static_cast<std::size_t>(options_.max_source_points) - 1) /
      static_cast<std::size_t>(options_.max_source_points);
  Cloud::Ptr source(new Cloud);
  for (std::size_t k = 0; k < in_guess_frame.size(); k += std::max<std::size_t>(1, stride)) {
    const Eigen::Vector3f& p = in_guess_frame[k];
    source->push_back(pcl::PointXYZ(p.x(), p.y(), p.z()));
  }
  PoseFit fit;
  fit.pose = initial;
  fit.source_points = static_cast<int>(source->size());
  if (source->size() < 3) return fit;

  CountingIcp icp;
  icp.setTransformationEstimation(
      pcl::registration::TransformationEstimation2D<pcl::PointXYZ, pcl::PointXYZ>::Ptr(
          new pcl::registration::TransformationEstimation2D<pcl::PointXYZ, pcl::PointXYZ>));
  icp.setInputSource(source);
  icp.setInputTarget(model.cloud);
  icp.setSearchMethodTarget(model.tree, true);
  icp.setMaximumIterations(options_.max_iterations);
  icp.setTransformationEpsilon(options_.transformation_epsilon);
  icp.setTransformationRotationEpsilon(options_.rotation_epsilon);
  icp.setEuclideanFitnessEpsilon(1e-14);
  Cloud aligned;
  icp.setMaxCorrespondenceDistance(options_.max_correspondence);
  icp.align(aligned);
  fit.iterations = icp.iterations();
  Eigen::Matrix4f t = icp.getFinalTransformation();
  icp.setMaxCorrespondenceDistance(options_.final_correspondence);
  icp.align(aligned, t);
  fit.iterations += icp.iterations();
  fit.converged = icp.hasConverged();
  t = icp.getFinalTransformation();

  // t maps the observation (in the guess's frame) onto the model: the object sits at t^-1.
  const Eigen::Matrix4d object = t.cast<double>().inverse();
  const Eigen::Vector2d local(object(0, 3), object(1, 3));
  const double local_yaw = std::atan2(object(1, 0), object(0, 0));
  fit.pose.xy =
      initial.xy + Eigen::Vector2d(c * local.x() - s * local.y(), s * local.x() + c * local.y());
  fit.pose.yaw = cylinder ? 0.0 : initial.yaw + local_yaw;

  // Fit quality against the model.
  std::vector<int> nn(1);
  std::vector<float> d2(1);
  double sum = 0.0;
  int inliers = 0;
  const double limit2 = options_.final_correspondence * options_.final_correspondence;
  for (const auto& p : aligned) {
    if (model.tree->nearestKSearch(p, 1, nn, d2) < 1) continue;
    if (d2[0] <= limit2) {
      sum += d2[0];
      ++inliers;
    }
  }
  fit.inlier_share = static_cast<double>(inliers) / static_cast<double>(aligned.size());
  fit.rmse = inliers > 0 ? std::sqrt(sum / inliers) : 0.0;
  fit.time = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return fit;
}

}  // namespace bodyspace::perception
