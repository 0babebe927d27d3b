#include "perception/pose_refinement.h"

#include <pcl/common/transforms.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/registration/icp.h>
#include <pcl/registration/transformation_estimation_2D.h>
#include <pcl/search/kdtree.h>

#include <Eigen/LU>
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
  if (plane_iterations < 0) return fail("plane_iterations", plane_iterations, "must be >= 0");
  if (max_source_points < 10) return fail("max_source_points", max_source_points, "must be >= 10");
  if (!(interior_band > 0.0)) return fail("interior_band", interior_band, "must be positive");
  if (interior_stride < 1) return fail("interior_stride", interior_stride, "must be >= 1");
  if (!(above_top_cut >= 0.0)) return fail("above_top_cut", above_top_cut, "must be >= 0 m");
  if (!(top_band > 0.0 && top_band < 0.02)) {
    return fail("top_band", top_band, "must be in (0, 0.02) m");
  }
  if (!(wall_sigma > 0.0)) return fail("wall_sigma", wall_sigma, "must be positive");
  if (!(centre_fit_trim > 0.0)) {
    return fail("centre_fit_trim", centre_fit_trim, "must be positive");
  }
  if (!(wall_min_height >= 0.0)) {
    return fail("wall_min_height", wall_min_height, "must be >= 0 m");
  }
  if (centre_fit_iterations < 1) {
    return fail("centre_fit_iterations", centre_fit_iterations, "must be >= 1");
  }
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

Eigen::Vector2d RefineCylinderCentre(const PoseRefinementOptions& options, double radius,
                                     double height, const io::Points3& points,
                                     const std::vector<int>& indices,
                                     const Eigen::Vector2d& initial,
                                     PoseFitUncertainty* uncertainty) {
  if (uncertainty != nullptr) *uncertainty = PoseFitUncertainty{};
  Eigen::Vector2d c = initial;
  // Weights are inverse variances: a top point's position on a uniform disc varies by r^2 / 4
  // an axis, a wall point's radial residual by the sensor's noise.
  const double top_weight = 4.0 / (radius * radius);
  const double wall_weight = 1.0 / (options.wall_sigma * options.wall_sigma);
  for (int iteration = 0; iteration < options.centre_fit_iterations; ++iteration) {
    Eigen::Matrix2d normal = Eigen::Matrix2d::Zero();
    Eigen::Vector2d rhs = Eigen::Vector2d::Zero();
    int top = 0;
    for (const int i : indices) {
      const Eigen::Vector2d d(points(i, 0) - c.x(), points(i, 1) - c.y());
      const double rho = d.norm();
      if (points(i, 2) >= height - options.top_band) {
        if (rho > radius + options.centre_fit_trim) continue;
        normal += top_weight * Eigen::Matrix2d::Identity();
        rhs += top_weight * d;
        ++top;
      } else if (points(i, 2) > options.wall_min_height) {
        const double residual = rho - radius;
        if (std::abs(residual) > options.centre_fit_trim || rho < 1e-6) continue;
        const Eigen::Vector2d u = d / rho;
        normal += wall_weight * u * u.transpose();
        rhs += wall_weight * residual * u;
      }
    }
    // A wall alone fixes the centre only across the line of sight; the top is always in view
    // of a camera above the tray, so without it something else was fitted.
    if (top < 3 || std::abs(normal.determinant()) < 1e-12 * normal.squaredNorm()) return initial;
    const Eigen::Vector2d step = normal.ldlt().solve(rhs);
    c += step;
    if (step.squaredNorm() < 1e-12) break;
  }
  if (uncertainty != nullptr) {
    // The normal equations at the solution with the same inlier rules; chi^2 per degree of
    // freedom (a top point has two, its offset from the centre; a wall point one) scales the
    // assumed variances up when the points scatter more than assumed, never down: a top seen
    // in part scatters less, and is no better known for it.
    Eigen::Matrix2d normal = Eigen::Matrix2d::Zero();
    double chi2 = 0.0;
    int top = 0, wall = 0;
    for (const int i : indices) {
      const Eigen::Vector2d d(points(i, 0) - c.x(), points(i, 1) - c.y());
      const double rho = d.norm();
      if (points(i, 2) >= height - options.top_band) {
        if (rho > radius + options.centre_fit_trim) continue;
        normal += top_weight * Eigen::Matrix2d::Identity();
        chi2 += top_weight * d.squaredNorm();
        ++top;
      } else if (points(i, 2) > options.wall_min_height) {
        const double residual = rho - radius;
        if (std::abs(residual) > options.centre_fit_trim || rho < 1e-6) continue;
        const Eigen::Vector2d u = d / rho;
        normal += wall_weight * u * u.transpose();
        chi2 += wall_weight * residual * residual;
        ++wall;
      }
    }
    const int dof = 2 * top + wall - 2;
    if (top >= 3 && dof > 0 && std::abs(normal.determinant()) > 1e-12 * normal.squaredNorm()) {
      uncertainty->valid = true;
      uncertainty->top_points = top;
      uncertainty->wall_points = wall;
      uncertainty->constraining_points = top + wall;
      uncertainty->residual_scale = std::sqrt(std::max(1.0, chi2 / dof));
      uncertainty->covariance_xy =
          uncertainty->residual_scale * uncertainty->residual_scale * normal.inverse();
    }
  }
  return c;
}

namespace {

// The outward normal of a kind's model surface at one of its points (model frame): of the
// nearest face among top, sides, hole walls and floors (a cylinder: top or wall). Only its line
// matters to the covariance, not its sign.
Eigen::Vector3f ModelNormal(const io::ObjectKind& kind, const Eigen::Vector3d& p) {
  const double h = kind.height;
  double best = std::abs(p.z() - h);
  Eigen::Vector3d n = Eigen::Vector3d::UnitZ();
  auto consider = [&](double d, const Eigen::Vector3d& normal) {
    if (d < best) best = d, n = normal;
  };
  if (kind.shape == io::ShapeKind::kCylinder) {
    const Eigen::Vector2d radial(p.x(), p.y());
    if (radial.norm() > 1e-9) {
      consider(std::abs(radial.norm() - 0.5 * kind.diameter),
               Eigen::Vector3d(radial.x(), radial.y(), 0.0).normalized());
    }
    return n.cast<float>();
  }
  consider(std::abs(std::abs(p.x()) - 0.5 * kind.length), Eigen::Vector3d::UnitX());
  consider(std::abs(std::abs(p.y()) - 0.5 * kind.width), Eigen::Vector3d::UnitY());
  for (const io::HoleSpec& hole : kind.holes) {
    const Eigen::Vector2d radial(p.x() - hole.local_x, p.y());
    const double r = 0.5 * hole.diameter;
    if (radial.norm() > r + 1e-3) continue;
    if (radial.norm() > 1e-9 && p.z() < h - 1e-4) {
      consider(std::abs(radial.norm() - r),
               Eigen::Vector3d(radial.x(), radial.y(), 0.0).normalized());
    }
    consider(std::abs(p.z() - (h - hole.depth)), Eigen::Vector3d::UnitZ());
  }
  return n.cast<float>();
}

}  // namespace

struct PoseRefiner::Impl {
  struct Model {
    Cloud::Ptr cloud;
    pcl::search::KdTree<pcl::PointXYZ>::Ptr tree;
    std::vector<Eigen::Vector3f> normals;  // per model point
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
    m.normals.reserve(static_cast<std::size_t>(surface.rows()));
    for (Eigen::Index i = 0; i < surface.rows(); ++i) {
      m.normals.push_back(ModelNormal(kind, surface.row(i).transpose()));
    }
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
  // Point-to-point ICP slides along a dense surface by a fraction of the remaining error per
  // iteration and stops when a step is small, not when the error is: on stands that left yaw
  // errors several frames of averaging did not shrink. A few Gauss-Newton steps of the
  // point-to-plane error over the final correspondences converge to the least-squares pose.
  if (!cylinder) {
    const double limit2 = options_.final_correspondence * options_.final_correspondence;
    std::vector<int> k_index(1);
    std::vector<float> k_d2(1);
    for (int it = 0; it < options_.plane_iterations; ++it) {
      Eigen::Matrix3d normal = Eigen::Matrix3d::Zero();
      Eigen::Vector3d gradient = Eigen::Vector3d::Zero();
      int used = 0;
      for (const auto& p : *source) {
        const Eigen::Vector3f a =
            t.topLeftCorner<3, 3>() * p.getVector3fMap() + t.block<3, 1>(0, 3);
        pcl::PointXYZ ap(a.x(), a.y(), a.z());
        if (model.tree->nearestKSearch(ap, 1, k_index, k_d2) < 1 || k_d2[0] > limit2) continue;
        const Eigen::Vector3d n =
            model.normals[static_cast<std::size_t>(k_index[0])].cast<double>();
        const Eigen::Vector3d q =
            (*model.cloud)[static_cast<std::size_t>(k_index[0])].getVector3fMap().cast<double>();
        const Eigen::Vector3d ad = a.cast<double>();
        const Eigen::Vector3d row(n.x(), n.y(), n.y() * ad.x() - n.x() * ad.y());
        normal += row * row.transpose();
        gradient += row * n.dot(ad - q);
        ++used;
      }
      const Eigen::FullPivLU<Eigen::Matrix3d> lu(normal);
      if (used < 10 || lu.rank() < 3) break;
      const Eigen::Vector3d step = -lu.solve(gradient);
      Eigen::Matrix4f update = Eigen::Matrix4f::Identity();
      const float cs = static_cast<float>(std::cos(step.z())),
                  sn = static_cast<float>(std::sin(step.z()));
      update(0, 0) = cs, update(0, 1) = -sn, update(1, 0) = sn, update(1, 1) = cs;
      update(0, 3) = static_cast<float>(step.x()), update(1, 3) = static_cast<float>(step.y());
      t = update * t;
      if (step.head<2>().norm() < 1e-6 && std::abs(step.z()) < 1e-5) break;
    }
    pcl::transformPointCloud(*source, aligned, t);
  }

  // t maps the observation (in the guess's frame) onto the model: the object sits at t^-1.
  const Eigen::Matrix4d object = t.cast<double>().inverse();
  const Eigen::Vector2d local(object(0, 3), object(1, 3));
  const double local_yaw = std::atan2(object(1, 0), object(0, 0));
  fit.pose.xy =
      initial.xy + Eigen::Vector2d(c * local.x() - s * local.y(), s * local.x() + c * local.y());
  fit.pose.yaw = cylinder ? 0.0 : initial.yaw + local_yaw;
  if (cylinder && options_.cylinder_centre_fit) {
    fit.pose.xy = RefineCylinderCentre(options_, 0.5 * kind.diameter, kind.height, points, indices,
                                       fit.pose.xy, &fit.uncertainty);
    // The quality below is of the final pose: the observation moved onto the model by it (a
    // cylinder has no yaw).
    const Eigen::Vector2d shift(
        c * (fit.pose.xy.x() - initial.xy.x()) + s * (fit.pose.xy.y() - initial.xy.y()),
        -s * (fit.pose.xy.x() - initial.xy.x()) + c * (fit.pose.xy.y() - initial.xy.y()));
    for (std::size_t k = 0; k < aligned.size(); ++k) {
      aligned[k].x = (*source)[k].x - static_cast<float>(shift.x());
      aligned[k].y = (*source)[k].y - static_cast<float>(shift.y());
      aligned[k].z = (*source)[k].z;
    }
  }

  // Fit quality against the model, and (without the centre fit's own) the point-to-plane
  // normal equations at the solution: residual n . (p - q) of each inlier p against its nearest
  // model point q, Jacobian in (x, y, yaw) of the model frame (n_x, n_y, n . (-p_y, p_x, 0)).
  std::vector<int> nn(1);
  std::vector<float> d2(1);
  double sum = 0.0;
  int inliers = 0;
  const double limit2 = options_.final_correspondence * options_.final_correspondence;
  Eigen::Matrix3d normal = Eigen::Matrix3d::Zero();
  double plane_sum = 0.0;
  int constraining = 0, walls = 0;
  for (const auto& p : aligned) {
    if (model.tree->nearestKSearch(p, 1, nn, d2) < 1) continue;
    if (d2[0] <= limit2) {
      sum += d2[0];
      ++inliers;
      const Eigen::Vector3d n = model.normals[static_cast<std::size_t>(nn[0])].cast<double>();
      const Eigen::Vector3d q =
          (*model.cloud)[static_cast<std::size_t>(nn[0])].getVector3fMap().cast<double>();
      const Eigen::Vector3d a = p.getVector3fMap().cast<double>();
      const Eigen::Vector3d row(n.x(), n.y(), cylinder ? 0.0 : n.y() * a.x() - n.x() * a.y());
      const double r = n.dot(a - q);
      plane_sum += r * r;
      if (row.head<2>().squaredNorm() > 0.25) {
        ++constraining;
        ++walls;
      }
      normal += row * row.transpose();
    }
  }
  if (!(cylinder && options_.cylinder_centre_fit)) {
    // The model points are model_spacing apart: a residual varies by at least that much / sqrt(12)
    // from where the nearest one happens to lie.
    const int dof = inliers - (cylinder ? 2 : 3);
    const double floor2 = options_.model_spacing * options_.model_spacing / 12.0;
    const double sigma2 = dof > 0 ? std::max(plane_sum / dof, floor2) : 0.0;
    if (cylinder) normal(2, 2) = 1.0;  // no yaw
    const Eigen::FullPivLU<Eigen::Matrix3d> lu(normal);
    if (dof > 0 && constraining >= 3 && lu.rank() == 3) {
      const Eigen::Matrix3d cov = sigma2 * lu.inverse();
      // The model frame's perturbation turned into the tray frame by the pose's yaw.
      const double cy = std::cos(fit.pose.yaw), sy = std::sin(fit.pose.yaw);
      Eigen::Matrix2d rot;
      rot << cy, -sy, sy, cy;
      fit.uncertainty.valid = true;
      fit.uncertainty.covariance_xy = rot * cov.topLeftCorner<2, 2>() * rot.transpose();
      fit.uncertainty.yaw_variance = cylinder ? 0.0 : cov(2, 2);
      fit.uncertainty.constraining_points = constraining;
      fit.uncertainty.wall_points = walls;
      fit.uncertainty.residual_rms = std::sqrt(sigma2);
    }
  }
  fit.inlier_share = static_cast<double>(inliers) / static_cast<double>(aligned.size());
  fit.rmse = inliers > 0 ? std::sqrt(sum / inliers) : 0.0;
  fit.time = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return fit;
}

}  // namespace bodyspace::perception
