#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>

#include "hw/cell.h"
#include "io/babble_log.h"

namespace bodyspace::datasets {

// Where a babbling sample counts: the TCP inside a box over the tray with the gripper axis
// within a cone around straight down.
struct BabbleVolume {
  std::optional<Eigen::Vector2d> min_xy;  // m; default: the tray's footprint
  std::optional<Eigen::Vector2d> max_xy;  // m
  double min_z = 0.0;                     // m above the tray surface
  double max_z = 0.35;                    // m
  double cone = 30.0 * M_PI / 180.0;      // rad, gripper axis from straight down
};

// An external tracker (laser tracker or camera) measuring the TCP and flange targets in the
// world frame, as a real cell records babbling: the controller's own TCP is its nominal
// kinematics and would teach a body model nothing about the arm as built.
struct TrackerOptions {
  double noise = 5e-5;  // m, sigma of Gaussian noise per axis on every measured point
  // The tracker's registration to the world frame is known only up to a small rigid error,
  // drawn once per run from the seed: sigma of its translation (m) and rotation (rad, per axis).
  double frame_shift = 5e-5;
  double frame_turn = 2e-5;
  double lost_share = 0.01;  // share of samples lost (line of sight, a target out of range)
  // Encoder resolution (rad per count) of the recorded joints; 0 records them exactly.
  double encoder_resolution = 0.0;

  bool IsValid(std::string* error) const;
};

// Random motor babbling as a real arm does it: continuous point-to-point joint moves between
// random goal configurations, sampled at a fixed rate. Goals are drawn uniformly in the arm's
// working joint ranges and kept when their TCP lies in the babbling volume within the cone, so
// the arm keeps returning to the tray while the path between goals explores the joint space
// around it. Every commanded configuration, goals and the interpolated path at <= 1 deg per
// step, keeps all links clear of the table under the tray. Those decisions use the arm as
// described (what the controller knows); the motion is the arm as built (hw::Cell::true_arms),
// measured by the tracker.
struct BabbleOptions {
  std::string arm;                     // name in the cell
  int samples = 10000;                 // kept samples to record
  unsigned seed = 1;                   // random seed; equal seeds give equal logs
  double sample_rate = 10.0;           // Hz, the controller's logging rate
  double speed_override = 0.3;         // fraction of the URDF velocity limits
  double acceleration_override = 0.3;  // fraction of the nominal acceleration limits
  BabbleVolume volume;
  TrackerOptions tracker;
  double table_clearance = 0.005;  // m, every link capsule above the table by at least this
  // Share of goals that must lie in the volume; the rest are free goals in the working range
  // (still clear of the table), which spread the wrist configurations.
  double goal_in_volume_share = 1.0;
  int max_goal_draws = 100000;  // per goal, before giving up (volume unreachable)
  bool show_progress = true;

  bool IsValid(std::string* error) const;
};

// kUnsafeStart, kDriverFailed and kGoalNotReached come from babbling through a driver
// (driver_babbler.h); the log recorded up to then is kept.
enum class BabbleStatus {
  kSuccess,
  kInvalidOptions,
  kVolumeUnreachable,
  kUnsafeStart,     // the arm stands where babbling must not start (limits, table, keep-out)
  kDriverFailed,    // connection lost, point refused, controller timeout or fault
  kGoalNotReached,  // the arm did not arrive at an accepted goal in time
};
const char* ToString(BabbleStatus status);

struct BabbleSummary {
  BabbleStatus status = BabbleStatus::kInvalidOptions;
  std::string message;
  std::string arm;
  int samples = 0;       // kept
  int samples_seen = 0;  // sampled along the moves
  int moves = 0;
  int goals_rejected = 0;       // drawn but outside the volume or in the table
  int samples_lost = 0;         // in the volume but lost by the tracker
  int paths_rejected = 0;       // goals whose path to them would touch the table
  double simulated_time = 0.0;  // s of arm motion
  double wall_time = 0.0;       // s
  // Babbling through a driver only.
  std::string driver;           // ArmDriver::Describe(); empty for the built-in simulation
  std::string driver_status;    // hw::ToString(DriverStatus) of the failure, if any
  int points_sent = 0;          // trajectory points the controller accepted
  double speed_override = 0.0;  // used, after the cap
  Eigen::Vector3d tcp_min = Eigen::Vector3d::Zero();
  Eigen::Vector3d tcp_max = Eigen::Vector3d::Zero();

  bool IsSuccess() const { return status == BabbleStatus::kSuccess; }
  std::string BriefReport() const;
  std::string FullReport() const;
};

// Runs the babbling of one arm of `cell`; fills `log` with the kept samples in time order.
BabbleSummary RunBabble(const hw::Cell& cell, const BabbleOptions& options, io::BabbleLog* log);

// Whether a sample would be kept (TCP in the volume, within the cone).
bool InBabbleVolume(const hw::Cell& cell, const BabbleVolume& volume, const Eigen::Vector3d& tcp,
                    const Eigen::Vector3d& tool_axis);

}  // namespace bodyspace::datasets
