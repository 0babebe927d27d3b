#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "io/arm_deviation.h"
#include "io/tool.h"

namespace bodyspace::hw {

using Joints = Eigen::Matrix<double, 6, 1>;
using Jacobian6 = Eigen::Matrix<double, 6, 6>;  // rows: linear (3), angular (3)

// A capsule fixed to a link: the segment a-b in the link's frame, with a radius (m).
struct LinkCapsule {
  int link = 0;  // index into RobotModel::link_names(); -1 for a world-fixed capsule
  Eigen::Vector3d a = Eigen::Vector3d::Zero();
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  double radius = 0.0;
  std::string name;  // the URDF collision's name, e.g. "forearm", "gripper_palm"
};

// How a collision mesh of the description became its capsule: what `bodyspace cell` reports and
// draws, so that an integrator sees how much a fitted link over-approximates the real one.
struct MeshCapsuleFit {
  std::string link;  // URDF link name
  std::string name;  // the capsule's name (LinkCapsule::name)
  std::string mesh;  // resolved mesh file
  int capsule = 0;   // index into RobotModel::capsules()
  int vertices = 0;
  Eigen::Vector3d scale = Eigen::Vector3d::Ones();
  Eigen::Isometry3d frame_from_mesh = Eigen::Isometry3d::Identity();  // the capsule's frame
  double radius = 0.0;                                                // m
  double length = 0.0;                                                // m, of the segment
  double capsule_volume = 0.0;                                        // m^3
  double mesh_volume = 0.0;  // m^3, enclosed by the mesh (0 for an open mesh)
};

// What loading a description needs beyond its URDF text.
struct RobotLoadOptions {
  // package:// resolution (package name -> directory); then ROS_PACKAGE_PATH.
  std::map<std::string, std::string> packages;
  // The tool when the cell file declares it (the description then ends at tool.mount and has
  // no `tcp` link); absent: the URDF's own chain to its `tcp` link.
  std::optional<io::ToolDescription> tool;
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
//
// The URDF must hold one chain from its root link through exactly six revolute joints to the
// tool: either a link called `tcp` with a link called `tool0` (preferred) or `flange` between
// the sixth joint and it (the reference arms, which carry their gripper), or, for a description
// as its maker ships it, the mount link a cell-declared tool (RobotLoadOptions::tool) sits on.
// All other joints on the chain are fixed and are folded into the origins. The frame called
// "flange" here is that link's (tool0 in ROS-Industrial, REP 199): its origin is the flange
// point. Collision meshes (STL, COLLADA) are fitted to capsules (hw/capsule_fit.h).
//
// Forward kinematics multiplies precomputed fixed origins by the joint rotations (specialised
// for principal axes); the fast paths (ForwardKinematics into a Frames array, EndPointsAt,
// EvaluateScrews) do not allocate. The object is immutable after loading and safe to share
// between threads.
class RobotModel {
 public:
  static constexpr int kNumJoints = 6;
  // Frames of link_names(): base_link, link_1..link_6, flange, tcp.
  static constexpr int kNumFrames = 9;
  static constexpr int kBaseFrame = 0;
  static constexpr int kWristFrame = 5;  // link_5: its origin is joint 5's (the wrist point)
  static constexpr int kFlangeFrame = 7;
  static constexpr int kTcpFrame = 8;
  using Frames = std::array<Eigen::Isometry3d, kNumFrames>;

  // Acceleration limits are not in URDF: each joint may reach its velocity limit in this time
  // (s), a nominal value for Stäubli arms at full dynamics; plan with an override below 1.
  static constexpr double kNominalTimeToMaxVelocity = 0.25;

  // Parses `urdf_path`; throws Error naming the file on anything unexpected (unreadable file,
  // XML or URDF syntax, a chain without six revolute joints, missing tcp/tool0 frames,
  // missing or disordered limits, unsupported collision geometry).
  static RobotModel FromUrdfFile(const std::string& urdf_path,
                                 const RobotLoadOptions& options = {});
  // `source` names the text in error messages and is the directory relative mesh paths start
  // from (usually the file it came from).
  static RobotModel FromUrdfString(const std::string& xml, const std::string& source,
                                   const RobotLoadOptions& options = {});

  // The arm as built: this description with `deviation`'s joint origin errors and zero offsets
  // folded into the joint origins, the tool's mounting error into flange_from_tcp and the
  // gripper's capsules (those riding on the flange frame), and its joint compliance applied at
  // every configuration. The base error belongs to the arm's placement (hw::Arm), not here.
  // Limits, names and capsule radii stay the description's.
  RobotModel WithDeviation(const io::ArmDeviation& deviation) const;
  // True when joints deflect under gravity (a compliant true arm); then every kinematic query
  // at an encoder reading q uses DeflectedJoints(q).
  bool compliant() const { return compliance_.has_value(); }
  // The angles the links take at encoder reading q: q plus each joint's gravity torque over
  // its stiffness, from one rigid pass (the deflection is a few 1e-4 rad, so a second pass
  // would change it by about 1e-7 of itself). q itself for a rigid arm.
  Joints DeflectedJoints(const Joints& q) const;

  const std::string& name() const { return name_; }
  const std::string& source() const { return source_; }
  const std::vector<std::string>& joint_names() const { return joint_names_; }
  // Links whose frames ForwardKinematics returns: base_link, link_1..link_6, flange, tcp.
  const std::vector<std::string>& link_names() const { return link_names_; }
  const Joints& lower() const { return lower_; }            // rad
  const Joints& upper() const { return upper_; }            // rad
  const Joints& max_velocity() const { return velocity_; }  // rad/s
  // Acceleration limits are not in URDF; velocity / kNominalTimeToMaxVelocity (rad/s^2).
  const Joints& max_acceleration() const { return acceleration_; }
  // m from the flange point to the TCP along the approach axis (the TCP frame's z).
  double tcp_offset() const { return tcp_offset_; }
  // How each collision mesh became a capsule, in capsule order.
  const std::vector<MeshCapsuleFit>& mesh_fits() const { return mesh_fits_; }

  // base_from_link for every link of link_names(), in that order.
  std::vector<Eigen::Isometry3d> ForwardKinematics(const Joints& q) const;
  // The same without allocating (the hot path of babbling and the simulator).
  void ForwardKinematics(const Joints& q, Frames* base_from_link) const;
  Eigen::Isometry3d BaseFromTcp(const Joints& q) const;
  Eigen::Isometry3d BaseFromFlange(const Joints& q) const;

  // The distal points that babbling, the simulator and the planner's collision anticipation
  // need, computed in one pass without the link frames (base frame).
  struct EndPoints {
    Eigen::Vector3d tcp = Eigen::Vector3d::Zero();
    Eigen::Vector3d flange = Eigen::Vector3d::Zero();  // the flange point = joint 6's origin
    // The gripper's approach axis: the TCP frame's z (the flange's z unless the tool is
    // mounted tilted).
    Eigen::Vector3d tool_axis = Eigen::Vector3d::UnitZ();
    Eigen::Vector3d wrist = Eigen::Vector3d::Zero();  // joint 5's origin
  };
  EndPoints EndPointsAt(const Joints& q) const;

  // Origin of the joint-5 (wrist) frame, base frame. The joint-6 frame's origin is the flange
  // point, BaseFromFlange(q).translation() (the flange frames only rotate link_6).
  Eigen::Vector3d WristPoint(const Joints& q) const;

  // Every joint's axis and a point on it, plus the TCP pose (base frame): what Jacobians of
  // the TCP position and of the tool axis are built from. No allocation.
  struct Screws {
    std::array<Eigen::Vector3d, kNumJoints> origin;  // joint i's frame origin (on its axis)
    std::array<Eigen::Vector3d, kNumJoints> axis;    // unit
    Eigen::Isometry3d base_from_tcp = Eigen::Isometry3d::Identity();
  };
  void EvaluateScrews(const Joints& q, Screws* screws) const;

  // Geometric Jacobian of the TCP (linear velocity of the TCP origin; angular velocity) in the
  // base frame. On a compliant arm it is the rigid Jacobian at the deflected configuration (the
  // deflection's own derivative, about 1e-3 of it, is left out).
  Jacobian6 TcpJacobian(const Joints& q) const;

  bool WithinLimits(const Joints& q, double tolerance = 1e-9) const;
  // Name and amount of the first violated limit, empty when none.
  std::string LimitViolation(const Joints& q, double tolerance = 1e-9) const;

  // Collision capsules of the links and the gripper, from the URDF collision geometry: a
  // cylinder becomes the capsule around its axis segment (full length, same radius), a box a
  // capsule along its longest side (full length) with radius half the diagonal of the other two
  // sides, a sphere a capsule of zero length. Each capsule contains its shape.
  const std::vector<LinkCapsule>& capsules() const { return capsules_; }
  // The capsules placed in the base frame at configuration q.
  std::vector<Capsule> CapsulesAt(const Joints& q) const;
  std::vector<Capsule> CapsulesAt(const std::vector<Eigen::Isometry3d>& base_from_link) const;
  // Capsule i placed with the given frames (no allocation).
  Capsule CapsuleAt(int i, const Frames& base_from_link) const;

  // Links a and b (indices into link_names()) are adjacent when a joint connects them or when
  // every link between them has zero length (its two joint origins coincide, as link_3 between
  // the elbow joints j3 and j4, or link_6 between j6 and the flange): their capsules overlap by
  // design and touch through the joint, so self-collision tests skip such pairs. A link is
  // adjacent to itself. For the reference arms the adjacent pairs are (k, k+1), (link_2,
  // link_4) and (link_5, flange) [the gripper rides on the flange frame], plus (base_link,
  // link_2) on the RX130B, whose j2 sits at j1's origin.
  bool AdjacentLinks(int a, int b) const;
  // Capsules i and j (indices into capsules()) belong to adjacent links.
  bool AdjacentCapsules(int i, int j) const;

  // Geometry for quick reachability rejects, derived from the chain at load time.
  struct ReachGeometry {
    // Joint 2's origin circles joint 1's axis (base frame): centre, axis, radius.
    Eigen::Vector3d shoulder_centre = Eigen::Vector3d::Zero();
    Eigen::Vector3d shoulder_axis = Eigen::Vector3d::UnitZ();
    double shoulder_radius = 0.0;
    // Upper bounds over all configurations (triangle inequality on the origins), m.
    double max_shoulder_to_wrist = 0.0;  // joint 2's origin to joint 5's
    double max_shoulder_to_tcp = 0.0;    // joint 2's origin to the TCP
    // True when the TCP always lies on the tool axis through the wrist point, at
    // `wrist_to_tcp` along it (a spherical wrist with the TCP on j6's axis, as both Stäublis).
    bool tcp_on_wrist_axis = false;
    double wrist_to_tcp = 0.0;  // m
  };
  const ReachGeometry& reach_geometry() const { return reach_; }
  // A lower bound on the distance from `point` (base frame) to joint 2's origin circle.
  double DistanceToShoulderCircle(const Eigen::Vector3d& point) const;

 private:
  // How a joint rotation is applied: about +-x, +-y, +-z (fast) or a general unit axis.
  enum class AxisKind { kX, kY, kZ, kGeneral };
  struct JointSpec {
    Eigen::Matrix3d origin_rotation = Eigen::Matrix3d::Identity();  // parent_from_joint
    Eigen::Vector3d origin_translation = Eigen::Vector3d::Zero();
    bool origin_rotates = false;  // false: origin_rotation is the identity (skipped)
    Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();  // unit, in the joint frame
    AxisKind kind = AxisKind::kGeneral;
    double sign = 1.0;  // for the principal kinds: the axis is sign * e_k
  };
  // Applies joint i at angle qi: (R, p) = (R, p) * origin_i * Rot(axis_i, qi).
  void ApplyJoint(int i, double qi, Eigen::Matrix3d* rotation, Eigen::Vector3d* position) const;
  void ComputeDerivedData();
  void EvaluateRigidScrews(const Joints& q, Screws* screws) const;
  const Joints& Effective(const Joints& q, Joints* storage) const {
    if (!compliance_) return q;
    *storage = DeflectedJoints(q);
    return *storage;
  }

  std::string name_;
  std::string source_;
  std::vector<std::string> joint_names_;
  std::vector<std::string> link_names_;
  std::array<JointSpec, kNumJoints> joints_;  // the six revolute joints
  Eigen::Isometry3d link6_from_flange_ = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d flange_from_tcp_ = Eigen::Isometry3d::Identity();
  Joints lower_ = Joints::Zero(), upper_ = Joints::Zero(), velocity_ = Joints::Zero(),
         acceleration_ = Joints::Zero();
  double tcp_offset_ = 0.0;
  std::optional<io::JointCompliance> compliance_;
  std::vector<LinkCapsule> capsules_;
  std::vector<MeshCapsuleFit> mesh_fits_;
  std::array<std::array<bool, kNumFrames>, kNumFrames> adjacent_links_{};
  ReachGeometry reach_;
};

}  // namespace bodyspace::hw
