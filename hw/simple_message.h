#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace bodyspace::hw {

// The ROS-Industrial simple_message protocol as the Stäubli VAL3 driver (staubli_val3_driver,
// ros_server) speaks it over TCP. A frame is a 4-byte length prefix (bytes after the prefix)
// followed by a 12-byte header (message type, comm type, reply code) and a body whose layout
// the message type fixes. On Stäubli every field is 4 bytes little-endian: int32 integers and
// IEEE-754 float32 reals; joint arrays always carry 10 values (unused joints 0), in rad and
// rad/s. Layouts follow industrial_core's simple_message headers (joint_traj_pt.h,
// joint_feedback.h, robot_status.h): fields go on the wire in the order their load() pushes.
namespace simple_message {

inline constexpr int kMaxJoints = 10;
inline constexpr int kPrefixBytes = 4;
inline constexpr int kHeaderBytes = 12;
// Frames longer than this are refused before reading their body: the largest standard message
// (JOINT_FEEDBACK) has 132 body bytes, so a bigger length means a corrupt or foreign stream.
inline constexpr int kMaxFrameBytes = 1024;

enum class MsgType : std::int32_t {
  kPing = 1,
  kJointPosition = 10,
  kJointTrajPt = 11,
  kJointTraj = 12,
  kStatus = 13,
  kJointTrajPtFull = 14,
  kJointFeedback = 15,
};
enum class CommType : std::int32_t { kInvalid = 0, kTopic = 1, kRequest = 2, kReply = 3 };
enum class ReplyCode : std::int32_t { kInvalid = 0, kSuccess = 1, kFailure = 2 };

// Special JOINT_TRAJ_PT sequence numbers: commands rather than points.
inline constexpr std::int32_t kStartTrajectoryDownload = -1;
inline constexpr std::int32_t kStartTrajectoryStreaming = -2;
inline constexpr std::int32_t kEndTrajectory = -3;
inline constexpr std::int32_t kStopTrajectory = -4;

using JointArray = std::array<float, kMaxJoints>;

// One decoded frame: the header and the raw body.
struct Message {
  std::int32_t type = 0;
  CommType comm = CommType::kInvalid;
  ReplyCode reply = ReplyCode::kInvalid;
  std::vector<std::uint8_t> body;
};

// JOINT_TRAJ_PT (11): a point to move to, or a command (negative sequence).
struct JointTrajPt {
  std::int32_t sequence = 0;
  JointArray joints{};    // rad
  float velocity = 0.0f;  // fraction (0, 1] of the joints' maximum speed
  float duration = 0.0f;  // s the segment to this point should take
};
inline constexpr int kJointTrajPtBytes = 4 + 4 * kMaxJoints + 4 + 4;

// JOINT_POSITION (10): the joint angles, without time.
struct JointPosition {
  std::int32_t sequence = 0;
  JointArray joints{};  // rad
};
inline constexpr int kJointPositionBytes = 4 + 4 * kMaxJoints;

// JOINT_FEEDBACK (15): positions, velocities and accelerations, each valid when its bit is set.
struct JointFeedback {
  static constexpr std::int32_t kTime = 0x01, kPosition = 0x02, kVelocity = 0x04,
                                kAcceleration = 0x08;
  std::int32_t robot_id = 0;
  std::int32_t valid_fields = 0;
  float time = 0.0f;           // s, the controller's clock (typically since it booted)
  JointArray positions{};      // rad
  JointArray velocities{};     // rad/s
  JointArray accelerations{};  // rad/s^2
};
inline constexpr int kJointFeedbackBytes = 4 + 4 + 4 + 3 * 4 * kMaxJoints;

// STATUS (13): tri-states are -1 unknown, 0 false, 1 true; mode 1 manual, 2 automatic.
struct RobotStatus {
  std::int32_t drives_powered = -1;
  std::int32_t e_stopped = -1;
  std::int32_t error_code = 0;
  std::int32_t in_error = -1;
  std::int32_t in_motion = -1;
  std::int32_t mode = -1;
  std::int32_t motion_possible = -1;
};
inline constexpr int kRobotStatusBytes = 7 * 4;

const char* MsgTypeName(std::int32_t type);

// A whole frame, prefix included.
std::vector<std::uint8_t> EncodeFrame(const Message& message);
// The body length announced by a 4-byte prefix, checked against the header size and
// kMaxFrameBytes; throws Error naming `source` otherwise.
int FrameLength(const std::uint8_t* prefix, const std::string& source);
// Decodes header and body from the `length` bytes after the prefix; throws Error naming
// `source` when they cannot be a simple_message header.
Message DecodeFrame(const std::uint8_t* data, int length, const std::string& source);

Message Encode(const JointTrajPt& point, CommType comm, ReplyCode reply = ReplyCode::kInvalid);
Message Encode(const JointPosition& position);
Message Encode(const JointFeedback& feedback);
Message Encode(const RobotStatus& status);
// Typed decoders: the message must be of that type and its body of exactly that size; else
// Error naming `source`, the type and the sizes.
JointTrajPt DecodeJointTrajPt(const Message& message, const std::string& source);
JointPosition DecodeJointPosition(const Message& message, const std::string& source);
JointFeedback DecodeJointFeedback(const Message& message, const std::string& source);
RobotStatus DecodeRobotStatus(const Message& message, const std::string& source);

}  // namespace simple_message
}  // namespace bodyspace::hw
