#include "hw/simulated_arm_driver.h"

#include <chrono>
#include <sstream>

namespace bodyspace::hw {

CommandedMotion::CommandedMotion(const Joints& start, const Joints& max_velocity)
    : q_(start), max_velocity_(max_velocity) {}

void CommandedMotion::Push(const TrajectoryPoint& point) {
  queue_.push_back(point);
  if (!segment_) StartNext();
}

void CommandedMotion::Clear() {
  queue_.clear();
  segment_.reset();
  velocity_.setZero();
}

void CommandedMotion::StartNext() {
  segment_.reset();
  if (queue_.empty()) return;
  const TrajectoryPoint p = queue_.front();
  Segment s{q_, p.q, p.duration, 0.0};
  const double speed = std::clamp(p.velocity, 1e-3, 1.0);
  for (int i = 0; i < 6; ++i) {
    s.duration = std::max(s.duration, std::abs(p.q[i] - q_[i]) / (speed * max_velocity_[i]));
  }
  segment_ = s;
}

const Joints& CommandedMotion::Advance(double dt) {
  const Joints before = q_;
  double left = dt;
  while (segment_ && left > 0.0) {
    Segment& s = *segment_;
    const double step = std::min(left, s.duration - s.elapsed);
    s.elapsed += step;
    left -= step;
    q_ = s.duration > 0.0 ? Joints(s.from + (s.to - s.from) * (s.elapsed / s.duration)) : s.to;
    if (s.elapsed >= s.duration) {
      q_ = s.to;
      queue_.pop_front();
      StartNext();
    }
  }
  velocity_ = dt > 0.0 ? Joints((q_ - before) / dt) : Joints::Zero();
  return q_;
}

bool SimulatedArmDriverOptions::IsValid(std::string* error) const {
  if (!(state_period > 0.0 && state_period <= 1.0)) {
    if (error != nullptr) *error = "state_period: must be in (0, 1] s";
    return false;
  }
  return true;
}

SimulatedArmDriver::SimulatedArmDriver(const Arm& arm, const SimulatedArmDriverOptions& options)
    : arm_(arm),
      options_(options),
      motion_(options.start.value_or(arm.home()), arm.model.max_velocity()) {}

DriverResult SimulatedArmDriver::Connect() {
  std::string error;
  if (!options_.IsValid(&error)) return {DriverStatus::kNotConnected, error};
  connected_ = true;
  return DriverResult::Ok();
}

DriverResult SimulatedArmDriver::ReadJointState(JointState* state) {
  if (!connected_) return {DriverStatus::kNotConnected, "call Connect() first"};
  time_ += options_.state_period;
  motion_.Advance(options_.state_period);
  state->time = time_;
  state->host_time =
      std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
  state->q = motion_.q();
  state->velocity = motion_.velocity();
  state->has_velocity = true;
  return DriverResult::Ok();
}

DriverResult SimulatedArmDriver::StreamTrajectory(const std::vector<TrajectoryPoint>& points) {
  if (!connected_) return {DriverStatus::kNotConnected, "call Connect() first"};
  for (const TrajectoryPoint& p : points) {
    ++points_received_;
    for (int i = 0; i < 6; ++i) {
      if (p.q[i] < arm_.model.lower()[i] || p.q[i] > arm_.model.upper()[i]) {
        std::ostringstream s;
        s << "point " << points_received_ << ": j" << i + 1 << " = " << p.q[i]
          << " rad outside the joint limits";
        return {DriverStatus::kPointRefused, s.str()};
      }
    }
    motion_.Push(p);
  }
  return DriverResult::Ok();
}

DriverResult SimulatedArmDriver::Stop() {
  motion_.Clear();
  return DriverResult::Ok();
}

DriverResult SimulatedArmDriver::SetGripper(bool closed) {
  if (!connected_) return {DriverStatus::kNotConnected, "call Connect() first"};
  gripper_closed_ = closed;
  return DriverResult::Ok();
}

std::string SimulatedArmDriver::Describe() const { return "simulated " + arm_.name(); }

}  // namespace bodyspace::hw
