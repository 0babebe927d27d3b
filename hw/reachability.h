#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>

#include "hw/cell.h"

namespace bodyspace::hw {

struct TopDownIkOptions {
  double position_tolerance = 1e-4;        // m
  double axis_tolerance = 0.5 * M_PI / 180;  // rad, gripper axis from straight down
  int max_iterations = 200;                // per start
  int restarts = 8;                        // starts spread over the working range
  double table_clearance = 0.0;            // m; links must clear the table by this much
  bool check_table = true;                 // reject solutions with a link in the table
  unsigned seed = 1;
  bool IsValid(std::string* error) const;
};

struct TopDownIkResult {
  bool success = false;
  Joints q = Joints::Zero();
  double position_error = 0.0;  // m
  double axis_error = 0.0;      // rad
  int iterations = 0;
};

// Numeric inverse kinematics for a top-down grasp: the TCP at `tcp_in_world` with the gripper
// axis pointing straight down, yaw free, within the arm's working joint ranges (damped least
// squares on position + axis, several starts). This is the reachability test of the cell.
TopDownIkResult SolveTopDownIk(const Arm& arm, const Eigen::Vector3d& tcp_in_world,
                               const TopDownIkOptions& options = {},
                               const std::optional<Joints>& start = std::nullopt);

// The table under the tray: the tray footprint from its surface downward is solid.
Box TableBox(const io::TrayDescription& tray);
// Smallest surface distance of any of the arm's capsules to the table (negative: inside).
double TableClearance(const Arm& arm, const Joints& q);

}  // namespace bodyspace::hw
