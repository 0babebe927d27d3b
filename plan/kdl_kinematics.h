#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>
#include <memory>
#include <optional>
#include <string>

#include "hw/cell.h"
#include "hw/robot_model.h"

namespace KDL {
class Chain;
}

namespace bodyspace::plan {

// Inverse kinematics of the engineered baseline: what an integrator builds from the
// robot's description without any learnt model. The Orocos KDL chain is built from the arm's
// URDF through urdfdom (the same file hw::RobotModel reads; kdl_parser would pull in ROS), from
// the URDF root to the `tcp` link, fixed joints included. Inverse kinematics is KDL's
// ChainIkSolverPos_LMA (Levenberg-Marquardt with adaptive damping) on the TCP position plus the
// tool axis pointing straight down: the task-space weight of the rotation about world z is 0,
// so the yaw (j6) is free, as for hw::SolveTopDownIk. LMA does not know joint limits: a
// solution outside the arm's working range or with a link in the table is rejected and the
// next start tried.
struct KdlIkOptions {
  double position_tolerance = 1e-5;            // m, TCP from the target
  double axis_tolerance = 0.2 * M_PI / 180.0;  // rad, gripper axis from straight down
  int max_iterations = 500;                    // LMA iterations per start
  int restarts = 8;              // deterministic starts spread over the range after the first two
  double axis_weight = 0.3;      // m per rad: the task-space weight of the tilt of the tool axis
  bool check_table = true;       // reject solutions with a link in the table under the tray
  double table_clearance = 0.0;  // m the links must keep from the table

  bool IsValid(std::string* error) const;
};

enum class KdlIkStatus {
  kSolved,        // within tolerance, inside the working range, clear of the table
  kNotConverged,  // no start converged
  kOutOfRange,    // converged only outside the working range
  kOnlyInTable,   // converged only with a link in the table
  kInvalidOptions,
};
const char* ToString(KdlIkStatus status);

struct KdlIkResult {
  KdlIkStatus status = KdlIkStatus::kNotConverged;
  hw::Joints q = hw::Joints::Zero();
  double position_error = 0.0;  // m (of the best attempt)
  double axis_error = 0.0;      // rad
  int iterations = 0;           // LMA iterations over all starts
  int starts = 0;
  bool ok() const { return status == KdlIkStatus::kSolved; }
};

// One arm as KDL sees it. Owns the chain and the solvers (not copyable: KDL's solvers keep a
// reference to the chain); not thread-safe (the solvers hold scratch state).
class KdlArm {
 public:
  // Builds the chain from the arm's URDF (arm.model.source()). Throws Error naming the file when
  // it cannot be parsed or its chain differs from hw's (six revolute joints to `tcp`).
  explicit KdlArm(const hw::Arm& arm, const KdlIkOptions& options = {});
  ~KdlArm();
  KdlArm(const KdlArm&) = delete;
  KdlArm& operator=(const KdlArm&) = delete;

  const hw::Arm& arm() const { return arm_; }
  const KdlIkOptions& options() const { return options_; }
  const KDL::Chain& chain() const;

  // KDL's forward kinematics (ChainFkSolverPos_recursive) of the TCP in the robot's base frame.
  Eigen::Isometry3d BaseFromTcp(const hw::Joints& q) const;
  Eigen::Vector3d TcpInWorld(const hw::Joints& q) const;

  // The TCP at `tcp_in_world` with the tool axis straight down, within the arm's working range.
  // Starts: `seed` (when given), one aimed at the target, then options().restarts spread over
  // the range (deterministic).
  KdlIkResult SolveTopDown(const Eigen::Vector3d& tcp_in_world,
                           const std::optional<hw::Joints>& seed = std::nullopt) const;

 private:
  struct Solvers;
  const hw::Arm& arm_;
  KdlIkOptions options_;
  std::unique_ptr<Solvers> solvers_;
};

}  // namespace bodyspace::plan
