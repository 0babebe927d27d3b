#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>
#include <vector>

namespace bodyspace::hw {

using Joints = Eigen::Matrix<double, 6, 1>;
using Jacobian6 = Eigen::Matrix<double, 6, 6>;  // rows: linear (3), angular (3)

// A capsule fixed to a link: the segment a-b in the link's frame, with a radius (m).
struct LinkCapsule {
  int link = 0;  // index into RobotModel::link_names(); -1 for a world-fixed capsule
  Eigen::Vector3d a = Eigen::Vector3d::Zero();
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  double radius = 0.0;
  std::string name;  // e.g. "link_3", "gripper_palm", "gripper_fingers"
};

// A capsule placed in some frame (world or base).
struct Capsule {
  Eigen::Vector3d a = Eigen::Vector3d::Zero();
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  double radius = 0.0;
};

// The true kinematics of one 6-axis serial arm, loaded from its URDF through urdfdom. All
// frames are relative to the robot's base_link. This is the ground truth the simulator and
// reachability judge with; the learnt models never come here.
class RobotModel {
 public:
  // Parses `urdf_path`; the chain runs from base_link through the six revolute joints to the
  // flange and the `tcp` frame. Throws Error naming the file on anything unexpected.
  static RobotModel FromUrdfFile(const std::string& urdf_path);
  static RobotModel FromUrdfString(const std::string& xml, const std::string& source);

  const std::string& name() const { return name_; }
  const std::vector<std::string>& joint_names() const { return joint_names_; }
  // Links whose frames ForwardKinematics returns: base_link, link_1..link_6, flange, tcp.
  const std::vector<std::string>& link_names() const { return link_names_; }
  const Joints& lower() const { return lower_; }            // rad
  const Joints& upper() const { return upper_; }            // rad
  const Joints& max_velocity() const { return velocity_; }  // rad/s
  // Acceleration limits are not in URDF; a nominal value per joint (rad/s^2).
  const Joints& max_acceleration() const { return acceleration_; }
  double tcp_offset() const { return tcp_offset_; }  // m beyond the flange along its z axis

  // base_from_link for every link of link_names(), in that order.
  std::vector<Eigen::Isometry3d> ForwardKinematics(const Joints& q) const;
  Eigen::Isometry3d BaseFromTcp(const Joints& q) const;
  Eigen::Isometry3d BaseFromFlange(const Joints& q) const;
  // Origins of the joint-5 (wrist) and joint-6 frames, base frame: the distal points the
  // planner's collision anticipation uses.
  Eigen::Vector3d WristPoint(const Joints& q) const;
  // Geometric Jacobian of the TCP (linear velocity of the TCP origin; angular velocity) in the
  // base frame.
  Jacobian6 TcpJacobian(const Joints& q) const;

  bool WithinLimits(const Joints& q, double tolerance = 1e-9) const;
  // Name and amount of the first violated limit, empty when none.
  std::string LimitViolation(const Joints& q) const;

  // Collision capsules of the links and the gripper, from the URDF collision geometry.
  const std::vector<LinkCapsule>& capsules() const { return capsules_; }
  // The capsules placed in the base frame at configuration q.
  std::vector<Capsule> CapsulesAt(const Joints& q) const;
  std::vector<Capsule> CapsulesAt(const std::vector<Eigen::Isometry3d>& base_from_link) const;

 private:
  struct JointSpec {
    Eigen::Isometry3d parent_from_joint;  // fixed origin transform
    Eigen::Vector3d axis;                 // in the joint frame
  };
  std::string name_;
  std::vector<std::string> joint_names_;
  std::vector<std::string> link_names_;
  std::vector<JointSpec> joints_;  // the six revolute joints
  Eigen::Isometry3d link6_from_flange_ = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d flange_from_tcp_ = Eigen::Isometry3d::Identity();
  Joints lower_, upper_, velocity_, acceleration_;
  double tcp_offset_ = 0.0;
  std::vector<LinkCapsule> capsules_;
};

}  // namespace bodyspace::hw
