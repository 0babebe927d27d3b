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
  int max_iterations = 40;              // per ICP pass
  double max_correspondence = 0.006;    // m, first pass (the initial box is within a few mm)
  double final_correspondence = 0.003;  // m, second pass, about 1.5 sigma of the sensor noise
  // A pass ends when an iteration moves the pose by less than this squared translation (m^2,
  // 1e-10: 10 um) and turns it by less than acos(rotation_epsilon) (1 - 1e-8: 0.008 deg).
  double transformation_epsilon = 1e-10;
  double rotation_epsilon = 1.0 - 1e-8;
  int max_source_points = 1500;  // observed points used (a regular subsample beyond)
  // m; points of a box's top farther than this from its edges and holes carry only its height
  // and are thinned to one in interior_stride.
  double interior_band = 0.006;
  int interior_stride = 8;
  // m; points of a stand's cluster higher than its top by this are parts in its holes and stay
  // out of the stand's fit.
  double above_top_cut = 0.005;

  bool IsValid(std::string* error) const;
};

struct PoseFit {
  PlanarPose pose;
  bool converged = false;
  int iterations = 0;  // ICP iterations of both passes
  double time = 0.0;   // s
  int source_points = 0;
  double rmse = 0.0;          // m, of the inliers' distances to the model after the fit
  double inlier_share = 0.0;  // of the source points within final_correspondence of the model
};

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
