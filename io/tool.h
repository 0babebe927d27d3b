#pragma once

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "io/json_fields.h"

namespace bodyspace::io {

// One collision shape of a tool, placed in the frame it is mounted on (m, rad). The same three
// primitives a URDF collision may hold; the kinematics turn each into a capsule that contains it.
struct ToolShape {
  enum class Kind { kBox, kCylinder, kSphere };
  std::string name;  // "gripper_palm": what a simulator report names on a collision
  Kind kind = Kind::kBox;
  Eigen::Vector3d size = Eigen::Vector3d::Zero();  // box: full sides
  double radius = 0.0;                             // cylinder, sphere
  double length = 0.0;                             // cylinder, along its z
  Eigen::Vector3d xyz = Eigen::Vector3d::Zero();
  Eigen::Vector3d rpy = Eigen::Vector3d::Zero();  // URDF convention (fixed axes x, y, z)

  Eigen::Isometry3d Origin() const;
};

// What a tool mounted on an arm's flange is, declared in the cell file beside a description that
// ends at its flange (every maker's description and every ROS-Industrial support package do):
// the link it is fixed to, where its TCP is, and its collision shapes.
struct ToolDescription {
  std::string mount = "tool0";  // a link fixed after the sixth joint (REP 199: tool0)
  // The TCP frame in the mount's: its z is the approach axis, and the TCP must lie on it through
  // the mount's origin (the flange point), as PMP reaching and the body model assume.
  Eigen::Vector3d tcp_xyz = Eigen::Vector3d::Zero();
  Eigen::Vector3d tcp_rpy = Eigen::Vector3d::Zero();
  std::vector<ToolShape> collision;

  Eigen::Isometry3d MountFromTcp() const;
};

// The gripper's jaws as the planner, the simulator and the place search need them. Defaults are
// the reference cell's Schunk PG70 with its custom V-grooved fingers; every cell file may state
// its own.
struct GripperDescription {
  std::string name = "schunk_pg70";
  // Seen from above, each finger is a disc of this radius whose centre lies finger_offset from
  // the approach axis, on either side along the jaw direction (m).
  double finger_radius = 0.012;
  double finger_offset = 0.025;
  double opening = 0.069;          // m, the widest the jaws open (the place search's gripper width)
  double palm_half_width = 0.041;  // m, half the palm across the jaws: the gap a place keeps
  // m, how far from the TCP a part's grasp point may be and still be taken (the fingers'
  // capture range); V-grooved fingers then centre it on the approach axis.
  double capture_range = 0.002;
  bool centring = true;
  double close_time = 0.2;  // s, the shortest grasp or release the jaws allow

  bool IsValid(std::string* error) const;
};

// Parsers for the cell file's "tool" and "gripper" objects of an arm. Errors name the file and
// the field; the tool's TCP must lie on its approach axis.
ToolDescription ToolDescriptionFromJson(const JsonFields& f);
nlohmann::json ToolDescriptionToJson(const ToolDescription& tool);
GripperDescription GripperDescriptionFromJson(const JsonFields& f);
nlohmann::json GripperDescriptionToJson(const GripperDescription& gripper);

}  // namespace bodyspace::io
