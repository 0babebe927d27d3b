#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "hw/robot_model.h"
#include "plan/body_evaluator.h"
#include "plan/tcp_sensor.h"

namespace bodyspace::plan {

using hw::Joints;

// How joint motion answers the virtual torques (the paper's A_int).
enum class Admittance {
  // A_int = a I, the paper's and the original system's choice: a plain transpose-Jacobian
  // relaxation, slow near the target (hundreds of steps).
  kConstant,
  // A_int = (J^T K J + lambda I)^-1: each joint yields in proportion to how little the field
  // can push it, so the relaxation reaches equilibrium in a few dozen steps (a damped
  // least-squares admittance; Mussa-Ivaldi & Morasso's PMP allows any positive definite A_int).
  kAdaptive,
};

struct PmpOptions {
  Admittance admittance = Admittance::kAdaptive;
  double k_ext = 1.0;                  // extrinsic stiffness of the TCP field (relative units)
  double k_flange = 1.0;               // stiffness of the field that holds the flange above the TCP
  double constant_admittance = 4.0;    // rad / (m * unit stiffness) per step, kConstant only
  double damping = 1e-4;               // lambda of kAdaptive, relative to trace(J^T K J) / 6
  double wrist_rest_stiffness = 0.02;  // pull of j4 and j6 towards their rest angles (rad/step)
  Joints rest = Joints::Zero();        // rest angles of the wrist field (j4, j6 used)
  // Time-base generator: the virtual target runs from the start to the goal along a
  // minimum-jerk profile xi(z) = 6z^5 - 15z^4 + 10z^3 in this many steps (the joint path).
  int tbg_steps = 40;
  int max_settle_steps = 60;     // further relaxation on the goal after the TBG ends
  double converged = 2e-5;       // m: model-predicted miss at which relaxation stops early
  double max_joint_step = 0.05;  // rad: largest joint change per step (keeps Euler stable)
  // Closed loop: corrections of the virtual target from measured tool positions.
  int max_feedback_rounds = 6;
  double feedback_tolerance = 1e-4;  // m: stop correcting below this measured miss
  // Verdicts (judged on measurements when a sensor is given, else on the model).
  double reach_tolerance = 1e-3;               // m
  double axis_tolerance = 2.0 * M_PI / 180.0;  // rad, gripper axis from vertical
  double open_loop_tolerance = 5e-3;           // m, the model's own miss without a sensor

  bool IsValid(std::string* error) const;
};

// What is asked: bring the TCP of one arm from `start` to `target` (world), approaching with
// the gripper vertical when the model predicts the flange.
struct ReachProblem {
  Joints start = Joints::Zero();
  Eigen::Vector3d target = Eigen::Vector3d::Zero();
  bool vertical = true;
  // m from the flange to the TCP along the gripper axis: the described tool's
  // (hw::RobotModel::tcp_offset), which the caller states; 0 is refused when `vertical`.
  double tcp_offset = 0.0;
};

enum class ReachStatus { kReached, kUnreachable, kInvalid };
const char* ToString(ReachStatus status);

struct ReachResult {
  ReachStatus status = ReachStatus::kInvalid;
  std::string message;
  Joints q = Joints::Zero();                  // final configuration
  std::vector<Joints> joint_path;             // start ... final, one entry per relaxation step kept
  std::vector<Eigen::Vector3d> tcp_path;      // the model's predicted TCP along joint_path
  double predicted_miss = 0.0;                // m, |target - model TCP| at the end (open loop)
  double predicted_axis_error = 0.0;          // rad, model's gripper axis from vertical
  std::optional<double> measured_miss;        // m, closed loop
  std::optional<double> measured_axis_error;  // rad
  int steps = 0;
  int feedback_rounds = 0;
  bool IsReached() const { return status == ReachStatus::kReached; }
  std::string BriefReport() const;
};

// The passive motion paradigm on a learnt body model (Mussa-Ivaldi, Morasso & Zaccaria 1988;
// Mohan & Morasso 2011): a force field F = K (x_T - x) on the end effector, torques J^T F, joint
// motion A_int J^T F, integrated to equilibrium while a time-base generator moves the virtual
// target to the goal in finite time. Joint angles stay inside the domain (the cell's working
// ranges intersected with the model's training range). Not thread-safe: one per thread.
class PmpReacher {
 public:
  PmpReacher(const learn::BodyModel& model, const Joints& lower, const Joints& upper,
             PmpOptions options = {});

  const PmpOptions& options() const { return options_; }
  // Internal simulation only (open loop), or closed with `sensor` readings.
  ReachResult Reach(const ReachProblem& problem, const TcpSensor* sensor = nullptr);
  std::vector<ReachResult> ReachBatch(const std::vector<ReachProblem>& problems,
                                      const TcpSensor* sensor = nullptr);

 private:
  // Relaxes from q towards the goal outputs; appends the path when `path` is given.
  int Relax(Joints* q, const Eigen::VectorXd& goal, int tbg_steps, ReachResult* path);
  Eigen::VectorXd GoalOutputs(const Eigen::Vector3d& tcp, const ReachProblem& p) const;

  BodyEvaluator body_;
  Joints lower_, upper_;
  PmpOptions options_;
  Eigen::VectorXd out_;
  Eigen::Matrix<double, Eigen::Dynamic, 6> jac_;
};

}  // namespace bodyspace::plan
