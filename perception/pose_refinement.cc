#include "perception/pose_refinement.h"

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>

#include "io/error.h"
#include "perception/model_cloud.h"
#include "perception/pcl_baseline.h"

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
    // The cloud and its nearest-point search live in perception's baseline library, with PCL.
    std::shared_ptr<baseline::IcpModel> icp;
    std::vector<Eigen::Vector3f> points;   // the same cloud, for the fit's residuals
    std::vector<Eigen::Vector3f> normals;  // per model point
  };
  std::map<std::string, Model> models;
};

PoseRefiner::PoseRefiner(const io::Catalogue& catalogue, const PoseRefinementOptions& options)
    : impl_(std::make_unique<Impl>()), options_(options) {
  std::string error;
  if (!options_.IsValid(&error)) throw Error("pose refinement options: " + error);
  CheckPclFirewall();
  for (const io::ObjectKind& kind : catalogue.kinds) {
    const io::Points3 surface = SampleModelSurface(kind, options_.model_spacing);
    Impl::Model m;
    std::vector<baseline::Xyz> cloud(static_cast<std::size_t>(surface.rows()));
    m.points.reserve(cloud.size());
    for (Eigen::Index i = 0; i < surface.rows(); ++i) {
      m.points.push_back(surface.row(i).transpose().cast<float>());
      cloud[static_cast<std::size_t>(i)] = {m.points.back().x(), m.points.back().y(),
                                            m.points.back().z()};
    }
    m.icp = baseline::MakeIcpModel(cloud, 0.002f, static_cast<float>(options_.max_correspondence));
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
  std::vector<baseline::Xyz> source;
  for (std::size_t k = 0; k < in_guess_frame.size(); k += std::max<std::size_t>(1, stride)) {
    const Eigen::Vector3f& p = in_guess_frame[k];
    source.push_back({p.x(), p.y(), p.z()});
  }
  PoseFit fit;
  fit.pose = initial;
  fit.source_points = static_cast<int>(source.size());
  if (source.size() < 3) return fit;

  const baseline::IcpOutcome icp = baseline::AlignIcp(
      *model.icp, source,
      {options_.max_iterations, options_.transformation_epsilon, options_.rotation_epsilon,
       options_.max_correspondence, options_.final_correspondence});
  fit.iterations = icp.iterations;
  fit.converged = icp.converged != 0;
  Eigen::Matrix4f t = Eigen::Map<const Eigen::Matrix4f>(icp.transform);
  // Point-to-point ICP slides along a dense surface by a fraction of the remaining error per
  // iteration and stops when a step is small, not when the error is: on stands that left yaw
  // errors several frames of averaging did not shrink. A few Gauss-Newton steps of the
  // point-to-plane error over the final correspondences converge to the least-squares pose.
  if (!cylinder) {
    const double limit2 = options_.final_correspondence * options_.final_correspondence;
    for (int it = 0; it < options_.plane_iterations; ++it) {
      Eigen::Matrix3d normal = Eigen::Matrix3d::Zero();
      Eigen::Vector3d gradient = Eigen::Vector3d::Zero();
      int used = 0;
      for (const baseline::Xyz& p : source) {
        const Eigen::Vector3f a =
            t.topLeftCorner<3, 3>() * Eigen::Vector3f(p.x, p.y, p.z) + t.block<3, 1>(0, 3);
        float d2 = 0.0f;
        const int k = baseline::NearestModelPoint(*model.icp, {a.x(), a.y(), a.z()}, &d2);
        if (k < 0 || d2 > limit2) continue;
        const Eigen::Vector3d n = model.normals[static_cast<std::size_t>(k)].cast<double>();
        const Eigen::Vector3d q = model.points[static_cast<std::size_t>(k)].cast<double>();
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
  }
  std::vector<baseline::Xyz> aligned = baseline::TransformPoints(source, t.data());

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
      aligned[k].x = source[k].x - static_cast<float>(shift.x());
      aligned[k].y = source[k].y - static_cast<float>(shift.y());
      aligned[k].z = source[k].z;
    }
  }

  // Fit quality against the model, and (without the centre fit's own) the point-to-plane
  // normal equations at the solution: residual n . (p - q) of each inlier p against its nearest
  // model point q, Jacobian in (x, y, yaw) of the model frame (n_x, n_y, n . (-p_y, p_x, 0)).
  double sum = 0.0;
  int inliers = 0;
  const double limit2 = options_.final_correspondence * options_.final_correspondence;
  Eigen::Matrix3d normal = Eigen::Matrix3d::Zero();
  double plane_sum = 0.0;
  int constraining = 0, walls = 0;
  for (const baseline::Xyz& p : aligned) {
    float d2 = 0.0f;
    const int k = baseline::NearestModelPoint(*model.icp, p, &d2);
    if (k < 0) continue;
    if (d2 <= limit2) {
      sum += d2;
      ++inliers;
      const Eigen::Vector3d n = model.normals[static_cast<std::size_t>(k)].cast<double>();
      const Eigen::Vector3d q = model.points[static_cast<std::size_t>(k)].cast<double>();
      const Eigen::Vector3d a = Eigen::Vector3f(p.x, p.y, p.z).cast<double>();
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
