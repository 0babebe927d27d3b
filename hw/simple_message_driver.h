#pragma once

#include <optional>
#include <string>

#include "hw/arm_driver.h"
#include "hw/simple_message.h"
#include "hw/tcp_stream.h"

namespace bodyspace::hw {

struct SimpleMessageDriverOptions {
  std::string host;              // controller address (name or dotted quad)
  int motion_port = 11000;       // staubli_val3_driver's motion server (JOINT_TRAJ_PT)
  int state_port = 11002;        // its state server (JOINT_FEEDBACK / JOINT_POSITION, STATUS)
  double connect_timeout = 5.0;  // s per connection
  double reply_timeout = 2.0;    // s for the answer to one trajectory point
  double state_timeout = 1.0;    // s without a state message before the controller is lost
  // Trust JOINT_FEEDBACK's time field (float32 s) as the clock of the joint states. Off by
  // default: the staubli_val3_driver (ros_server, 2021 version) fills it with VAL3 clock()
  // encoded as an int32, not the float the layout prescribes, so states are stamped on
  // receipt by the host instead (a few ms of network jitter).
  bool feedback_time = false;
  bool IsValid(std::string* error) const;
};

// Client of the ROS-Industrial simple_message protocol as the Stäubli VAL3 driver serves it:
// trajectory points go to the motion port as JOINT_TRAJ_PT service requests, each answered by
// a reply with code SUCCESS (queued) or FAILURE (refused); the state port streams JOINT_FEEDBACK
// (or JOINT_POSITION) and STATUS topics. Joint values are rad on the wire, as the protocol
// prescribes (the VAL3 side converts). Every wait has a deadline: a silent controller yields
// kTimeout, a closed connection kConnectionLost, never a hang.
//
// Times: JointState::time is the host's receive time, or with feedback_time the controller's
// JOINT_FEEDBACK time when it is precise enough: a float32, whose resolution is worse than
// 1 ms from 16384 s (4.5 h) on, so a controller clock beyond that at the first feedback (e.g.
// seconds since boot on a controller up for days) is ignored for the whole connection, and a
// time that decodes to a subnormal float (an int32 bit pattern) is a protocol error.
class SimpleMessageDriver : public ArmDriver {
 public:
  explicit SimpleMessageDriver(SimpleMessageDriverOptions options);

  DriverResult Connect() override;
  DriverResult ReadJointState(JointState* state) override;
  DriverResult StreamTrajectory(const std::vector<TrajectoryPoint>& points) override;
  DriverResult Stop() override;
  // The VAL3 driver's motion and state servers carry no I/O: the gripper is wired to a
  // controller output and switched by the deployed VAL3 program. Returns kUnsupported.
  DriverResult SetGripper(bool closed) override;
  std::string Describe() const override;

  // The last STATUS received, if any.
  const std::optional<simple_message::RobotStatus>& last_status() const { return status_; }

 private:
  DriverResult SendPoint(const simple_message::JointTrajPt& point);
  DriverResult Lost(const std::string& port, const IoResult& io);

  SimpleMessageDriverOptions options_;
  TcpStream motion_;
  TcpStream state_;
  std::int32_t next_sequence_ = 0;
  // Chosen at the first JOINT_FEEDBACK and kept, so a run's times share one clock.
  bool clock_chosen_ = false;
  bool controller_clock_ = false;
  std::optional<simple_message::RobotStatus> status_;
};

namespace simple_message {
// Writes one frame (prefix included) within `timeout` s.
IoResult SendMessage(TcpStream& stream, const Message& message, double timeout);
// Reads one frame within `timeout` s. A malformed frame throws Error naming `source`.
IoResult ReceiveMessage(TcpStream& stream, double timeout, const std::string& source,
                        Message* message);
}  // namespace simple_message

}  // namespace bodyspace::hw
