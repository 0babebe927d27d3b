#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "hw/robot_model.h"
#include "learn/body_model.h"
#include "plan/body_evaluator.h"

namespace bodyspace::plan {

// What is allowed between arms: the anticipated clearance of two arms' planned motions, from
// their LEARNT body models only (Bhat & Mohan 2018, "Goal-Directed Spatial Reasoning for Joint
// Operation in Shared Workspace"). The original system compared the wrist (joint 5) and flange
// (joint 6) frames of the two arms against 300 mm; a body model that predicts the TCP and the
// flange gives the flange point and the gripper axis, and the wrist lies on that axis beyond
// the flange, so those two distal points are reconstructed from the prediction.
struct MotionCheckOptions {
  // Two arms whose distal points come closer than this are anticipated to collide (m). The
  // original system's 300 mm: coarse, as the learnt points stand for whole forearms.
  double threshold = 0.30;
  // Distance of the wrist centre beyond the flange along the gripper axis (m): the TX90L's
  // and RX130B's joint 5 to flange (0.100 and 0.110 m in cell.md).
  double wrist_beyond_flange = 0.10;
  // Time resolution of the comparison (s); at 30 % override a wrist moves a few cm in it.
  double time_step = 0.05;

  bool IsValid(std::string* error) const;
};

// An arm's planned motion over its own time axis: distal points predicted by its body model at
// t0 + k * time_step (world, m). Before t0 and after the end the arm is elsewhere (at home,
// outside the shared space) and is not compared.
struct PredictedMotion {
  double time_step = 0.05;
  std::vector<Eigen::Vector3d> flange;
  std::vector<Eigen::Vector3d> wrist;
  double duration() const { return flange.empty() ? 0.0 : (flange.size() - 1) * time_step; }
};

class MotionChecker {
 public:
  explicit MotionChecker(MotionCheckOptions options = {}) : options_(options) {}
  const MotionCheckOptions& options() const { return options_; }

  // Predicts the distal points along a timed joint trajectory (t from 0, rad) with `body`.
  PredictedMotion Predict(BodyEvaluator& body, const std::vector<double>& t,
                          const std::vector<hw::Joints>& q) const;
  // Smallest distance between the distal points of `a` started at absolute time `a_start` and
  // `b` started at `b_start`, over their common time (m); +infinity when they do not overlap.
  // `when` receives the time of the closest approach and `where_a` / `where_b` the points.
  double Clearance(const PredictedMotion& a, double a_start, const PredictedMotion& b,
                   double b_start, double* when = nullptr, Eigen::Vector3d* where_a = nullptr,
                   Eigen::Vector3d* where_b = nullptr) const;
  bool Collides(const PredictedMotion& a, double a_start, const PredictedMotion& b,
                double b_start) const {
    return Clearance(a, a_start, b, b_start) < options_.threshold;
  }

 private:
  MotionCheckOptions options_;
};

}  // namespace bodyspace::plan
