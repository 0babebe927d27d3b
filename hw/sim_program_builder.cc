#include "hw/sim_program_builder.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "io/error.h"

namespace bodyspace::hw {

ProgramBuilder::ProgramBuilder(const Cell& cell, const io::Scene& scene,
                               const TrajectoryTimingOptions& timing)
    : cell_(cell), timing_(timing) {
  std::string error;
  if (!timing_.IsValid(&error)) throw Error("ProgramBuilder: invalid timing options: " + error);
  program_.cell = cell.description().name;
  program_.scene_sha256 = io::SceneDigest(scene);
  for (const Arm& arm : cell.arms()) {
    io::ArmProgram ap;
    ap.name = arm.name();
    ap.joint_names = arm.model.joint_names();
    ap.home = arm.home();
    program_.arms.push_back(ap);
    state_.push_back({0.0, arm.home()});
  }
}

int ProgramBuilder::Index(const std::string& arm) const {
  const int a = program_.ArmIndex(arm);
  if (a < 0) throw Error("ProgramBuilder: the cell has no arm \"" + arm + "\"");
  return a;
}

int ProgramBuilder::Append(int a, io::ProgramStep step) {
  auto& steps = program_.arms[a].steps;
  step.index = static_cast<int>(steps.size());
  state_[a].now = step.t_end;
  steps.push_back(std::move(step));
  return steps.back().index;
}

int ProgramBuilder::MoveTo(const std::string& arm, const Joints& target) {
  return MoveAlong(arm, {target});
}

int ProgramBuilder::MoveAlong(const std::string& arm, const std::vector<Joints>& path) {
  const int a = Index(arm);
  std::vector<Joints> waypoints = {state_[a].q};
  waypoints.insert(waypoints.end(), path.begin(), path.end());
  const TrajectoryTimingResult timed = TimeJointPath(waypoints, cell_.arms()[a].model, timing_);
  if (!timed.ok()) throw Error("ProgramBuilder: move of " + arm + ": " + timed.message);
  if (timed.path.t.size() < 2) return -1;
  io::ProgramStep step;
  step.type = io::StepType::kMove;
  step.t_start = state_[a].now;
  for (std::size_t k = 0; k < timed.path.t.size(); ++k) {
    step.trajectory.t.push_back(state_[a].now + timed.path.t[k]);
    step.trajectory.q.push_back(timed.path.q[k]);
  }
  step.t_end = step.trajectory.t.back();
  state_[a].q = timed.path.q.back();
  return Append(a, std::move(step));
}

Joints ProgramBuilder::SolveIk(int a, const Eigen::Vector3d& tcp, const Joints& start) const {
  const TopDownIkResult ik = SolveTopDownIk(cell_.true_arms()[a], tcp, ik_, start);
  if (!ik.success) {
    std::ostringstream s;
    s << "ProgramBuilder: " << cell_.arms()[a].name() << " cannot reach (" << tcp.x() << ", "
      << tcp.y() << ", " << tcp.z() << ") m top-down: " << TopDownIkStatusName(ik.status);
    throw Error(s.str());
  }
  return ik.q;
}

namespace {

double Wrap(double a) { return std::remainder(a, 2.0 * M_PI); }

// Direction (yaw about world z) of the gripper's jaw travel, its TCP x axis.
double JawYaw(const Arm& arm, const Joints& q) {
  const Eigen::Vector3d x = (arm.world_from_base * arm.model.BaseFromTcp(q)).linear().col(0);
  return std::atan2(x.y(), x.x());
}

// Turns j6 so the jaws open along `yaw` (mod pi), by the smallest turn within the working range.
Joints WithJawYaw(const Arm& arm, Joints q, double yaw) {
  const double now = JawYaw(arm, q);
  Joints probe = q;
  probe[5] += 0.1;
  // j6 turns the jaws about the tool axis; which way round depends on the axis' direction.
  const double sign = Wrap(JawYaw(arm, probe) - now) > 0 ? 1.0 : -1.0;
  const double turn = std::remainder(sign * (yaw - now), M_PI);
  double best = q[5];
  double best_turn = std::numeric_limits<double>::infinity();
  for (int k = -4; k <= 4; ++k) {
    const double j6 = q[5] + turn + k * M_PI;
    if (j6 < arm.work_lower()[5] || j6 > arm.work_upper()[5]) continue;
    if (std::abs(j6 - q[5]) < best_turn) best_turn = std::abs(j6 - q[5]), best = j6;
  }
  q[5] = best;
  return q;
}

}  // namespace

int ProgramBuilder::MoveToTcp(const std::string& arm, const Eigen::Vector3d& tcp,
                              std::optional<double> jaw_yaw) {
  const int a = Index(arm);
  Joints q = SolveIk(a, tcp, state_[a].q);
  if (jaw_yaw) q = WithJawYaw(cell_.true_arms()[a], q, *jaw_yaw);
  return MoveTo(arm, q);
}

int ProgramBuilder::MoveLineTo(const std::string& arm, const Eigen::Vector3d& tcp,
                               double line_step) {
  const int a = Index(arm);
  if (!(line_step > 0.0)) throw Error("ProgramBuilder: line_step must be positive");
  const Eigen::Vector3d from = cell_.true_arms()[a].TcpInWorld(state_[a].q);
  const int pieces = std::max(1, static_cast<int>(std::ceil((tcp - from).norm() / line_step)));
  std::vector<Joints> path;
  Joints seed = state_[a].q;
  for (int p = 1; p <= pieces; ++p) {
    seed = SolveIk(a, from + (tcp - from) * (static_cast<double>(p) / pieces), seed);
    path.push_back(seed);
  }
  return MoveAlong(arm, path);
}

int ProgramBuilder::Grasp(const std::string& arm, const std::string& object,
                          const Eigen::Vector3d& tcp, double duration) {
  const int a = Index(arm);
  if (!(duration >= 0.0)) throw Error("ProgramBuilder: a grasp cannot take negative time");
  io::ProgramStep step;
  step.type = io::StepType::kGrasp;
  step.t_start = state_[a].now;
  step.t_end = step.t_start + duration;
  step.object = object;
  step.tcp = tcp;
  return Append(a, std::move(step));
}

int ProgramBuilder::Release(const std::string& arm, const std::string& object,
                            const std::optional<std::string>& hole, const Eigen::Vector3d& tcp,
                            double duration) {
  const int a = Index(arm);
  if (!(duration >= 0.0)) throw Error("ProgramBuilder: a release cannot take negative time");
  io::ProgramStep step;
  step.type = io::StepType::kRelease;
  step.t_start = state_[a].now;
  step.t_end = step.t_start + duration;
  step.object = object;
  if (hole && !hole->empty()) step.hole = hole;
  step.tcp = tcp;
  return Append(a, std::move(step));
}

int ProgramBuilder::WaitFor(const std::string& arm, const std::string& other_arm, int step_index) {
  const int a = Index(arm);
  const int b = Index(other_arm);
  if (a == b) throw Error("ProgramBuilder: " + arm + " cannot wait for itself");
  const auto& theirs = program_.arms[b].steps;
  if (step_index < 0 || step_index >= static_cast<int>(theirs.size())) {
    throw Error("ProgramBuilder: " + arm + " waits for " + other_arm + " step " +
                std::to_string(step_index) + ", which does not exist yet");
  }
  io::ProgramStep step;
  step.type = io::StepType::kWait;
  step.t_start = state_[a].now;
  step.t_end = std::max(step.t_start, theirs[step_index].t_end);
  step.wait_arm = other_arm;
  step.wait_step = step_index;
  return Append(a, std::move(step));
}

double ProgramBuilder::Now(const std::string& arm) const { return state_[Index(arm)].now; }

const Joints& ProgramBuilder::Where(const std::string& arm) const { return state_[Index(arm)].q; }

const io::ArmProgram& ProgramBuilder::ArmSteps(const std::string& arm) const {
  return program_.arms[Index(arm)];
}

io::Program ProgramBuilder::Build() const {
  io::ValidateProgram(program_, "ProgramBuilder");
  return program_;
}

}  // namespace bodyspace::hw
