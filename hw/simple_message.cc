#include "hw/simple_message.h"

#include <bit>
#include <cstring>

#include "io/error.h"

namespace bodyspace::hw::simple_message {

namespace {

// Explicit little-endian packing, independent of the host's byte order.
class Writer {
 public:
  void Int(std::int32_t v) { Word(static_cast<std::uint32_t>(v)); }
  void Real(float v) { Word(std::bit_cast<std::uint32_t>(v)); }
  void Joints(const JointArray& a) {
    for (float v : a) Real(v);
  }
  std::vector<std::uint8_t>& bytes() { return bytes_; }

 private:
  void Word(std::uint32_t w) {
    for (int k = 0; k < 4; ++k) bytes_.push_back(static_cast<std::uint8_t>(w >> (8 * k)));
  }
  std::vector<std::uint8_t> bytes_;
};

class Reader {
 public:
  explicit Reader(const std::uint8_t* data) : data_(data) {}
  std::int32_t Int() { return static_cast<std::int32_t>(Word()); }
  float Real() { return std::bit_cast<float>(Word()); }
  JointArray Joints() {
    JointArray a{};
    for (float& v : a) v = Real();
    return a;
  }

 private:
  std::uint32_t Word() {
    std::uint32_t w = 0;
    for (int k = 0; k < 4; ++k) w |= static_cast<std::uint32_t>(data_[k]) << (8 * k);
    data_ += 4;
    return w;
  }
  const std::uint8_t* data_;
};

void RequireBody(const Message& m, MsgType type, int bytes, const std::string& source) {
  if (m.type != static_cast<std::int32_t>(type)) {
    throw Error(source + ": expected a " + std::string(MsgTypeName(static_cast<int>(type))) +
                " message, got " + MsgTypeName(m.type) + " (type " + std::to_string(m.type) + ")");
  }
  if (static_cast<int>(m.body.size()) != bytes) {
    throw Error(source + ": " + MsgTypeName(m.type) + " body of " + std::to_string(m.body.size()) +
                " bytes, expected " + std::to_string(bytes) + " (4-byte fields, " +
                std::to_string(kMaxJoints) + " joints)");
  }
}

Message Make(MsgType type, CommType comm, ReplyCode reply, Writer& w) {
  Message m;
  m.type = static_cast<std::int32_t>(type);
  m.comm = comm;
  m.reply = reply;
  m.body = std::move(w.bytes());
  return m;
}

}  // namespace

const char* MsgTypeName(std::int32_t type) {
  switch (type) {
    case 1:
      return "PING";
    case 10:
      return "JOINT_POSITION";
    case 11:
      return "JOINT_TRAJ_PT";
    case 12:
      return "JOINT_TRAJ";
    case 13:
      return "STATUS";
    case 14:
      return "JOINT_TRAJ_PT_FULL";
    case 15:
      return "JOINT_FEEDBACK";
  }
  return "unknown";
}

std::vector<std::uint8_t> EncodeFrame(const Message& message) {
  Writer w;
  w.Int(kHeaderBytes + static_cast<std::int32_t>(message.body.size()));
  w.Int(message.type);
  w.Int(static_cast<std::int32_t>(message.comm));
  w.Int(static_cast<std::int32_t>(message.reply));
  std::vector<std::uint8_t> out = std::move(w.bytes());
  out.insert(out.end(), message.body.begin(), message.body.end());
  return out;
}

int FrameLength(const std::uint8_t* prefix, const std::string& source) {
  const std::int32_t length = Reader(prefix).Int();
  if (length < kHeaderBytes || length > kMaxFrameBytes) {
    throw Error(source + ": frame length " + std::to_string(length) + " outside [" +
                std::to_string(kHeaderBytes) + ", " + std::to_string(kMaxFrameBytes) +
                "] bytes: not a simple_message stream (or big-endian)");
  }
  return length;
}

Message DecodeFrame(const std::uint8_t* data, int length, const std::string& source) {
  if (length < kHeaderBytes) {
    throw Error(source + ": frame of " + std::to_string(length) + " bytes has no full header");
  }
  Reader r(data);
  Message m;
  m.type = r.Int();
  const std::int32_t comm = r.Int();
  const std::int32_t reply = r.Int();
  if (comm < 0 || comm > 3) {
    throw Error(source + ": comm type " + std::to_string(comm) + " is none of 0..3");
  }
  if (reply < 0 || reply > 2) {
    throw Error(source + ": reply code " + std::to_string(reply) + " is none of 0..2");
  }
  m.comm = static_cast<CommType>(comm);
  m.reply = static_cast<ReplyCode>(reply);
  m.body.assign(data + kHeaderBytes, data + length);
  return m;
}

Message Encode(const JointTrajPt& point, CommType comm, ReplyCode reply) {
  Writer w;
  w.Int(point.sequence);
  w.Joints(point.joints);
  w.Real(point.velocity);
  w.Real(point.duration);
  return Make(MsgType::kJointTrajPt, comm, reply, w);
}

Message Encode(const JointPosition& position) {
  Writer w;
  w.Int(position.sequence);
  w.Joints(position.joints);
  return Make(MsgType::kJointPosition, CommType::kTopic, ReplyCode::kInvalid, w);
}

Message Encode(const JointFeedback& feedback) {
  Writer w;
  w.Int(feedback.robot_id);
  w.Int(feedback.valid_fields);
  w.Real(feedback.time);
  w.Joints(feedback.positions);
  w.Joints(feedback.velocities);
  w.Joints(feedback.accelerations);
  return Make(MsgType::kJointFeedback, CommType::kTopic, ReplyCode::kInvalid, w);
}

Message Encode(const RobotStatus& status) {
  Writer w;
  w.Int(status.drives_powered);
  w.Int(status.e_stopped);
  w.Int(status.error_code);
  w.Int(status.in_error);
  w.Int(status.in_motion);
  w.Int(status.mode);
  w.Int(status.motion_possible);
  return Make(MsgType::kStatus, CommType::kTopic, ReplyCode::kInvalid, w);
}

JointTrajPt DecodeJointTrajPt(const Message& message, const std::string& source) {
  RequireBody(message, MsgType::kJointTrajPt, kJointTrajPtBytes, source);
  Reader r(message.body.data());
  JointTrajPt p;
  p.sequence = r.Int();
  p.joints = r.Joints();
  p.velocity = r.Real();
  p.duration = r.Real();
  return p;
}

JointPosition DecodeJointPosition(const Message& message, const std::string& source) {
  RequireBody(message, MsgType::kJointPosition, kJointPositionBytes, source);
  Reader r(message.body.data());
  JointPosition p;
  p.sequence = r.Int();
  p.joints = r.Joints();
  return p;
}

JointFeedback DecodeJointFeedback(const Message& message, const std::string& source) {
  RequireBody(message, MsgType::kJointFeedback, kJointFeedbackBytes, source);
  Reader r(message.body.data());
  JointFeedback f;
  f.robot_id = r.Int();
  f.valid_fields = r.Int();
  f.time = r.Real();
  f.positions = r.Joints();
  f.velocities = r.Joints();
  f.accelerations = r.Joints();
  return f;
}

RobotStatus DecodeRobotStatus(const Message& message, const std::string& source) {
  RequireBody(message, MsgType::kStatus, kRobotStatusBytes, source);
  Reader r(message.body.data());
  RobotStatus s;
  s.drives_powered = r.Int();
  s.e_stopped = r.Int();
  s.error_code = r.Int();
  s.in_error = r.Int();
  s.in_motion = r.Int();
  s.mode = r.Int();
  s.motion_possible = r.Int();
  return s;
}

}  // namespace bodyspace::hw::simple_message
