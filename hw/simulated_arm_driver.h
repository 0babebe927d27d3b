#pragma once

#include <deque>
#include <optional>
#include <string>

#include "hw/arm_driver.h"
#include "hw/cell.h"

namespace bodyspace::hw {

// The motion a controller makes of queued trajectory points: each segment is a joint-space
// straight line from where the previous one ended, taking the point's duration, or longer
// when that would exceed `velocity` times a joint's speed limit (controllers slow down rather
// than refuse). Shared by the simulated arm and the tests' fake controller, so both move alike.
class CommandedMotion {
 public:
  CommandedMotion(const Joints& start, const Joints& max_velocity);

  void Push(const TrajectoryPoint& point);
  void Clear();  // stop where the arm is
  // Advances by `dt` s; returns the position.
  const Joints& Advance(double dt);
  const Joints& q() const { return q_; }
  const Joints& velocity() const { return velocity_; }
  bool idle() const { return queue_.empty(); }

 private:
  struct Segment {
    Joints from, to;
    double duration = 0.0;
    double elapsed = 0.0;
  };
  void StartNext();

  Joints q_, velocity_ = Joints::Zero(), max_velocity_;
  std::deque<TrajectoryPoint> queue_;
  std::optional<Segment> segment_;
};

struct SimulatedArmDriverOptions {
  double state_period = 0.004;  // s of simulated time between joint states (CS8: 4 ms)
  std::optional<Joints> start;  // rad; default: the arm's home
  bool IsValid(std::string* error) const;
};

// The simulated arm behind the driver interface: the arm's true kinematics (hw::Arm) follow the
// commanded points in simulated time, which advances by state_period per ReadJointState, so a
// run is deterministic and as fast as the host. Points outside the URDF joint limits are
// refused, as a controller would.
class SimulatedArmDriver : public ArmDriver {
 public:
  SimulatedArmDriver(const Arm& arm, const SimulatedArmDriverOptions& options = {});

  DriverResult Connect() override;
  DriverResult ReadJointState(JointState* state) override;
  DriverResult StreamTrajectory(const std::vector<TrajectoryPoint>& points) override;
  DriverResult Stop() override;
  DriverResult SetGripper(bool closed) override;
  std::string Describe() const override;

  int points_received() const { return points_received_; }
  bool gripper_closed() const { return gripper_closed_; }

 private:
  const Arm& arm_;  // not owned; outlives the driver
  SimulatedArmDriverOptions options_;
  CommandedMotion motion_;
  bool connected_ = false;
  double time_ = 0.0;
  int points_received_ = 0;
  bool gripper_closed_ = false;
};

}  // namespace bodyspace::hw
