#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "io/json_fields.h"

namespace bodyspace::io {

// A small rigid error: a translation (m) and a rotation given as URDF roll-pitch-yaw (rad,
// R = Rz(yaw) Ry(pitch) Rx(roll)), applied on the right of the nominal transform.
struct PoseError {
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();
  Eigen::Vector3d rpy = Eigen::Vector3d::Zero();

  Eigen::Isometry3d Transform() const;
  bool IsZero() const { return translation.isZero(0.0) && rpy.isZero(0.0); }
};

// Joint deflection under gravity, the one non-geometric error: each joint turns by
// torque / stiffness, the torque coming from point masses of the moving links (each at the
// middle of the segment between its joint origin and the next one) and of the tool (at the
// middle between the flange and the TCP). Gravity is -z of the arm's base. Stiffness 0 keeps a
// joint rigid; industrial arms deflect mostly at the shoulder and elbow (j2, j3).
struct JointCompliance {
  Eigen::Matrix<double, 6, 1> link_mass = Eigen::Matrix<double, 6, 1>::Zero();  // kg, link_1..6
  double tool_mass = 0.0;                                                       // kg
  Eigen::Matrix<double, 6, 1> stiffness = Eigen::Matrix<double, 6, 1>::Zero();  // N m / rad

  bool Active() const { return (stiffness.array() > 0.0).any(); }
};

// How an arm as built differs from its description (URDF + the cell's base pose): the
// parameters of a classical kinematic calibration plus joint compliance. The true arm is
//   world_from_base_true = world_from_base * base
//   joint i: origin_i * joint_origins[i] * Rot(axis_i, q_i + joint_zero_offsets[i] + deflection_i)
//   flange_from_tcp_true = tool * flange_from_tcp   (the gripper's mounting error at the flange)
// An encoder reads q; the arm is where the true kinematics put it.
struct ArmDeviation {
  std::string profile = "custom";  // how it was made: uncalibrated, calibrated, exact, identified
  std::optional<unsigned> seed;    // the draw's seed, when drawn
  Eigen::Matrix<double, 6, 1> joint_zero_offsets = Eigen::Matrix<double, 6, 1>::Zero();  // rad
  std::array<PoseError, 6> joint_origins{};
  PoseError base;
  // The tool's mounting error: an offset and a tilt (rpy with yaw 0: a spin about the tool axis
  // does not move a TCP on that axis).
  PoseError tool;
  std::optional<JointCompliance> compliance;

  bool IsExact() const;
};

// Largest deviations a cell file may state. Mastering, machining and mounting errors of a real
// arm are fractions of a millimetre and of a degree; anything beyond these bounds is a typo or
// degrees written where radians belong.
inline constexpr double kMaxJointZeroOffset = 0.0175;  // rad (1 deg)
inline constexpr double kMaxJointOriginShift = 0.005;  // m
inline constexpr double kMaxJointOriginTurn = 0.0175;  // rad (1 deg)
inline constexpr double kMaxBaseShift = 0.05;          // m
inline constexpr double kMaxBaseTurn = 0.0175;         // rad (1 deg)
inline constexpr double kMaxToolShift = 0.01;          // m
inline constexpr double kMaxToolTilt = 0.0873;         // rad (5 deg)

// The "deviations" object of an arm in a cell file. Errors name the source and the field, e.g.
// "cell.json: arms[0].deviations.joint_zero_offsets: j2 = 0.5 rad (28.6 deg) exceeds 1 deg;
// deviations are in radians".
ArmDeviation ArmDeviationFromJson(const JsonFields& f);
nlohmann::json ArmDeviationToJson(const ArmDeviation& d);

}  // namespace bodyspace::io
