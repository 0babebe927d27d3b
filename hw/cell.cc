#include "hw/cell.h"

#include <utility>

#include "hw/arm_perturbation.h"
#include "io/error.h"
#include "io/number_text.h"

namespace bodyspace::hw {
namespace {

std::string Radians(double v) { return io::NumberText(v) + " rad"; }

// The working range must lie within the URDF limits, and home inside the working range: the
// URDF is only known here, so io's reader cannot check the first.
void CheckArm(const Arm& arm, const std::string& source) {
  const std::string where = source + ": arm '" + arm.name() + "'";
  const RobotModel& m = arm.model;
  // rad: a URDF written with six significant digits (urdfdom's exporter, so the calibrated
  // descriptions) rounds a limit by up to 5e-6 rad; far below any encoder's resolution.
  constexpr double kTolerance = 1e-5;
  for (int i = 0; i < RobotModel::kNumJoints; ++i) {
    const std::string& joint = m.joint_names()[i];
    Require(arm.work_lower()[i] >= m.lower()[i] - kTolerance, where,
            "working_range.lower of " + joint + " is " + Radians(arm.work_lower()[i]) +
                ", below the URDF limit " + Radians(m.lower()[i]) + " (" + m.source() + ")");
    Require(arm.work_upper()[i] <= m.upper()[i] + kTolerance, where,
            "working_range.upper of " + joint + " is " + Radians(arm.work_upper()[i]) +
                ", above the URDF limit " + Radians(m.upper()[i]) + " (" + m.source() + ")");
    Require(arm.work_lower()[i] < arm.work_upper()[i], where,
            "working_range of " + joint + " is empty or reversed");
    Require(arm.home()[i] >= arm.work_lower()[i] - kTolerance &&
                arm.home()[i] <= arm.work_upper()[i] + kTolerance,
            where,
            "home " + joint + " = " + Radians(arm.home()[i]) + " lies outside the working range " +
                Radians(arm.work_lower()[i]) + " .. " + Radians(arm.work_upper()[i]));
  }
}

}  // namespace

RobotModel::EndPoints Arm::EndPointsInWorld(const Joints& q) const {
  RobotModel::EndPoints e = model.EndPointsAt(q);
  e.tcp = world_from_base * e.tcp;
  e.flange = world_from_base * e.flange;
  e.wrist = world_from_base * e.wrist;
  e.tool_axis = world_from_base.linear() * e.tool_axis;
  return e;
}

Eigen::Vector3d Arm::TcpInWorld(const Joints& q) const { return EndPointsInWorld(q).tcp; }

Eigen::Vector3d Arm::FlangeInWorld(const Joints& q) const { return EndPointsInWorld(q).flange; }

Eigen::Vector3d Arm::ToolAxisInWorld(const Joints& q) const {
  return EndPointsInWorld(q).tool_axis;
}

bool Arm::WithinWorkingRange(const Joints& q, double tolerance) const {
  return ((q.array() >= work_lower().array() - tolerance) &&
          (q.array() <= work_upper().array() + tolerance))
      .all();
}

std::vector<Capsule> Arm::CapsulesInWorld(const Joints& q) const {
  std::vector<Capsule> capsules = model.CapsulesAt(q);
  for (Capsule& c : capsules) {
    c.a = world_from_base * c.a;
    c.b = world_from_base * c.b;
  }
  return capsules;
}

Cell Cell::Load(const std::string& cell_path) {
  return FromDescription(io::ReadCellDescription(cell_path));
}

Cell Cell::FromDescription(io::CellDescription description) {
  Cell cell;
  cell.description_ = std::move(description);
  const std::string& source = cell.description_.source;
  Require(!cell.description_.arms.empty(), source, "the cell has no arms");
  for (const io::ArmDescription& d : cell.description_.arms) {
    Require(cell.ArmIndex(d.name) < 0, source, "two arms are called '" + d.name + "'");
    Arm arm;
    arm.description = d;
    arm.model = RobotModel::FromUrdfFile(d.urdf, {cell.description_.packages, d.tool});
    arm.world_from_base = d.WorldFromBase();
    arm.tray = cell.description_.tray;
    CheckArm(arm, source);
    Arm built = d.deviation ? ApplyDeviation(arm, *d.deviation) : arm;
    built.as_built = true;
    cell.arms_.push_back(std::move(arm));
    cell.true_arms_.push_back(std::move(built));
  }
  return cell;
}

const std::vector<Arm>& Cell::true_arms() const {
  if (truth_forbidden_ > 0) {
    throw Error(description_.source + ": the arms as built were read by " + truth_forbidden_by_ +
                ", which may use only what a real cell knows (descriptions, learnt models, "
                "calibrations)");
  }
  return true_arms_;
}

const Arm& Cell::true_arm(const std::string& name) const {
  arm(name);  // the error for an unknown name
  return true_arms()[ArmIndex(name)];
}

Cell Cell::Believed(const std::map<std::string, io::ArmDeviation>& believed) const {
  io::CellDescription d = description_;
  for (io::ArmDescription& a : d.arms) {
    a.deviation.reset();
    const auto it = believed.find(a.name);
    if (it == believed.end()) continue;
    a.deviation = it->second;
    a.deviation->compliance.reset();
  }
  return FromDescription(std::move(d));
}

Cell::TruthGuard::TruthGuard(const Cell& cell, std::string who)
    : cell_(cell), previous_(cell.truth_forbidden_by_) {
  ++cell_.truth_forbidden_;
  cell_.truth_forbidden_by_ = std::move(who);
}

Cell::TruthGuard::~TruthGuard() {
  --cell_.truth_forbidden_;
  cell_.truth_forbidden_by_ = previous_;
}

bool Cell::HasDeviations() const {
  for (const io::ArmDescription& d : description_.arms) {
    if (d.deviation && !d.deviation->IsExact()) return true;
  }
  return false;
}

const Arm& Cell::arm(const std::string& name) const {
  const int i = ArmIndex(name);
  if (i < 0) {
    std::string names;
    for (const Arm& a : arms_) names += (names.empty() ? "" : ", ") + a.name();
    throw Error(description_.source + ": no arm named '" + name + "' (the cell has " + names + ")");
  }
  return arms_[i];
}

int Cell::ArmIndex(const std::string& name) const {
  for (int i = 0; i < static_cast<int>(arms_.size()); ++i) {
    if (arms_[i].name() == name) return i;
  }
  return -1;
}

}  // namespace bodyspace::hw
