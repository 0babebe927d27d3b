#pragma once

// A fake Stäubli controller for the tests: the motion and state servers of the VAL3 driver
// (simple_message over TCP) on 127.0.0.1, ephemeral ports. It answers JOINT_TRAJ_PT requests,
// moves a simulated arm along the accepted points (hw::CommandedMotion, as the simulated driver
// does) and streams JOINT_FEEDBACK and STATUS. Faults on demand: drop both connections, refuse
// a point, or fall silent after a given number of points. Controller time runs `time_scale`
// times faster than the wall clock so a babble of seconds of motion takes milliseconds.
#include <atomic>
#include <bit>
#include <chrono>
#include <mutex>
#include <thread>
#include <vector>

#include "hw/simple_message.h"
#include "hw/simple_message_driver.h"
#include "hw/simulated_arm_driver.h"
#include "hw/tcp_stream.h"

namespace bodyspace::testing {

struct FakeControllerOptions {
  hw::Joints start = hw::Joints::Zero();
  hw::Joints max_velocity = hw::Joints::Constant(2.0);  // rad/s
  double state_period = 0.02;                           // controller s between joint states
  double time_scale = 20.0;                             // controller s per wall-clock s
  bool send_joint_position = false;  // JOINT_POSITION (no time) instead of JOINT_FEEDBACK
  double clock_start = 0.0;          // controller s at the first state (e.g. uptime)
  bool corrupt_state = false;        // stream a frame a simple_message reader must refuse
  bool int32_time = false;           // JOINT_FEEDBACK time as an int32 of seconds (ros_server 2021)
  // Faults, by the 1-based number of the trajectory point at which they strike (0: never).
  int drop_at_point = 0;    // close both connections instead of answering
  int refuse_at_point = 0;  // answer FAILURE
  int silent_at_point = 0;  // stop answering and streaming, keep the connections open
};

class FakeController {
 public:
  explicit FakeController(FakeControllerOptions options)
      : options_(options), motion_(options.start, options.max_velocity) {
    if (!motion_listener_.Listen(0).ok() || !state_listener_.Listen(0).ok()) {
      throw std::runtime_error("fake controller: cannot listen on 127.0.0.1");
    }
    thread_ = std::thread([this] { Run(); });
  }
  ~FakeController() {
    stop_ = true;
    thread_.join();
  }
  FakeController(const FakeController&) = delete;
  FakeController& operator=(const FakeController&) = delete;

  int motion_port() const { return motion_listener_.port(); }
  int state_port() const { return state_listener_.port(); }
  hw::SimpleMessageDriverOptions DriverOptions() const {
    hw::SimpleMessageDriverOptions o;
    o.host = "127.0.0.1";
    o.motion_port = motion_port();
    o.state_port = state_port();
    o.connect_timeout = 2.0;
    o.reply_timeout = 0.5;
    o.state_timeout = 0.5;
    // The fake's clock runs time_scale times faster than the host's: record on it.
    o.feedback_time = true;
    return o;
  }
  int connections() const { return connections_; }
  int messages_received() const { return messages_; }
  int points_accepted() const { return accepted_; }
  std::vector<hw::simple_message::JointTrajPt> points() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return points_;
  }

 private:
  void Run() {
    namespace sm = hw::simple_message;
    hw::TcpStream motion, state;
    // Accept both (in either order) while the test connects.
    while (!stop_ && (!motion.is_open() || !state.is_open())) {
      if (!motion.is_open() && motion_listener_.Accept(0.005, &motion).ok()) ++connections_;
      if (!state.is_open() && state_listener_.Accept(0.005, &state).ok()) ++connections_;
    }
    const double period_wall = options_.state_period / options_.time_scale;
    double time = options_.clock_start;
    bool silent = false;
    int seq = 0;
    auto last = std::chrono::steady_clock::now();
    while (!stop_) {
      if (!silent && motion.is_open() && motion.WaitReadable(period_wall)) {
        sm::Message m;
        hw::IoResult r;
        try {
          r = sm::ReceiveMessage(motion, 0.5, "fake controller", &m);
        } catch (const std::exception&) {
          r.status = hw::IoStatus::kError;
        }
        if (!r.ok()) {
          motion.Close();
          state.Close();
          continue;
        }
        ++messages_;
        if (m.type == static_cast<std::int32_t>(sm::MsgType::kJointTrajPt) &&
            m.comm == sm::CommType::kRequest) {
          sm::JointTrajPt p;
          try {
            p = sm::DecodeJointTrajPt(m, "fake controller");
          } catch (const std::exception&) {
            motion.Close();
            state.Close();
            continue;
          }
          sm::ReplyCode code = sm::ReplyCode::kSuccess;
          if (p.sequence == sm::kStopTrajectory) {
            motion_.Clear();
          } else {
            const int n = ++received_points_;
            if (n == options_.drop_at_point) {
              motion.Close();
              state.Close();
              continue;
            }
            if (n == options_.silent_at_point) {
              silent = true;
              continue;
            }
            if (n == options_.refuse_at_point) {
              code = sm::ReplyCode::kFailure;
            } else {
              hw::TrajectoryPoint tp;
              for (int i = 0; i < 6; ++i) tp.q[i] = p.joints[i];
              tp.velocity = p.velocity;
              tp.duration = p.duration;
              motion_.Push(tp);
              ++accepted_;
              std::lock_guard<std::mutex> lock(mutex_);
              points_.push_back(p);
            }
          }
          sm::SendMessage(motion, sm::Encode(p, sm::CommType::kReply, code), 0.5);
        }
      } else if (silent || !motion.is_open()) {
        std::this_thread::sleep_for(std::chrono::duration<double>(period_wall));
      }
      const auto now = std::chrono::steady_clock::now();
      if (silent || !state.is_open() ||
          std::chrono::duration<double>(now - last).count() < period_wall) {
        continue;
      }
      last = now;
      time += options_.state_period;
      motion_.Advance(options_.state_period);
      if (options_.corrupt_state) {
        // A big-endian length prefix: what a peer with the wrong byte order would send.
        const std::uint8_t bad[8] = {0, 0, 0, 64, 0, 0, 0, 15};
        state.SendAll(bad, sizeof bad, 0.5);
      } else if (options_.send_joint_position) {
        sm::JointPosition jp;
        jp.sequence = seq++;
        for (int i = 0; i < 6; ++i) jp.joints[i] = static_cast<float>(motion_.q()[i]);
        sm::SendMessage(state, sm::Encode(jp), 0.5);
      } else {
        sm::JointFeedback f;
        f.valid_fields =
            sm::JointFeedback::kTime | sm::JointFeedback::kPosition | sm::JointFeedback::kVelocity;
        f.time = static_cast<float>(time);
        if (options_.int32_time) {
          f.time = std::bit_cast<float>(static_cast<std::int32_t>(time));
        }
        for (int i = 0; i < 6; ++i) {
          f.positions[i] = static_cast<float>(motion_.q()[i]);
          f.velocities[i] = static_cast<float>(motion_.velocity()[i]);
        }
        sm::SendMessage(state, sm::Encode(f), 0.5);
      }
      if (seq++ % 10 == 0) {
        sm::RobotStatus s;
        s.drives_powered = 1;
        s.e_stopped = 0;
        s.in_error = 0;
        s.in_motion = motion_.idle() ? 0 : 1;
        s.mode = 2;
        s.motion_possible = 1;
        sm::SendMessage(state, sm::Encode(s), 0.5);
      }
    }
  }

  FakeControllerOptions options_;
  hw::CommandedMotion motion_;  // touched by the server thread only
  hw::TcpListener motion_listener_, state_listener_;
  std::thread thread_;
  std::atomic<bool> stop_{false};
  std::atomic<int> connections_{0}, messages_{0}, accepted_{0};
  int received_points_ = 0;
  mutable std::mutex mutex_;
  std::vector<hw::simple_message::JointTrajPt> points_;
};

}  // namespace bodyspace::testing
