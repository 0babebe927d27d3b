#include "hw/simple_message_driver.h"

#include <chrono>
#include <cmath>
#include <sstream>

#include "io/error.h"

namespace bodyspace::hw {

namespace sm = simple_message;

namespace {
// s; below 2^14 s, float32 steps are at most 2^-10 s (about 1 ms).
constexpr double kMaxPreciseControllerTime = 16384.0;
}  // namespace

namespace simple_message {

IoResult SendMessage(TcpStream& stream, const Message& message, double timeout) {
  const std::vector<std::uint8_t> frame = EncodeFrame(message);
  return stream.SendAll(frame.data(), frame.size(), timeout);
}

IoResult ReceiveMessage(TcpStream& stream, double timeout, const std::string& source,
                        Message* message) {
  const auto deadline = std::chrono::steady_clock::now() +
                        std::chrono::microseconds(static_cast<long long>(timeout * 1e6));
  auto left = [&] {
    return std::max(
        0.0, std::chrono::duration<double>(deadline - std::chrono::steady_clock::now()).count());
  };
  std::uint8_t prefix[kPrefixBytes];
  IoResult r = stream.ReceiveExact(prefix, sizeof prefix, timeout);
  if (!r.ok()) return r;
  const int length = FrameLength(prefix, source);
  std::vector<std::uint8_t> data(static_cast<std::size_t>(length));
  // The rest of a frame follows its prefix at once; a partial frame is a broken controller.
  r = stream.ReceiveExact(data.data(), data.size(), std::max(left(), 0.5));
  if (!r.ok()) return r;
  *message = DecodeFrame(data.data(), length, source);
  return {};
}

}  // namespace simple_message

bool SimpleMessageDriverOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& what) {
    if (error != nullptr) *error = what;
    return false;
  };
  if (host.empty()) return fail("host: name the controller (e.g. --host 192.168.0.254)");
  for (const auto& [name, port] :
       {std::pair{"motion_port", motion_port}, {"state_port", state_port}}) {
    if (port < 1 || port > 65535) {
      return fail(std::string(name) + " = " + std::to_string(port) + ": must be in [1, 65535]");
    }
  }
  if (motion_port == state_port) return fail("state_port: must differ from motion_port");
  for (const auto& [name, t] : {std::pair{"connect_timeout", connect_timeout},
                                {"reply_timeout", reply_timeout},
                                {"state_timeout", state_timeout}}) {
    if (!(t > 0.0 && t <= 600.0)) return fail(std::string(name) + ": must be in (0, 600] s");
  }
  return true;
}

SimpleMessageDriver::SimpleMessageDriver(SimpleMessageDriverOptions options)
    : options_(std::move(options)) {}

std::string SimpleMessageDriver::Describe() const {
  return "simple_message " + options_.host + ":" + std::to_string(options_.motion_port) + "/" +
         std::to_string(options_.state_port);
}

DriverResult SimpleMessageDriver::Lost(const std::string& port, const IoResult& io) {
  const std::string where = Describe() + " (" + port + " port): ";
  motion_.Close();
  state_.Close();
  switch (io.status) {
    case IoStatus::kTimeout:
      return {DriverStatus::kTimeout,
              where + "the controller stopped answering (" + io.message + ")"};
    case IoStatus::kClosed:
      return {DriverStatus::kConnectionLost, where + io.message};
    default:
      return {DriverStatus::kConnectionLost, where + io.message};
  }
}

DriverResult SimpleMessageDriver::Connect() {
  std::string error;
  if (!options_.IsValid(&error)) return {DriverStatus::kNotConnected, "invalid options: " + error};
  IoResult r =
      TcpStream::Connect(options_.host, options_.motion_port, options_.connect_timeout, &motion_);
  if (!r.ok()) {
    return {DriverStatus::kNotConnected, Describe() + ": motion port: " + r.message +
                                             " (is ros_server running on the controller?)"};
  }
  r = TcpStream::Connect(options_.host, options_.state_port, options_.connect_timeout, &state_);
  if (!r.ok()) {
    motion_.Close();
    return {DriverStatus::kNotConnected, Describe() + ": state port: " + r.message};
  }
  next_sequence_ = 0;
  clock_chosen_ = false;
  return DriverResult::Ok();
}

DriverResult SimpleMessageDriver::ReadJointState(JointState* state) {
  if (!state_.is_open()) return {DriverStatus::kNotConnected, Describe() + ": not connected"};
  const std::string source = Describe() + " state port";
  // STATUS topics interleave with the joint states; skip them (keeping the latest) until a
  // joint state arrives, within one state_timeout.
  const auto deadline =
      std::chrono::steady_clock::now() +
      std::chrono::microseconds(static_cast<long long>(options_.state_timeout * 1e6));
  for (;;) {
    const double left =
        std::chrono::duration<double>(deadline - std::chrono::steady_clock::now()).count();
    if (left <= 0.0) return Lost("state", {IoStatus::kTimeout, "no joint state in time"});
    sm::Message m;
    try {
      const IoResult r = sm::ReceiveMessage(state_, left, source, &m);
      if (!r.ok()) return Lost("state", r);
      const double host_time =
          std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch())
              .count();
      if (m.type == static_cast<std::int32_t>(sm::MsgType::kStatus)) {
        status_ = sm::DecodeRobotStatus(m, source);
        if (status_->e_stopped == 1 || status_->in_error == 1) {
          return {
              DriverStatus::kControllerFault,
              Describe() + ": the controller reports " +
                  (status_->e_stopped == 1 ? std::string("an emergency stop")
                                           : "error code " + std::to_string(status_->error_code))};
        }
        continue;
      }
      if (m.type == static_cast<std::int32_t>(sm::MsgType::kJointFeedback)) {
        const sm::JointFeedback f = sm::DecodeJointFeedback(m, source);
        if (!(f.valid_fields & sm::JointFeedback::kPosition)) continue;
        for (int i = 0; i < 6; ++i) state->q[i] = f.positions[i];
        state->has_velocity = (f.valid_fields & sm::JointFeedback::kVelocity) != 0;
        for (int i = 0; i < 6; ++i)
          state->velocity[i] = state->has_velocity ? f.velocities[i] : 0.0;
        const bool has_time = (f.valid_fields & sm::JointFeedback::kTime) != 0;
        if (options_.feedback_time && has_time && std::fpclassify(f.time) == FP_SUBNORMAL) {
          return {DriverStatus::kProtocolError,
                  source +
                      ": JOINT_FEEDBACK time is not a float (an int32 clock?); run without "
                      "feedback_time (--feedback-time) to stamp states on receipt"};
        }
        if (!clock_chosen_) {
          clock_chosen_ = true;
          controller_clock_ =
              options_.feedback_time && has_time && std::abs(f.time) < kMaxPreciseControllerTime;
        }
        if (controller_clock_ && !has_time) {
          return {DriverStatus::kProtocolError,
                  source + ": JOINT_FEEDBACK without time after feedback with time"};
        }
        state->time = controller_clock_ ? f.time : host_time;
      } else if (m.type == static_cast<std::int32_t>(sm::MsgType::kJointPosition)) {
        const sm::JointPosition p = sm::DecodeJointPosition(m, source);
        for (int i = 0; i < 6; ++i) state->q[i] = p.joints[i];
        state->velocity.setZero();
        state->has_velocity = false;
        state->time = host_time;
      } else {
        continue;  // other topics (I/O, vendor messages) are not ours
      }
      state->host_time = host_time;
      for (int i = 0; i < 6; ++i) {
        if (!std::isfinite(state->q[i])) {
          return {DriverStatus::kProtocolError,
                  source + ": joint " + std::to_string(i + 1) + " is not finite"};
        }
      }
      return DriverResult::Ok();
    } catch (const Error& e) {
      motion_.Close();
      state_.Close();
      return {DriverStatus::kProtocolError, e.what()};
    }
  }
}

DriverResult SimpleMessageDriver::SendPoint(const sm::JointTrajPt& point) {
  const std::string source = Describe() + " motion port";
  IoResult r =
      sm::SendMessage(motion_, sm::Encode(point, sm::CommType::kRequest), options_.reply_timeout);
  if (!r.ok()) return Lost("motion", r);
  try {
    sm::Message reply;
    r = sm::ReceiveMessage(motion_, options_.reply_timeout, source, &reply);
    if (!r.ok()) return Lost("motion", r);
    if (reply.type != static_cast<std::int32_t>(sm::MsgType::kJointTrajPt) ||
        reply.comm != sm::CommType::kReply) {
      return {DriverStatus::kProtocolError, source + ": expected the reply to JOINT_TRAJ_PT " +
                                                std::to_string(point.sequence) + ", got " +
                                                sm::MsgTypeName(reply.type) + " comm type " +
                                                std::to_string(static_cast<int>(reply.comm))};
    }
    if (reply.reply == sm::ReplyCode::kFailure) {
      return {DriverStatus::kPointRefused,
              source + ": the controller refused trajectory point " +
                  std::to_string(point.sequence) +
                  " (reply FAILURE: out of reach, queue full, or drives off)"};
    }
    if (reply.reply != sm::ReplyCode::kSuccess) {
      return {DriverStatus::kProtocolError, source + ": reply code " +
                                                std::to_string(static_cast<int>(reply.reply)) +
                                                " to point " + std::to_string(point.sequence)};
    }
  } catch (const Error& e) {
    motion_.Close();
    state_.Close();
    return {DriverStatus::kProtocolError, e.what()};
  }
  return DriverResult::Ok();
}

DriverResult SimpleMessageDriver::StreamTrajectory(const std::vector<TrajectoryPoint>& points) {
  if (!motion_.is_open()) return {DriverStatus::kNotConnected, Describe() + ": not connected"};
  for (const TrajectoryPoint& p : points) {
    sm::JointTrajPt msg;
    msg.sequence = next_sequence_++;
    for (int i = 0; i < 6; ++i) msg.joints[i] = static_cast<float>(p.q[i]);
    msg.velocity = static_cast<float>(p.velocity);
    msg.duration = static_cast<float>(p.duration);
    const DriverResult r = SendPoint(msg);
    if (!r.ok()) return r;
  }
  return DriverResult::Ok();
}

DriverResult SimpleMessageDriver::Stop() {
  if (!motion_.is_open()) return {DriverStatus::kNotConnected, Describe() + ": not connected"};
  sm::JointTrajPt stop;
  stop.sequence = sm::kStopTrajectory;
  return SendPoint(stop);
}

DriverResult SimpleMessageDriver::SetGripper(bool /*closed*/) {
  return {DriverStatus::kUnsupported,
          Describe() + ": the VAL3 driver's simple_message servers have no gripper message"};
}

}  // namespace bodyspace::hw
