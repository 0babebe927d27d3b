#pragma once

#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

#include "io/catalogue.h"
#include "io/point_cloud.h"

namespace bodyspace::perception {

// A pose on the tray: the centre of the object's base at (x, y) of the tray frame, turned by yaw
// about the tray's normal. Objects rest on the tray, so this is all of it (the on-tray prior).
struct PlanarPose {
  Eigen::Vector2d xy = Eigen::Vector2d::Zero();  // m
  double yaw = 0.0;                              // rad
};

struct PoseRefinementOptions {
  double model_spacing = 0.001;         // m between model surface points
  int max_iterations = 60;              // per ICP pass
  double max_correspondence = 0.006;    // m, first pass (the initial box is within a few mm)
  double final_correspondence = 0.003;  // m, second pass, about 1.5 sigma of the sensor noise
  // A pass ends when an iteration moves the pose by less than this squared translation (m^2,
  // 1e-10: 10 um) and turns it by less than acos(rotation_epsilon) (1 - 1e-8: 0.008 deg).
  double transformation_epsilon = 1e-12;
  // Gauss-Newton steps of the point-to-plane error after ICP (boxes; 0: ICP's pose as it is).
  int plane_iterations = 0;
  double rotation_epsilon = 1.0 - 1e-10;
  int max_source_points = 1500;  // observed points used (a regular subsample beyond)
  // m; points of a box's top farther than this from its edges and holes carry only its height
  // and are thinned to one in interior_stride.
  double interior_band = 0.006;
  int interior_stride = 8;
  // m; points of a stand's cluster higher than its top by this are parts in its holes and stay
  // out of the stand's fit.
  double above_top_cut = 0.005;
  // A cylinder's (x, y) after ICP comes from a fit of its known radius (RefineCylinderCentre):
  // points within top_band below its top or above it are its top disc, points between
  // wall_min_height and the top band its wall.
  bool cylinder_centre_fit = true;
  double top_band = 0.004;         // m, about 1.5 depth steps of the sensor at 0.9 m
  double wall_sigma = 0.0015;      // m, of a wall point's radial residual
  double centre_fit_trim = 0.003;  // m beyond the disc or off the wall a point is an outlier
  double wall_min_height = 0.005;  // m, below it the tray's noise joins the cluster
  int centre_fit_iterations = 15;

  bool IsValid(std::string* error) const;
};

// What the fit itself says about how well it fixed the pose, before calibration: the inverse of
// the normal equations at the solution, scaled by the residuals' variance (never below what the
// weights assume). Boxes: point-to-plane over the final correspondences (a top point constrains
// only the height, a wall point across its wall). Cylinders: the centre fit's (top disc samples
// and wall residuals).
struct PoseFitUncertainty {
  bool valid = false;  // false: too few constraining points, nothing can be said
  Eigen::Matrix2d covariance_xy = Eigen::Matrix2d::Zero();  // m^2, tray frame
  double yaw_variance = 0.0;                                // rad^2, boxes
  int constraining_points = 0;  // points whose residual moves with (x, y, yaw)
  int top_points = 0;           // cylinders: of the top disc
  int wall_points = 0;          // walls (boxes: side and hole walls)
  double residual_scale = 1.0;  // cylinders: sqrt(chi^2 / dof), at least 1
  double residual_rms = 0.0;    // m, boxes: of the point-to-plane residuals
};

struct PoseFit {
  PlanarPose pose;
  bool converged = false;
  int iterations = 0;  // ICP iterations of both passes
  double time = 0.0;   // s
  int source_points = 0;
  double rmse = 0.0;          // m, of the inliers' distances to the model after the fit
  double inlier_share = 0.0;  // of the source points within final_correspondence of the model
  PoseFitUncertainty uncertainty;
};

// The centre (x, y) of an upright cylinder of radius `radius` and height `height` (the tray
// frame, the kind's base on the tray) from its points, starting at `initial`. ICP matches a top
// disc's points to the model disc below them, which pulls only where they cross its rim: with
// 50 points on a 14 mm top and no wall in view the centre may slide by 2 mm. Here each top point
// counts as a sample of a uniform disc (its mean is the centre, variance r^2 / 4 an axis) and
// each wall point by its radial residual (sigma wall_sigma), jointly weighted least squares by
// Gauss-Newton; points beyond the disc or off the wall by centre_fit_trim are left out at each
// step (a neighbour's or the tray's stray points). Returns `initial` when too few points remain.
// `uncertainty` (optional) receives the fit's covariance at the solution.
Eigen::Vector2d RefineCylinderCentre(const PoseRefinementOptions& options, double radius,
                                     double height, const io::Points3& points_in_tray,
                                     const std::vector<int>& indices,
                                     const Eigen::Vector2d& initial,
                                     PoseFitUncertainty* uncertainty = nullptr);

// Refines a planar pose with PCL's IterativeClosestPoint, whose transformation estimate is
// restricted to (x, y, yaw) by pcl::registration::TransformationEstimation2D: the resting-on-
// the-tray prior enters the fit itself rather than being imposed afterwards. The observed points
// are the source and a dense model surface (SampleModelSurface) the target, so the unseen parts
// of the model attract nothing. Two passes: a wide correspondence radius to converge, a tight
// one against outliers. Model clouds and their k-d trees are built once per kind.
class PoseRefiner {
 public:
  PoseRefiner(const io::Catalogue& catalogue, const PoseRefinementOptions& options);
  ~PoseRefiner();
  PoseRefiner(const PoseRefiner&) = delete;
  PoseRefiner& operator=(const PoseRefiner&) = delete;

  const PoseRefinementOptions& options() const { return options_; }
  // `indices` select the object's points in `points_in_tray`. Throws Error for a kind not in the
  // catalogue given at construction.
  PoseFit Refine(const io::ObjectKind& kind, const io::Points3& points_in_tray,
                 const std::vector<int>& indices, const PlanarPose& initial) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  PoseRefinementOptions options_;
};

}  // namespace bodyspace::perception
