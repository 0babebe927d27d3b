#pragma once

#include <Eigen/Core>
#include <cmath>
#include <optional>
#include <string>

#include "hw/cell.h"
#include "hw/geometry.h"

namespace bodyspace::hw {

struct TopDownIkOptions {
  double position_tolerance = 1e-4;          // m, TCP from the target
  double axis_tolerance = 0.5 * M_PI / 180;  // rad, gripper axis from straight down
  int max_iterations = 100;                  // Levenberg-Marquardt iterations per start
  int restarts = 8;                          // starts spread over the range after the first
  double table_clearance = 0.0;              // m; links must clear the table by this much
  bool check_table = true;                   // reject solutions with a link in the table
  // true: the arm's working range from the cell (its one posture); false: the URDF limits.
  bool use_working_range = true;
  // Length (m) that weighs one radian of axis error against metres of position error.
  double axis_weight = 0.3;
  unsigned seed = 1;  // picks which deterministic starts are used
  bool IsValid(std::string* error) const;
};

enum class TopDownIkStatus {
  kSolved,          // TCP and axis within tolerance, inside the range, clear of the table
  kOutOfReach,      // quick reject: farther than the arm can reach with the tool vertical
  kNotConverged,    // no start converged inside the range
  kOnlyInTable,     // converged, but every solution found puts a link into the table
  kInvalidOptions,  // see IsValid
};
const char* TopDownIkStatusName(TopDownIkStatus status);

struct TopDownIkResult {
  bool success = false;
  TopDownIkStatus status = TopDownIkStatus::kNotConverged;
  Joints q = Joints::Zero();    // the solution (or the best attempt when not solved)
  double position_error = 0.0;  // m
  double axis_error = 0.0;      // rad
  int iterations = 0;           // over all starts
  int starts = 0;               // starts tried
};

// Numeric inverse kinematics for a top-down grasp: the TCP at `tcp_in_world` with the gripper
// axis pointing straight down, yaw (j6) free, within the arm's working joint ranges. This is the
// reachability test of the cell.
//
// Five constraints (TCP position, tool axis) on six joints: bounded Levenberg-Marquardt on the
// residual [p(q) - target; w (z(q) - down)] with Marquardt scaling, an active set at the range
// bounds and j6 held (it moves neither TCP nor axis when the TCP is on its axis). Starts: the
// caller's `start`, then one aimed at the target (j1 towards it, other joints mid-range), then
// `restarts` points of a Halton sequence over the range (deterministic; `seed` picks the
// offset). A solution with a link in the table (TableClearance < table_clearance) is rejected
// (after trying other j6 angles: near the table edge the yaw matters) and the next start tried.
// Targets the arm cannot reach with a vertical tool (wrist point beyond the sum of the link lengths
// from the shoulder) are rejected without iterating. Thread-safe; allocates nothing.
TopDownIkResult SolveTopDownIk(const Arm& arm, const Eigen::Vector3d& tcp_in_world,
                               const TopDownIkOptions& options = {},
                               const std::optional<Joints>& start = std::nullopt);

// The table under the tray: the tray footprint from its surface (z = 0) down to
// kTableBottom is solid; the arms' bases stand beside it.
inline constexpr double kTableBottom = -5.0;  // m, far below any base: effectively the floor
Box TableBox(const io::TrayDescription& tray);
// Smallest surface distance of any of the arm's capsules to the table (negative: inside).
double TableClearance(const Arm& arm, const Joints& q);
double TableClearance(const RobotModel& model, const Eigen::Isometry3d& world_from_base,
                      const Box& table, const Joints& q);

}  // namespace bodyspace::hw
