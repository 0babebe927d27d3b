#pragma once

#include <string>
#include <vector>

#include "hw/robot_model.h"

namespace bodyspace::hw {

// What a driver call came to. Anything but kOk ends a run: the caller stops and keeps what it
// recorded so far.
enum class DriverStatus {
  kOk,
  kNotConnected,
  kConnectionLost,   // the controller closed or reset a connection
  kPointRefused,     // the controller answered a trajectory point with FAILURE
  kTimeout,          // the controller did not answer within the configured time
  kProtocolError,    // malformed or unexpected messages
  kControllerFault,  // the controller reports an error or an emergency stop
  kUnsupported,      // the driver cannot do this (e.g. no gripper channel)
};
const char* ToString(DriverStatus status);

struct DriverResult {
  DriverStatus status = DriverStatus::kOk;
  std::string message;  // what happened, for the user; empty when kOk
  bool ok() const { return status == DriverStatus::kOk; }
  static DriverResult Ok() { return {}; }
};

// The arm's state as its controller reports it.
struct JointState {
  double time = 0.0;          // s, the controller's clock when it reports one, else the host's
  double host_time = 0.0;     // s since the UNIX epoch when the host received it (tracker joins)
  Joints q = Joints::Zero();  // rad
  Joints velocity = Joints::Zero();  // rad/s; zero when not reported
  bool has_velocity = false;
};

// One point of a joint trajectory: reach `q` in `duration` s after the previous point, at no
// more than `velocity` of the joints' maximum speed.
struct TrajectoryPoint {
  Joints q = Joints::Zero();  // rad
  double velocity = 0.1;      // fraction (0, 1]
  double duration = 0.0;      // s
};

// A robot arm behind its controller: the smallest interface babbling and program execution
// need. One instance drives one arm; it is not thread-safe. Implementations: SimulatedArmDriver
// (the arm's true kinematics integrating the commanded points) and SimpleMessageDriver (a
// Stäubli controller running the ROS-Industrial VAL3 driver).
class ArmDriver {
 public:
  virtual ~ArmDriver() = default;

  virtual DriverResult Connect() = 0;
  // The next joint state in the controller's order (blocks until one arrives or times out).
  virtual DriverResult ReadJointState(JointState* state) = 0;
  // Queues `points` for execution; returns once the controller accepted every one of them
  // (motion goes on afterwards: follow it with ReadJointState).
  virtual DriverResult StreamTrajectory(const std::vector<TrajectoryPoint>& points) = 0;
  // Stops motion and drops the queued points. Safe to call after a failure.
  virtual DriverResult Stop() = 0;
  virtual DriverResult SetGripper(bool closed) = 0;
  // "simulated tx90l", "simple_message 192.168.0.254:11000/11002".
  virtual std::string Describe() const = 0;
};

}  // namespace bodyspace::hw
