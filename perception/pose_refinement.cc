#include "perception/pose_refinement.h"

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/registration/icp.h>
#include <pcl/registration/transformation_estimation_2D.h>
#include <pcl/search/kdtree.h>

#include <cmath>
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
  if (max_source_points < 10) return fail("max_source_points", max_source_points, "must be >= 10");
  if (!(above_top_cut >= 0.0)) return fail("above_top_cut", above_top_cut, "must be >= 0 m");
  return true;
}

using Cloud = pcl::PointCloud<pcl::PointXYZ>;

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
    m.tree.reset(new pcl::search::KdTree<pcl::PointXYZ>);
    m.tree->setInputCloud(m.cloud);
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
  const bool cylinder = kind.shape == io::ShapeKind::kCylinder;

  // The observed points in the initial guess's frame: ICP then starts at the identity and its
  // result is a small correction, well conditioned in float.
  const double c = std::cos(initial.yaw), s = std::sin(initial.yaw);
  std::vector<int> usable;
  for (const int i : indices) {
    if (!cylinder && points(i, 2) > kind.height + options_.above_top_cut) continue;
    usable.push_back(i);
  }
  const std::size_t stride =
      (usable.size() + static_cast<std::size_t>(options_.max_source_points) - 1) /
      static_cast<std::size_t>(options_.max_source_points);
  Cloud::Ptr source(new Cloud);
  for (std::size_t k = 0; k < usable.size(); k += std::max<std::size_t>(1, stride)) {
    const int i = usable[k];
    const double dx = points(i, 0) - initial.xy.x(), dy = points(i, 1) - initial.xy.y();
    source->push_back(pcl::PointXYZ(static_cast<float>(c * dx + s * dy),
                                    static_cast<float>(-s * dx + c * dy),
                                    static_cast<float>(points(i, 2))));
  }
  PoseFit fit;
  fit.pose = initial;
  fit.source_points = static_cast<int>(source->size());
  if (source->size() < 3) return fit;

  pcl::IterativeClosestPoint<pcl::PointXYZ, pcl::PointXYZ> icp;
  icp.setTransformationEstimation(
      pcl::registration::TransformationEstimation2D<pcl::PointXYZ, pcl::PointXYZ>::Ptr(
          new pcl::registration::TransformationEstimation2D<pcl::PointXYZ, pcl::PointXYZ>));
  icp.setInputSource(source);
  icp.setInputTarget(model.cloud);
  icp.setSearchMethodTarget(model.tree, true);
  icp.setMaximumIterations(options_.max_iterations);
  icp.setTransformationEpsilon(options_.transformation_epsilon);
  icp.setEuclideanFitnessEpsilon(1e-14);
  Cloud aligned;
  icp.setMaxCorrespondenceDistance(options_.max_correspondence);
  icp.align(aligned);
  Eigen::Matrix4f t = icp.getFinalTransformation();
  icp.setMaxCorrespondenceDistance(options_.final_correspondence);
  icp.align(aligned, t);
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
  return fit;
}

}  // namespace bodyspace::perception
