#include "hw/robot_model.h"

#include <algorithm>
#include <cassert>
#include <cmath>

#include "io/error.h"
#include "io/number_text.h"

namespace bodyspace::hw {

using io::NumberText;

void RobotModel::ComputeDerivedData() {
  acceleration_ = velocity_ / kNominalTimeToMaxVelocity;
  tcp_offset_ = flange_from_tcp_.translation().dot(flange_from_tcp_.linear().col(2));

  // Length of each frame's link: the distance from its origin to the next frame's origin.
  std::array<double, kNumFrames> link_length{};
  for (int k = 0; k < kNumJoints; ++k) link_length[k] = joints_[k].origin_translation.norm();
  link_length[kNumJoints] = link6_from_flange_.translation().norm();
  link_length[kFlangeFrame] = flange_from_tcp_.translation().norm();
  link_length[kTcpFrame] = 0.0;
  constexpr double kZeroLength = 1e-6;  // m
  for (int a = 0; a < kNumFrames; ++a) {
    for (int b = a; b < kNumFrames; ++b) {
      bool adjacent = true;
      for (int k = a + 1; k < b; ++k) adjacent = adjacent && link_length[k] < kZeroLength;
      adjacent_links_[a][b] = adjacent_links_[b][a] = adjacent;
    }
  }

  // Joint 2's origin rotates with j1 on a circle about j1's axis.
  const JointSpec& j1 = joints_[0];
  const Eigen::Vector3d axis1 = j1.origin_rotation * j1.axis;
  const Eigen::Vector3d arm = j1.origin_rotation * joints_[1].origin_translation;
  const double along = arm.dot(axis1);
  reach_.shoulder_axis = axis1;
  reach_.shoulder_centre = j1.origin_translation + along * axis1;
  reach_.shoulder_radius = (arm - along * axis1).norm();
  reach_.max_shoulder_to_wrist = joints_[2].origin_translation.norm() +
                                 joints_[3].origin_translation.norm() +
                                 joints_[4].origin_translation.norm();
  reach_.max_shoulder_to_tcp = reach_.max_shoulder_to_wrist + joints_[5].origin_translation.norm() +
                               link6_from_flange_.translation().norm() +
                               flange_from_tcp_.translation().norm();

  // Spherical wrist test on deterministic configurations spread over the limits.
  reach_.tcp_on_wrist_axis = true;
  double length = 0.0;
  for (int s = 0; s < 16 && reach_.tcp_on_wrist_axis; ++s) {
    Joints q;
    for (int i = 0; i < kNumJoints; ++i) {
      // Golden-ratio sequence per joint: deterministic and well spread.
      const double u = std::fmod(0.5 + (s + 1) * 0.6180339887498949 * (i + 1.37), 1.0);
      q[i] = lower_[i] + u * (upper_[i] - lower_[i]);
    }
    const EndPoints e = EndPointsAt(q);
    const Eigen::Vector3d v = e.tcp - e.wrist;
    const double l = v.dot(e.tool_axis);
    if (s == 0) length = l;
    reach_.tcp_on_wrist_axis = (v - l * e.tool_axis).norm() < 1e-9 && std::abs(l - length) < 1e-9;
  }
  reach_.wrist_to_tcp = reach_.tcp_on_wrist_axis ? length : 0.0;
}

void RobotModel::ApplyJoint(int i, double qi, Eigen::Matrix3d* rotation,
                            Eigen::Vector3d* position) const {
  const JointSpec& spec = joints_[i];
  Eigen::Matrix3d& r = *rotation;
  *position += r * spec.origin_translation;
  if (spec.origin_rotates) r = r * spec.origin_rotation;
  if (spec.kind == AxisKind::kGeneral) {
    r = r * Eigen::AngleAxisd(qi, spec.axis).toRotationMatrix();
    return;
  }
  const double angle = spec.sign * qi;
  const double c = std::cos(angle), s = std::sin(angle);
  // Post-multiplying by a principal rotation mixes two columns.
  int u = 0, v = 1;  // R * Rz: col_u' = c col_u + s col_v, col_v' = -s col_u + c col_v
  if (spec.kind == AxisKind::kX) {
    u = 1;
    v = 2;
  } else if (spec.kind == AxisKind::kY) {
    u = 2;
    v = 0;
  }
  const Eigen::Vector3d cu = r.col(u), cv = r.col(v);
  r.col(u) = c * cu + s * cv;
  r.col(v) = c * cv - s * cu;
}

void RobotModel::ForwardKinematics(const Joints& q_in, Frames* base_from_link) const {
  Joints storage;
  const Joints& q = Effective(q_in, &storage);
  Frames& frames = *base_from_link;
  Eigen::Matrix3d r = Eigen::Matrix3d::Identity();
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  frames[0].setIdentity();
  for (int i = 0; i < kNumJoints; ++i) {
    ApplyJoint(i, q[i], &r, &p);
    Eigen::Isometry3d& f = frames[i + 1];
    f.linear() = r;
    f.translation() = p;
    f.makeAffine();
  }
  frames[kFlangeFrame] = frames[kNumJoints] * link6_from_flange_;
  frames[kTcpFrame] = frames[kFlangeFrame] * flange_from_tcp_;
}

std::vector<Eigen::Isometry3d> RobotModel::ForwardKinematics(const Joints& q) const {
  Frames frames;
  ForwardKinematics(q, &frames);
  return std::vector<Eigen::Isometry3d>(frames.begin(), frames.end());
}

Eigen::Isometry3d RobotModel::BaseFromFlange(const Joints& q_in) const {
  Joints storage;
  const Joints& q = Effective(q_in, &storage);
  Eigen::Matrix3d r = Eigen::Matrix3d::Identity();
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  for (int i = 0; i < kNumJoints; ++i) ApplyJoint(i, q[i], &r, &p);
  Eigen::Isometry3d link6 = Eigen::Isometry3d::Identity();
  link6.linear() = r;
  link6.translation() = p;
  return link6 * link6_from_flange_;
}

Eigen::Isometry3d RobotModel::BaseFromTcp(const Joints& q) const {
  return BaseFromFlange(q) * flange_from_tcp_;
}

RobotModel::EndPoints RobotModel::EndPointsAt(const Joints& q_in) const {
  Joints storage;
  const Joints& q = Effective(q_in, &storage);
  EndPoints e;
  Eigen::Matrix3d r = Eigen::Matrix3d::Identity();
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  for (int i = 0; i < kNumJoints; ++i) {
    ApplyJoint(i, q[i], &r, &p);
    if (i + 1 == kWristFrame) e.wrist = p;
  }
  const Eigen::Matrix3d r_flange = r * link6_from_flange_.linear();
  e.flange = p + r * link6_from_flange_.translation();
  e.tool_axis = r_flange * flange_from_tcp_.linear().col(2);
  e.tcp = e.flange + r_flange * flange_from_tcp_.translation();
  return e;
}

Eigen::Vector3d RobotModel::WristPoint(const Joints& q_in) const {
  Joints storage;
  const Joints& q = Effective(q_in, &storage);
  Eigen::Matrix3d r = Eigen::Matrix3d::Identity();
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  for (int i = 0; i < kWristFrame; ++i) ApplyJoint(i, q[i], &r, &p);
  return p;
}

void RobotModel::EvaluateScrews(const Joints& q_in, Screws* screws) const {
  Joints storage;
  EvaluateRigidScrews(Effective(q_in, &storage), screws);
}

void RobotModel::EvaluateRigidScrews(const Joints& q, Screws* screws) const {
  Eigen::Matrix3d r = Eigen::Matrix3d::Identity();
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  for (int i = 0; i < kNumJoints; ++i) {
    const JointSpec& spec = joints_[i];
    // The axis is fixed by the origin rotation; the joint's own rotation leaves it unchanged.
    const Eigen::Matrix3d r_joint =
        spec.origin_rotates ? Eigen::Matrix3d(r * spec.origin_rotation) : r;
    screws->origin[i] = p + r * spec.origin_translation;
    screws->axis[i] = r_joint * spec.axis;
    ApplyJoint(i, q[i], &r, &p);
  }
  Eigen::Isometry3d link6 = Eigen::Isometry3d::Identity();
  link6.linear() = r;
  link6.translation() = p;
  screws->base_from_tcp = link6 * link6_from_flange_ * flange_from_tcp_;
}

Jacobian6 RobotModel::TcpJacobian(const Joints& q) const {
  Screws s;
  EvaluateScrews(q, &s);
  const Eigen::Vector3d tcp = s.base_from_tcp.translation();
  Jacobian6 j;
  for (int i = 0; i < kNumJoints; ++i) {
    j.block<3, 1>(0, i) = s.axis[i].cross(tcp - s.origin[i]);
    j.block<3, 1>(3, i) = s.axis[i];
  }
  return j;
}

RobotModel RobotModel::WithDeviation(const io::ArmDeviation& deviation) const {
  RobotModel m = *this;
  for (int i = 0; i < kNumJoints; ++i) {
    JointSpec& spec = m.joints_[i];
    const Eigen::Isometry3d error = deviation.joint_origins[i].Transform();
    // origin * error * Rot(axis, offset): the zero offset turns the joint's frame before the
    // encoder angle does, so the axis (in the joint frame) and its fast path stay as they are.
    spec.origin_translation += spec.origin_rotation * error.translation();
    spec.origin_rotation =
        spec.origin_rotation * error.linear() *
        Eigen::AngleAxisd(deviation.joint_zero_offsets[i], spec.axis).toRotationMatrix();
    spec.origin_rotates = !spec.origin_rotation.isIdentity(1e-15);
  }
  const Eigen::Isometry3d mount = deviation.tool.Transform();
  m.flange_from_tcp_ = mount * flange_from_tcp_;
  for (LinkCapsule& c : m.capsules_) {
    if (c.link != kFlangeFrame) continue;  // the gripper's body rides on the flange
    c.a = mount * c.a;
    c.b = mount * c.b;
  }
  m.compliance_.reset();
  if (deviation.compliance && deviation.compliance->Active()) m.compliance_ = deviation.compliance;
  // Derived data from the geometry as built; the acceleration limits stay the description's,
  // and so do the adjacent links: a zero-length link made 0.1 mm long by an origin error still
  // joins its neighbours through one joint.
  m.ComputeDerivedData();
  m.adjacent_links_ = adjacent_links_;
  return m;
}

Joints RobotModel::DeflectedJoints(const Joints& q) const {
  if (!compliance_) return q;
  Screws s;
  EvaluateRigidScrews(q, &s);
  const Eigen::Vector3d tcp = s.base_from_tcp.translation();
  const Eigen::Vector3d flange = (s.base_from_tcp * flange_from_tcp_.inverse()).translation();
  // Point masses: link_k between joint k's origin and the next one (the flange after j6), the
  // tool halfway from the flange to the TCP.
  std::array<Eigen::Vector3d, kNumJoints + 1> centre;
  std::array<double, kNumJoints + 1> mass{};
  for (int k = 0; k < kNumJoints; ++k) {
    const Eigen::Vector3d& next = k + 1 < kNumJoints ? s.origin[k + 1] : flange;
    centre[k] = 0.5 * (s.origin[k] + next);
    mass[k] = compliance_->link_mass[k];
  }
  centre[kNumJoints] = 0.5 * (flange + tcp);
  mass[kNumJoints] = compliance_->tool_mass;
  constexpr double kGravity = 9.80665;  // m/s^2, along the base's -z
  Joints deflected = q;
  for (int i = 0; i < kNumJoints; ++i) {
    const double k = compliance_->stiffness[i];
    if (k <= 0.0) continue;
    Eigen::Vector3d moment = Eigen::Vector3d::Zero();
    for (int l = i; l <= kNumJoints; ++l) {
      moment += (centre[l] - s.origin[i]).cross(Eigen::Vector3d(0, 0, -kGravity * mass[l]));
    }
    deflected[i] += s.axis[i].dot(moment) / k;
  }
  return deflected;
}

bool RobotModel::WithinLimits(const Joints& q, double tolerance) const {
  for (int i = 0; i < kNumJoints; ++i) {
    if (!(q[i] >= lower_[i] - tolerance && q[i] <= upper_[i] + tolerance)) return false;
  }
  return true;
}

std::string RobotModel::LimitViolation(const Joints& q, double tolerance) const {
  for (int i = 0; i < kNumJoints; ++i) {
    if (!std::isfinite(q[i])) return joint_names_[i] + " is not finite";
    if (q[i] < lower_[i] - tolerance) {
      return joint_names_[i] + " = " + NumberText(q[i]) + " rad is " +
             NumberText(lower_[i] - q[i]) + " rad below its lower limit " + NumberText(lower_[i]);
    }
    if (q[i] > upper_[i] + tolerance) {
      return joint_names_[i] + " = " + NumberText(q[i]) + " rad is " +
             NumberText(q[i] - upper_[i]) + " rad above its upper limit " + NumberText(upper_[i]);
    }
  }
  return "";
}

Capsule RobotModel::CapsuleAt(int i, const Frames& base_from_link) const {
  const LinkCapsule& c = capsules_[i];
  const Eigen::Isometry3d& t = base_from_link[c.link];
  return Capsule{t * c.a, t * c.b, c.radius};
}

std::vector<Capsule> RobotModel::CapsulesAt(const Joints& q) const {
  Frames frames;
  ForwardKinematics(q, &frames);
  std::vector<Capsule> out;
  out.reserve(capsules_.size());
  for (int i = 0; i < static_cast<int>(capsules_.size()); ++i) out.push_back(CapsuleAt(i, frames));
  return out;
}

std::vector<Capsule> RobotModel::CapsulesAt(
    const std::vector<Eigen::Isometry3d>& base_from_link) const {
  assert(static_cast<int>(base_from_link.size()) == kNumFrames);
  std::vector<Capsule> out;
  out.reserve(capsules_.size());
  for (const LinkCapsule& c : capsules_) {
    const Eigen::Isometry3d& t = base_from_link[c.link];
    out.push_back(Capsule{t * c.a, t * c.b, c.radius});
  }
  return out;
}

bool RobotModel::AdjacentLinks(int a, int b) const {
  assert(a >= 0 && a < kNumFrames && b >= 0 && b < kNumFrames);
  return adjacent_links_[a][b];
}

bool RobotModel::AdjacentCapsules(int i, int j) const {
  return AdjacentLinks(capsules_[i].link, capsules_[j].link);
}

double RobotModel::DistanceToShoulderCircle(const Eigen::Vector3d& point) const {
  const Eigen::Vector3d d = point - reach_.shoulder_centre;
  const double h = d.dot(reach_.shoulder_axis);
  const double rho = (d - h * reach_.shoulder_axis).norm();
  return std::hypot(rho - reach_.shoulder_radius, h);
}

}  // namespace bodyspace::hw
