#include "hw/val3_export.h"

#include "io/error.h"

namespace bodyspace::hw {
namespace {

io::Val3Pose PoseOf(const Eigen::Isometry3d& t) {
  io::Val3Pose p;
  p.xyz = t.translation();
  p.rxyz = io::Val3Angles(t.linear());
  return p;
}

double AngleBetween(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  return Eigen::AngleAxisd(a.transpose() * b).angle();
}

// The move's end pose when its TCP runs straight with a constant orientation.
std::optional<Eigen::Isometry3d> StraightLine(const RobotModel& model,
                                              const io::JointTrajectory& tr,
                                              const Val3ExportOptions& o) {
  const Eigen::Isometry3d first = model.BaseFromTcp(tr.q.front());
  const Eigen::Isometry3d last = model.BaseFromTcp(tr.q.back());
  const Eigen::Vector3d line = last.translation() - first.translation();
  const double length = line.norm();
  if (length < o.min_line_length) return std::nullopt;
  const Eigen::Vector3d dir = line / length;
  double along_before = -1e-9;
  for (const io::ProgramJoints& q : tr.q) {
    const Eigen::Isometry3d t = model.BaseFromTcp(q);
    const Eigen::Vector3d d = t.translation() - first.translation();
    const double along = d.dot(dir);
    // Forward along the line only: movel does not come back.
    if (along < along_before - o.line_tolerance) return std::nullopt;
    along_before = std::max(along_before, along);
    if ((d - along * dir).norm() > o.line_tolerance) return std::nullopt;
    if (AngleBetween(t.linear(), first.linear()) > o.angle_tolerance) return std::nullopt;
  }
  return last;
}

}  // namespace

bool Val3ExportOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& what) {
    if (error != nullptr) *error = what;
    return false;
  };
  if (!(speed_percent > 0.0 && speed_percent <= 100.0)) {
    return fail("speed_percent: must be in (0, 100]");
  }
  if (!(line_tolerance > 0.0 && line_tolerance <= 0.01)) {
    return fail("line_tolerance: must be in (0, 0.01] m");
  }
  if (!(angle_tolerance > 0.0 && angle_tolerance <= 0.1)) {
    return fail("angle_tolerance: must be in (0, 0.1] rad");
  }
  if (!(min_line_length >= 0.0 && min_line_length <= 1.0)) {
    return fail("min_line_length: must be in [0, 1] m");
  }
  return true;
}

io::Val3Options Val3OptionsFor(const Cell& cell, const io::Program& program,
                               const Val3ExportOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw Error("VAL3 export: " + error);
  io::Val3Options out;
  out.speed_percent = options.speed_percent;
  std::vector<std::string> arms;
  for (const io::ArmProgram& ap : program.arms) arms.push_back(ap.name);
  for (const io::ArmProgram& ap : program.arms) {
    const Arm& arm = cell.arm(ap.name);
    io::Val3Arm va;
    const RobotModel& model = arm.model;
    const Joints zero = Joints::Zero();
    va.tool = PoseOf(model.BaseFromFlange(zero).inverse() * model.BaseFromTcp(zero));
    if (arm.description.controller_io) va.io = *arm.description.controller_io;
    const auto over = options.io_overrides.find(ap.name);
    if (over != options.io_overrides.end()) va.io = over->second;
    if (va.io && !io::CheckControllerIo(*va.io, arms, ap.name, out.counter_bits, &error)) {
      throw Error("VAL3 export: controller I/O of " + error);
    }
    for (const io::ProgramStep& s : ap.steps) {
      if (s.type != io::StepType::kMove) continue;
      if (const auto end = StraightLine(model, s.trajectory, options)) {
        va.linear_moves[s.index] = PoseOf(*end);
      }
    }
    out.arms[ap.name] = va;
  }
  return out;
}

}  // namespace bodyspace::hw
