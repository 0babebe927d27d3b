#pragma once

#include <cmath>
#include <string>
#include <vector>

#include "hw/robot_model.h"

namespace bodyspace::hw {

// Motion timing shared by the simulator (which checks it) and the planner (which produces it).
//
// A joint trajectory here is a list of samples (t_k, q_k) with linear interpolation in joint
// space between them: the program format's model (io/program.h). Its velocities and
// accelerations are the finite differences of the samples:
//   v_k = (q_{k+1} - q_k) / (t_{k+1} - t_k)                              (segment k)
//   a_k = (v_k - v_{k-1}) / ((t_{k+1} - t_{k-1}) / 2)                   (interior sample k)
// and at a sample where the arm is at rest before (the first of a motion) or after (the last)
// the missing velocity is 0 and the time span is the one segment's half:
//   a_0 = v_0 / ((t_1 - t_0) / 2),   a_N = -v_{N-1} / ((t_N - t_{N-1}) / 2).
// For a finely sampled smooth motion these are the motion's velocity and acceleration; for a
// coarse one they are what a controller interpolating the samples linearly has to deliver.

struct TrajectoryTimingOptions {
  // Fraction of the arm's rated joint speeds and accelerations to plan with, (0, 1]. Stäubli
  // cells run programs at an override well below 100 % (cell.md): 30 % by default. Both limits
  // scale linearly with it (VAL3's mdesc vel / accel / decel, in percent of nominal).
  double speed_override = 0.3;
  // Samples are inserted (linearly in joint space) so that no joint moves more than this
  // between two of them (rad); the program format allows at most 1 deg.
  double max_joint_step = M_PI / 180.0;
  // Relative precision of the per-segment speed search; smaller is slower and marginally
  // faster motion.
  double tolerance = 1e-9;

  bool IsValid(std::string* error) const;
};

// A timed joint path: q[k] at t[k] (s from the motion's start, t[0] = 0).
struct TimedJointPath {
  std::vector<double> t;
  std::vector<Joints> q;
  double duration() const { return t.empty() ? 0.0 : t.back() - t.front(); }
};

enum class TimingStatus {
  kSuccess,
  kInvalidOptions,  // see TrajectoryTimingOptions::IsValid
  kInvalidInput,    // empty path, non-finite numbers, non-positive limits
};
const char* TimingStatusName(TimingStatus status);

struct TrajectoryTimingResult {
  TimingStatus status = TimingStatus::kInvalidInput;
  std::string message;
  TimedJointPath path;
  int segments = 0;  // after densification
  bool ok() const { return status == TimingStatus::kSuccess; }
};

// Time-parameterises the joint path through `waypoints` (rad; linear in joint space between
// them) under per-joint limits |v_j| <= speed_override * max_velocity_j and
// |a_j| <= speed_override * max_acceleration_j in the finite-difference sense above, starting
// and ending at rest. The path's geometry is kept: samples are the waypoints plus the points
// inserted for max_joint_step; repeated waypoints are dropped. A path that does not move comes
// back as one sample (duration 0).
//
// Method: every segment k is traversed at a rate u_k = 1 / dt_k. The velocity limit caps u_k;
// the acceleration limit at each sample couples neighbouring rates. A forward pass raises each
// rate as far as the previous one allows (accelerating from rest), a backward pass lowers it
// as far as the next one requires (braking to rest); each bound is found by bisection, so every
// constraint holds when the passes are done. For a straight joint-space line this is the
// classic trapezoidal profile (the time-optimal one for a double integrator), discretised.
TrajectoryTimingResult TimeJointPath(const std::vector<Joints>& waypoints,
                                     const Joints& max_velocity, const Joints& max_acceleration,
                                     const TrajectoryTimingOptions& options = {});
// With the arm's rated limits.
TrajectoryTimingResult TimeJointPath(const std::vector<Joints>& waypoints, const RobotModel& model,
                                     const TrajectoryTimingOptions& options = {});

// The first sample where a trajectory breaks a velocity or acceleration limit.
struct LimitExcess {
  bool found = false;
  bool acceleration = false;  // false: velocity (segment `sample` .. `sample` + 1)
  int sample = 0;             // index into the trajectory
  int joint = 0;
  double value = 0.0;  // rad/s or rad/s^2 (absolute value)
  double limit = 0.0;
  double time = 0.0;  // s, the sample's (velocity: the segment's start)
};

// Checks a trajectory (times strictly increasing) against |v| <= fraction * max_velocity and,
// when `check_acceleration`, |a| <= fraction * max_acceleration, with the finite differences
// above; `from_rest` / `to_rest` say whether the arm is still before the first / after the last
// sample. Values within a relative 1e-6 of the limit pass (rounding of written programs).
LimitExcess FindLimitExcess(const std::vector<double>& t, const std::vector<Joints>& q,
                            const Joints& max_velocity, const Joints& max_acceleration,
                            double fraction, bool check_acceleration, bool from_rest = true,
                            bool to_rest = true);

}  // namespace bodyspace::hw
