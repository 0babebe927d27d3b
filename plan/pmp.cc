#include "plan/pmp.h"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

namespace bodyspace::plan {

bool PmpOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& what) {
    if (error != nullptr) *error = what;
    return false;
  };
  if (!(k_ext > 0.0)) return fail("k_ext: must be > 0");
  if (!(k_flange >= 0.0)) return fail("k_flange: must be >= 0");
  if (!(constant_admittance > 0.0)) return fail("constant_admittance: must be > 0");
  if (!(damping > 0.0)) return fail("damping: must be > 0");
  if (!(wrist_rest_stiffness >= 0.0 && wrist_rest_stiffness < 1.0)) {
    return fail("wrist_rest_stiffness: must be in [0, 1)");
  }
  if (tbg_steps < 1) return fail("tbg_steps: must be >= 1");
  if (max_settle_steps < 0) return fail("max_settle_steps: must be >= 0");
  if (!(converged > 0.0)) return fail("converged: must be > 0 m");
  if (!(max_joint_step > 0.0 && max_joint_step <= 0.5))
    return fail("max_joint_step: must be in (0, 0.5] rad");
  if (max_feedback_rounds < 0) return fail("max_feedback_rounds: must be >= 0");
  if (!(feedback_tolerance > 0.0)) return fail("feedback_tolerance: must be > 0 m");
  if (!(reach_tolerance > 0.0)) return fail("reach_tolerance: must be > 0 m");
  if (!(axis_tolerance > 0.0)) return fail("axis_tolerance: must be > 0 rad");
  if (!(open_loop_tolerance > 0.0)) return fail("open_loop_tolerance: must be > 0 m");
  return true;
}

const char* ToString(ReachStatus status) {
  switch (status) {
    case ReachStatus::kReached:
      return "reached";
    case ReachStatus::kUnreachable:
      return "unreachable";
    case ReachStatus::kInvalid:
      return "invalid";
  }
  return "unknown";
}

std::string ReachResult::BriefReport() const {
  std::ostringstream s;
  s.precision(3);
  s << ToString(status);
  if (!message.empty()) s << ": " << message;
  s << " (model miss " << predicted_miss * 1e3 << " mm";
  if (measured_miss) s << ", measured miss " << *measured_miss * 1e3 << " mm";
  if (measured_axis_error) s << ", axis " << *measured_axis_error * 180.0 / M_PI << " deg";
  s << ", " << steps << " steps, " << feedback_rounds << " corrections)";
  return s.str();
}

PmpReacher::PmpReacher(const learn::BodyModel& model, const Joints& lower, const Joints& upper,
                       PmpOptions options)
    : body_(model), options_(std::move(options)) {
  // The model only knows the configurations it was trained on.
  lower_ = lower.cwiseMax(body_.domain_lower());
  upper_ = upper.cwiseMin(body_.domain_upper());
  for (int k = 0; k < 6; ++k) {
    if (lower_[k] > upper_[k]) {  // disjoint ranges: trust the cell's working range
      lower_[k] = lower[k];
      upper_[k] = upper[k];
    }
  }
}

Eigen::VectorXd PmpReacher::GoalOutputs(const Eigen::Vector3d& tcp, const ReachProblem& p) const {
  Eigen::VectorXd goal = Eigen::VectorXd::Zero(body_.num_outputs());
  goal.head<3>() = tcp;
  if (body_.has_flange()) goal.segment<3>(3) = tcp + Eigen::Vector3d(0, 0, p.tcp_offset);
  return goal;
}

namespace {
double MinimumJerk(double z) { return z * z * z * (10.0 + z * (-15.0 + 6.0 * z)); }

double AxisFromVertical(const Eigen::Vector3d& tcp, const Eigen::Vector3d& flange) {
  const Eigen::Vector3d axis = flange - tcp;  // points up when the gripper points down
  const double n = axis.norm();
  return n > 0 ? std::acos(std::clamp(axis.z() / n, -1.0, 1.0)) : M_PI;
}
}  // namespace

int PmpReacher::Relax(Joints* q, const Eigen::VectorXd& goal, int tbg_steps, ReachResult* path) {
  const int m = body_.num_outputs();
  Eigen::VectorXd weight = Eigen::VectorXd::Constant(m, options_.k_ext);
  if (m >= 6) weight.segment<3>(3).setConstant(options_.k_flange);
  body_.Evaluate(*q, &out_, &jac_);
  const Eigen::VectorXd x0 = out_;
  const int total = tbg_steps + options_.max_settle_steps;
  int s = 0;
  // Settling towards a goal beyond reach ends at a boundary equilibrium, not at the goal: stop
  // when a window of steps no longer shortens the miss noticeably (an unreachable target would
  // otherwise spend every settle step; reachable ones converge geometrically and never stall).
  constexpr int kStallWindow = 8;
  constexpr double kStallGain = 0.02;
  double window_start_miss = std::numeric_limits<double>::infinity();
  for (s = 1; s <= total; ++s) {
    if (s > 1) body_.Evaluate(*q, &out_, &jac_);
    Eigen::VectorXd virtual_target = goal;
    if (s <= tbg_steps) {
      virtual_target = x0 + MinimumJerk(static_cast<double>(s) / tbg_steps) * (goal - x0);
    } else {
      const double miss = (goal - out_).cwiseAbs().maxCoeff();
      if (miss < options_.converged) break;  // at equilibrium on the goal
      const int settle = s - tbg_steps - 1;
      if (settle % kStallWindow == 0) {
        if (settle > 0 && miss > (1.0 - kStallGain) * window_start_miss) break;
        window_start_miss = miss;
      }
    }
    const Eigen::VectorXd force = weight.cwiseProduct(virtual_target - out_);
    const Joints torque = jac_.transpose() * force;
    Joints dq;
    Eigen::Matrix<double, 6, 6> stiffness;
    if (options_.admittance == Admittance::kAdaptive) {
      stiffness.noalias() = jac_.transpose() * weight.asDiagonal() * jac_;
      const double lambda = options_.damping * std::max(stiffness.trace() / 6.0, 1e-12);
      Eigen::Matrix<double, 6, 6> h = stiffness;
      h.diagonal().array() += lambda;
      const Eigen::LLT<Eigen::Matrix<double, 6, 6>> llt(h);
      dq = llt.solve(torque);
      // The wrist rest field acts only where the task does not care (its null space).
      Joints rest_pull = Joints::Zero();
      rest_pull[3] = options_.rest[3] - (*q)[3];
      rest_pull[5] = options_.rest[5] - (*q)[5];
      rest_pull *= options_.wrist_rest_stiffness;
      dq += rest_pull - llt.solve(stiffness * rest_pull);
    } else {
      dq = options_.constant_admittance * torque;
      dq[3] += options_.wrist_rest_stiffness * (options_.rest[3] - (*q)[3]);
      dq[5] += options_.wrist_rest_stiffness * (options_.rest[5] - (*q)[5]);
    }
    const double biggest = dq.cwiseAbs().maxCoeff();
    if (biggest > options_.max_joint_step) dq *= options_.max_joint_step / biggest;
    *q = (*q + dq).cwiseMax(lower_).cwiseMin(upper_);
    if (path != nullptr && s <= tbg_steps) {
      path->joint_path.push_back(*q);
      path->tcp_path.push_back(body_.Outputs(*q).head<3>());
    }
  }
  return std::min(s, total);
}

ReachResult PmpReacher::Reach(const ReachProblem& problem, const TcpSensor* sensor) {
  ReachResult result;
  std::string error;
  if (!options_.IsValid(&error)) {
    result.message = "invalid options: " + error;
    return result;
  }
  if (!problem.target.allFinite() || !problem.start.allFinite()) {
    result.message = "non-finite start or target";
    return result;
  }
  const bool vertical = problem.vertical && body_.has_flange();
  if (problem.vertical && !body_.has_flange()) {
    result.message = "a vertical approach needs a body model that predicts the flange";
    return result;
  }
  if (vertical && !(problem.tcp_offset > 0.0 && problem.tcp_offset < 2.0)) {
    result.message = "a vertical approach needs the tool's TCP offset in (0, 2) m";
    return result;
  }
  // A start outside the model's domain (a home beside the tray that babbling never visited)
  // is first moved into it by a joint move; the path keeps the true start so that it can be
  // executed from where the arm stands.
  Joints q = problem.start.cwiseMax(lower_).cwiseMin(upper_);
  if (q != problem.start) {
    result.joint_path.push_back(problem.start);
    result.tcp_path.push_back(body_.Outputs(problem.start).head<3>());
  }
  result.joint_path.push_back(q);
  result.tcp_path.push_back(body_.Outputs(q).head<3>());
  const Eigen::VectorXd goal = GoalOutputs(problem.target, problem);
  result.steps = Relax(&q, goal, options_.tbg_steps, &result);
  // The last step of the path is the equilibrium reached after settling.
  if (result.joint_path.back() != q) {
    result.joint_path.push_back(q);
    result.tcp_path.push_back(body_.Outputs(q).head<3>());
  }
  const Eigen::VectorXd predicted = body_.Outputs(q);
  result.predicted_miss = (problem.target - predicted.head<3>()).norm();
  result.predicted_axis_error =
      body_.has_flange() ? AxisFromVertical(predicted.head<3>(), predicted.segment<3>(3)) : 0.0;

  if (sensor == nullptr) {
    result.q = q;
    const bool ok = result.predicted_miss <= options_.open_loop_tolerance &&
                    (!vertical || result.predicted_axis_error <= options_.axis_tolerance);
    result.status = ok ? ReachStatus::kReached : ReachStatus::kUnreachable;
    return result;
  }

  // Close the loop: shift the goal of the internal simulation by what the measurement says the
  // model got wrong, and relax again from where the arm is. Corrections fix the model's error
  // (about a millimetre); when the model itself stays centimetres away, the target is beyond
  // the arm and no correction can bring it closer, so the measurement is only reported.
  Eigen::VectorXd corrected = goal;
  const Eigen::Vector3d flange_goal = problem.target + Eigen::Vector3d(0, 0, problem.tcp_offset);
  TcpSensor::Reading reading = sensor->Measure(q);
  const bool model_reaches =
      result.predicted_miss <= options_.open_loop_tolerance &&
      (!vertical || result.predicted_axis_error <= 2.0 * options_.axis_tolerance);
  double last_miss = std::numeric_limits<double>::infinity();
  for (int round = 0; model_reaches && round < options_.max_feedback_rounds; ++round) {
    const Eigen::Vector3d tcp_error = problem.target - reading.tcp;
    const Eigen::Vector3d flange_error = flange_goal - reading.flange;
    const bool axis_ok =
        !vertical || AxisFromVertical(reading.tcp, reading.flange) < 0.25 * options_.axis_tolerance;
    if (tcp_error.norm() < options_.feedback_tolerance && axis_ok) break;
    // A correction that no longer helps (the goal at the edge of the joint ranges) ends it.
    if (tcp_error.norm() > 0.9 * last_miss && tcp_error.norm() < options_.reach_tolerance &&
        axis_ok) {
      break;
    }
    last_miss = tcp_error.norm();
    corrected.head<3>() += tcp_error;
    if (body_.has_flange()) corrected.segment<3>(3) += flange_error;
    result.steps += Relax(&q, corrected, 0, nullptr);
    ++result.feedback_rounds;
    reading = sensor->Measure(q);
  }
  if (result.joint_path.back() != q) {
    result.joint_path.push_back(q);
    result.tcp_path.push_back(body_.Outputs(q).head<3>());
  }
  result.q = q;
  result.measured_miss = (problem.target - reading.tcp).norm();
  result.measured_axis_error = AxisFromVertical(reading.tcp, reading.flange);
  const bool ok = *result.measured_miss <= options_.reach_tolerance &&
                  (!vertical || *result.measured_axis_error <= options_.axis_tolerance);
  result.status = ok ? ReachStatus::kReached : ReachStatus::kUnreachable;
  if (!ok) {
    std::ostringstream s;
    s.precision(3);
    s << "stays " << *result.measured_miss * 1e3 << " mm from the target";
    result.message = s.str();
  }
  return result;
}

std::vector<ReachResult> PmpReacher::ReachBatch(const std::vector<ReachProblem>& problems,
                                                const TcpSensor* sensor) {
  std::vector<ReachResult> results;
  results.reserve(problems.size());
  for (const auto& p : problems) results.push_back(Reach(p, sensor));
  return results;
}

}  // namespace bodyspace::plan
