#pragma once

#include <string>

#include "hw/cell.h"

namespace bodyspace::hw {

// One URDF of the whole cell for ROS: a `world` link and every arm's description
// (its URDF as the cell file names it) with each link, joint and material name prefixed
// "<arm>_" (io::CombinedJointName), fixed to the world at the arm's described base. Its
// movable joints are exactly the joint names of ros/combined.yaml, in the same order, so
// robot_state_publisher and a joint_trajectory_controller take both as they are. Throws Error
// naming the URDF file it cannot read.
std::string CombinedCellUrdf(const Cell& cell);

}  // namespace bodyspace::hw
