#include "hw/reachability.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

namespace bodyspace::hw {
namespace {

using Vector6d = Eigen::Matrix<double, 6, 1>;
using Matrix6d = Eigen::Matrix<double, 6, 6>;

std::string Describe(const char* field, double value, const char* rule) {
  std::ostringstream out;
  out << "TopDownIkOptions." << field << " = " << value << ": " << rule;
  return out.str();
}

// Van der Corput radical inverse of n in `base`: the Halton sequence's coordinates.
double RadicalInverse(unsigned n, unsigned base) {
  double inverse = 1.0 / base, value = 0.0, f = inverse;
  while (n > 0) {
    value += f * (n % base);
    n /= base;
    f *= inverse;
  }
  return value;
}

// One evaluation of the top-down residual and its Jacobian.
struct Evaluation {
  Vector6d residual;
  Matrix6d jacobian;
  double cost = 0.0;            // squared norm of the residual
  double position_error = 0.0;  // m
  double axis_error = 0.0;      // rad
};

class TopDownProblem {
 public:
  TopDownProblem(const RobotModel& model, const Eigen::Vector3d& target,
                 const Eigen::Vector3d& down, double axis_weight)
      : model_(model), target_(target), down_(down), w_(axis_weight) {}

  void Evaluate(const Joints& q, Evaluation* e) const {
    RobotModel::Screws s;
    model_.EvaluateScrews(q, &s);
    const Eigen::Vector3d p = s.base_from_tcp.translation();
    const Eigen::Vector3d z = s.base_from_tcp.linear().col(2);
    e->residual.head<3>() = p - target_;
    e->residual.tail<3>() = w_ * (z - down_);
    for (int i = 0; i < RobotModel::kNumJoints; ++i) {
      e->jacobian.block<3, 1>(0, i) = s.axis[i].cross(p - s.origin[i]);
      e->jacobian.block<3, 1>(3, i) = w_ * s.axis[i].cross(z);
    }
    e->cost = e->residual.squaredNorm();
    e->position_error = e->residual.head<3>().norm();
    e->axis_error = std::atan2(z.cross(down_).norm(), z.dot(down_));
  }

 private:
  const RobotModel& model_;
  Eigen::Vector3d target_, down_;
  double w_;
};

struct LmOutcome {
  Joints q;
  Evaluation e;
  int iterations = 0;
  bool converged = false;
};

// Bounded Levenberg-Marquardt (Marquardt 1963 scaling; a variable at a bound whose descent
// direction points outward is held for the step, the rest are projected onto the box).
LmOutcome RunLm(const TopDownProblem& problem, const Joints& start, const Joints& lo,
                const Joints& hi, bool hold_j6, const TopDownIkOptions& options) {
  LmOutcome out;
  out.q = start.cwiseMax(lo).cwiseMin(hi);
  problem.Evaluate(out.q, &out.e);
  // Iterate a little past the tolerances: convergence is quadratic there, so the margin costs
  // one or two iterations and makes the accepted solutions robust to rounding.
  const double p_goal = 0.01 * options.position_tolerance;
  const double a_goal = 0.01 * options.axis_tolerance;
  double lambda = 1e-3;
  // A start that lowers the cost by less than 1 % for this many steps in a row has stalled
  // far from the target (near a solution the decrease is quadratic, not slow).
  constexpr double kSlowDecrease = 0.99;
  constexpr int kSlowSteps = 5;
  int slow = 0;
  Evaluation trial;
  for (; out.iterations < options.max_iterations; ++out.iterations) {
    if (out.e.position_error < p_goal && out.e.axis_error < a_goal) break;
    const Matrix6d h = out.e.jacobian.transpose() * out.e.jacobian;
    const Vector6d g = out.e.jacobian.transpose() * out.e.residual;
    std::array<bool, 6> held{};
    for (int i = 0; i < 6; ++i) {
      const bool at_lo = out.q[i] <= lo[i] + 1e-12 && g[i] > 0;  // descent -g points below
      const bool at_hi = out.q[i] >= hi[i] - 1e-12 && g[i] < 0;
      held[i] = at_lo || at_hi || (hold_j6 && i == 5);
    }
    if (g.norm() < 1e-15) break;  // stationary: a local minimum or the solution
    bool accepted = false;
    while (!accepted && lambda < 1e10) {
      Matrix6d a = h;
      Vector6d b = -g;
      for (int i = 0; i < 6; ++i) a(i, i) += lambda * (h(i, i) + 1e-9);
      for (int i = 0; i < 6; ++i) {
        if (!held[i]) continue;
        a.row(i).setZero();
        a.col(i).setZero();
        a(i, i) = 1.0;
        b[i] = 0.0;
      }
      const Vector6d step = a.ldlt().solve(b);
      const Joints q_new = (out.q + step).cwiseMax(lo).cwiseMin(hi);
      problem.Evaluate(q_new, &trial);
      if (trial.cost < out.e.cost) {
        // Creeping along a bound towards an unreachable target: give up on this start.
        slow = trial.cost > kSlowDecrease * out.e.cost ? slow + 1 : 0;
        out.q = q_new;
        out.e = trial;
        lambda = std::max(lambda / 3.0, 1e-12);
        accepted = true;
      } else {
        lambda *= 4.0;
      }
    }
    if (!accepted || slow >= kSlowSteps) break;
  }
  out.converged = out.e.position_error <= options.position_tolerance &&
                  out.e.axis_error <= options.axis_tolerance;
  return out;
}

}  // namespace

bool TopDownIkOptions::IsValid(std::string* error) const {
  std::string message;
  if (!(position_tolerance > 0) || !std::isfinite(position_tolerance)) {
    message = Describe("position_tolerance", position_tolerance, "must be finite and > 0 (m)");
  } else if (!(axis_tolerance > 0 && axis_tolerance < M_PI)) {
    message = Describe("axis_tolerance", axis_tolerance, "must lie in (0, pi) (rad)");
  } else if (max_iterations < 1) {
    message = Describe("max_iterations", max_iterations, "must be >= 1");
  } else if (restarts < 0) {
    message = Describe("restarts", restarts, "must be >= 0");
  } else if (!std::isfinite(table_clearance)) {
    message = Describe("table_clearance", table_clearance, "must be finite (m)");
  } else if (!(axis_weight > 0) || !std::isfinite(axis_weight)) {
    message = Describe("axis_weight", axis_weight, "must be finite and > 0 (m/rad)");
  }
  if (error != nullptr) *error = message;
  return message.empty();
}

const char* TopDownIkStatusName(TopDownIkStatus status) {
  switch (status) {
    case TopDownIkStatus::kSolved:
      return "solved";
    case TopDownIkStatus::kOutOfReach:
      return "out of reach";
    case TopDownIkStatus::kNotConverged:
      return "not converged";
    case TopDownIkStatus::kOnlyInTable:
      return "only in the table";
    case TopDownIkStatus::kInvalidOptions:
      return "invalid options";
  }
  return "unknown";
}

Box TableBox(const io::TrayDescription& tray) {
  Box box;
  box.min = Eigen::Vector3d(tray.min_xy.x(), tray.min_xy.y(), kTableBottom);
  box.max = Eigen::Vector3d(tray.max_xy.x(), tray.max_xy.y(), 0.0);
  return box;
}

double TableClearance(const RobotModel& model, const Eigen::Isometry3d& world_from_base,
                      const Box& table, const Joints& q) {
  RobotModel::Frames frames;
  model.ForwardKinematics(q, &frames);
  for (Eigen::Isometry3d& f : frames) f = world_from_base * f;
  double clearance = std::numeric_limits<double>::infinity();
  for (int i = 0; i < static_cast<int>(model.capsules().size()); ++i) {
    clearance = std::min(clearance, CapsuleBoxDistance(model.CapsuleAt(i, frames), table));
  }
  return clearance;
}

double TableClearance(const Arm& arm, const Joints& q) {
  return TableClearance(arm.model, arm.world_from_base, TableBox(arm.tray), q);
}

TopDownIkResult SolveTopDownIk(const Arm& arm, const Eigen::Vector3d& tcp_in_world,
                               const TopDownIkOptions& options,
                               const std::optional<Joints>& start) {
  TopDownIkResult result;
  if (!options.IsValid(nullptr)) {
    result.status = TopDownIkStatus::kInvalidOptions;
    return result;
  }
  const RobotModel& model = arm.model;
  const Joints lo = options.use_working_range ? arm.work_lower() : model.lower();
  const Joints hi = options.use_working_range ? arm.work_upper() : model.upper();
  const Eigen::Isometry3d base_from_world = arm.world_from_base.inverse();
  const Eigen::Vector3d target = base_from_world * tcp_in_world;
  const Eigen::Vector3d down = base_from_world.linear() * Eigen::Vector3d(0, 0, -1);

  // Quick reject: with the tool vertical the wrist point is fixed by the target, and it must
  // lie within the summed link lengths of joint 2's circle.
  const RobotModel::ReachGeometry& reach = model.reach_geometry();
  const double slack = options.position_tolerance + 1e-9;
  const Eigen::Vector3d wrist_target =
      reach.tcp_on_wrist_axis ? Eigen::Vector3d(target - reach.wrist_to_tcp * down) : target;
  const double max_reach =
      reach.tcp_on_wrist_axis ? reach.max_shoulder_to_wrist : reach.max_shoulder_to_tcp;
  if (model.DistanceToShoulderCircle(wrist_target) > max_reach + slack) {
    result.status = TopDownIkStatus::kOutOfReach;
    result.q = (0.5 * (lo + hi)).eval();
    return result;
  }

  const Joints mid = 0.5 * (lo + hi);
  // j1 aimed at the target: rotate the mid-range pose about j1's axis until its wrist point
  // lies in the target's half-plane.
  Joints aimed = mid;
  {
    Joints probe = mid;
    probe[0] = 0.0;
    const Eigen::Vector3d axis = reach.shoulder_axis;
    const Eigen::Vector3d from = model.WristPoint(probe) - reach.shoulder_centre;
    const Eigen::Vector3d to = wrist_target - reach.shoulder_centre;
    const Eigen::Vector3d from_perp = from - from.dot(axis) * axis;
    const Eigen::Vector3d to_perp = to - to.dot(axis) * axis;
    double angle = std::atan2(axis.dot(from_perp.cross(to_perp)), from_perp.dot(to_perp));
    // Of angle + 2 pi k, take the one nearest the range.
    double best = angle, best_gap = std::numeric_limits<double>::infinity();
    for (int k = -1; k <= 1; ++k) {
      const double a = angle + 2 * M_PI * k;
      const double gap = std::max({lo[0] - a, a - hi[0], 0.0});
      if (gap < best_gap) best = a, best_gap = gap;
    }
    aimed[0] = best;
  }

  const TopDownProblem problem(model, target, down, options.axis_weight);
  const Box table = TableBox(arm.tray);
  const bool hold_j6 = reach.tcp_on_wrist_axis;
  const int total = (start ? 1 : 0) + 1 + options.restarts;
  double best_cost = std::numeric_limits<double>::infinity();
  bool in_table = false;
  for (int s = 0; s < total; ++s) {
    Joints q0;
    int k = s - (start ? 1 : 0);
    if (start && s == 0) {
      q0 = *start;
    } else if (k == 0) {
      q0 = aimed;
    } else {
      // Halton points over j1..j5; j6 stays mid-range (it is free for a top-down grasp).
      static constexpr unsigned kBases[5] = {2, 3, 5, 7, 11};
      const unsigned index = options.seed * 1009u + static_cast<unsigned>(k);
      q0 = mid;
      for (int i = 0; i < 5; ++i) {
        q0[i] = lo[i] + RadicalInverse(index, kBases[i]) * (hi[i] - lo[i]);
      }
    }
    LmOutcome outcome = RunLm(problem, q0, lo, hi, hold_j6, options);
    result.iterations += outcome.iterations;
    ++result.starts;
    const auto clear_of_table = [&](const Joints& q) {
      return TableClearance(model, arm.world_from_base, table, q) >= options.table_clearance;
    };
    bool clear = !options.check_table || clear_of_table(outcome.q);
    if (outcome.converged && !clear && hold_j6) {
      // Yaw is free: near the table's edge another j6 may swing the fingers and palm clear.
      constexpr int kYawSteps = 12;
      const Joints q = outcome.q;
      for (int k = 0; k < kYawSteps && !clear; ++k) {
        outcome.q[5] = lo[5] + (k + 0.5) / kYawSteps * (hi[5] - lo[5]);
        clear = clear_of_table(outcome.q);
      }
      if (!clear) outcome.q = q;
    }
    if (outcome.converged && clear) {
      result.success = true;
      result.status = TopDownIkStatus::kSolved;
      result.q = outcome.q;
      result.position_error = outcome.e.position_error;
      result.axis_error = outcome.e.axis_error;
      return result;
    }
    in_table = in_table || outcome.converged;
    if (outcome.e.cost < best_cost) {
      best_cost = outcome.e.cost;
      result.q = outcome.q;
      result.position_error = outcome.e.position_error;
      result.axis_error = outcome.e.axis_error;
    }
  }
  result.status = in_table ? TopDownIkStatus::kOnlyInTable : TopDownIkStatus::kNotConverged;
  return result;
}

}  // namespace bodyspace::hw
