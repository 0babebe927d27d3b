#include "datasets/babbler.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <random>
#include <sstream>

#include "hw/reachability.h"
#include "io/progress.h"

namespace bodyspace::datasets {

using hw::Joints;

bool BabbleOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& what) {
    if (error != nullptr) *error = what;
    return false;
  };
  if (arm.empty()) return fail("arm: empty, name one of the cell's arms");
  if (samples < 1) return fail("samples = " + std::to_string(samples) + ": must be >= 1");
  if (!(sample_rate > 0.0 && sample_rate <= 1000.0))
    return fail("sample_rate: must be in (0, 1000] Hz");
  if (!(speed_override > 0.0 && speed_override <= 1.0))
    return fail("speed_override: must be in (0, 1]");
  if (!(acceleration_override > 0.0 && acceleration_override <= 1.0)) {
    return fail("acceleration_override: must be in (0, 1]");
  }
  if (!(volume.max_z > volume.min_z)) return fail("volume: max_z must exceed min_z");
  if (!(volume.cone > 0.0 && volume.cone <= M_PI))
    return fail("volume.cone: must be in (0, pi] rad");
  if (volume.min_xy.has_value() != volume.max_xy.has_value()) {
    return fail("volume: give both min_xy and max_xy or neither");
  }
  if (volume.min_xy && ((*volume.max_xy - *volume.min_xy).minCoeff() <= 0.0)) {
    return fail("volume: max_xy must exceed min_xy");
  }
  if (std::string tracker_error; !tracker.IsValid(&tracker_error)) {
    return fail("tracker." + tracker_error);
  }
  if (!(table_clearance >= 0.0)) return fail("table_clearance: must be >= 0 m");
  if (!(goal_in_volume_share >= 0.0 && goal_in_volume_share <= 1.0)) {
    return fail("goal_in_volume_share: must be in [0, 1]");
  }
  if (max_goal_draws < 1) return fail("max_goal_draws: must be >= 1");
  return true;
}

bool TrackerOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& what) {
    if (error != nullptr) *error = what;
    return false;
  };
  if (!(noise >= 0.0 && noise <= 0.005)) return fail("noise: must be in [0, 0.005] m");
  if (!(frame_shift >= 0.0 && frame_shift <= 0.01))
    return fail("frame_shift: must be in [0, 0.01] m");
  if (!(frame_turn >= 0.0 && frame_turn <= 0.01))
    return fail("frame_turn: must be in [0, 0.01] rad");
  if (!(lost_share >= 0.0 && lost_share < 0.5)) return fail("lost_share: must be in [0, 0.5)");
  if (!(encoder_resolution >= 0.0 && encoder_resolution <= 1e-2)) {
    return fail("encoder_resolution: must be in [0, 0.01] rad");
  }
  return true;
}

const char* ToString(BabbleStatus status) {
  switch (status) {
    case BabbleStatus::kSuccess:
      return "success";
    case BabbleStatus::kInvalidOptions:
      return "invalid options";
    case BabbleStatus::kVolumeUnreachable:
      return "volume unreachable";
    case BabbleStatus::kUnsafeStart:
      return "unsafe start";
    case BabbleStatus::kDriverFailed:
      return "driver failed";
    case BabbleStatus::kGoalNotReached:
      return "goal not reached";
  }
  return "unknown";
}

std::string BabbleSummary::BriefReport() const {
  std::ostringstream s;
  s.precision(3);
  if (!IsSuccess()) {
    s << "babble " << arm << ": " << ToString(status)
      << (driver_status.empty() ? "" : " (" + driver_status + ")") << ": " << message;
    if (!driver.empty()) s << " (" << samples << " samples recorded before)";
    return s.str();
  }
  s << "babble " << arm << ": " << samples << " samples from " << moves << " moves ("
    << simulated_time << " s of motion) in " << wall_time << " s";
  if (!driver.empty() && !message.empty()) s << "; " << message;
  return s.str();
}

std::string BabbleSummary::FullReport() const {
  std::ostringstream s;
  s.precision(4);
  s << "Babbling summary\n"
    << "  arm                 " << arm << "\n"
    << "  status              " << ToString(status) << (message.empty() ? "" : ": " + message)
    << "\n"
    << "  samples kept        " << samples << " of " << samples_seen << " sampled\n"
    << "  moves               " << moves << "\n"
    << "  goals rejected      " << goals_rejected << " (outside volume or in the table)\n"
    << "  paths rejected      " << paths_rejected << " (would touch the table)\n"
    << "  simulated motion    " << simulated_time << " s\n"
    << "  wall time           " << wall_time << " s\n"
    << (driver.empty() ? std::string()
                       : "  driver              " + driver + ", " + std::to_string(points_sent) +
                             " points accepted\n")
    << "  TCP box min (m)     " << tcp_min.transpose() << "\n"
    << "  TCP box max (m)     " << tcp_max.transpose() << "\n";
  return s.str();
}

bool InBabbleVolume(const hw::Cell& cell, const BabbleVolume& volume, const Eigen::Vector3d& tcp,
                    const Eigen::Vector3d& tool_axis) {
  const Eigen::Vector2d lo = volume.min_xy.value_or(cell.tray().min_xy);
  const Eigen::Vector2d hi = volume.max_xy.value_or(cell.tray().max_xy);
  if (tcp.x() < lo.x() || tcp.x() > hi.x() || tcp.y() < lo.y() || tcp.y() > hi.y()) return false;
  if (tcp.z() < volume.min_z || tcp.z() > volume.max_z) return false;
  // Angle between the tool axis and straight down.
  return -tool_axis.z() >= std::cos(volume.cone);
}

namespace {

// Time-optimal synchronised point-to-point move: every joint follows the same normalised
// trapezoidal profile s(t) in [0, 1], scaled so that no joint exceeds its velocity or
// acceleration limit (the slowest joint sets the pace, as a controller's movej does).
struct SyncedMove {
  Joints from, delta;
  double duration = 0.0;
  double peak = 0.0;   // ds/dt at cruise
  double accel = 0.0;  // d2s/dt2
  double ramp = 0.0;   // time to reach peak

  SyncedMove(const Joints& a, const Joints& b, const Joints& vmax, const Joints& amax)
      : from(a), delta(b - a) {
    double vs = INFINITY, as = INFINITY;
    for (int i = 0; i < 6; ++i) {
      const double d = std::abs(delta[i]);
      if (d < 1e-12) continue;
      vs = std::min(vs, vmax[i] / d);
      as = std::min(as, amax[i] / d);
    }
    if (!std::isfinite(vs)) return;  // no motion
    if (vs * vs / as >= 1.0) {       // triangle profile: never reaches cruise speed
      ramp = std::sqrt(1.0 / as);
      peak = as * ramp;
      duration = 2.0 * ramp;
    } else {
      peak = vs;
      ramp = vs / as;
      duration = 1.0 / vs + ramp;
    }
    accel = as;
  }

  double S(double t) const {
    if (duration <= 0.0) return 1.0;
    t = std::clamp(t, 0.0, duration);
    if (t < ramp) return 0.5 * accel * t * t;
    const double t_end = duration - t;
    if (t_end < ramp) return 1.0 - 0.5 * accel * t_end * t_end;
    return 0.5 * accel * ramp * ramp + peak * (t - ramp);
  }
  Joints At(double t) const { return from + S(t) * delta; }
};

}  // namespace

BabbleSummary RunBabble(const hw::Cell& cell, const BabbleOptions& options, io::BabbleLog* log) {
  const auto start = std::chrono::steady_clock::now();
  BabbleSummary summary;
  summary.arm = options.arm;
  std::string error;
  if (!options.IsValid(&error)) {
    summary.status = BabbleStatus::kInvalidOptions;
    summary.message = error;
    return summary;
  }
  const int arm_index = cell.ArmIndex(options.arm);
  if (arm_index < 0) {
    summary.status = BabbleStatus::kInvalidOptions;
    std::string known;
    for (const auto& a : cell.arms()) known += (known.empty() ? "" : ", ") + a.name();
    summary.message = "no arm \"" + options.arm + "\" in the cell (it has: " + known + ")";
    return summary;
  }
  // Decisions on the arm as described, measurements of the arm as built.
  const hw::Arm& arm = cell.arms()[static_cast<std::size_t>(arm_index)];
  const hw::Arm& built = cell.true_arms()[static_cast<std::size_t>(arm_index)];
  const Joints lo = arm.description.work_lower;
  const Joints hi = arm.description.work_upper;
  const Joints vmax = arm.model.max_velocity() * options.speed_override;
  const Joints amax = arm.model.max_acceleration() * options.acceleration_override;

  std::mt19937_64 rng(options.seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  // The tracker has its own stream so that its settings leave the commanded motion unchanged.
  const TrackerOptions& tracker = options.tracker;
  std::mt19937_64 noise_rng(options.seed ^ 0x9e3779b97f4a7c15ULL);
  std::normal_distribution<double> gauss(0.0, 1.0);
  Eigen::Isometry3d tracker_error = Eigen::Isometry3d::Identity();
  {
    Eigen::Vector3d shift, turn;
    for (int k = 0; k < 3; ++k) shift[k] = tracker.frame_shift * gauss(noise_rng);
    for (int k = 0; k < 3; ++k) turn[k] = tracker.frame_turn * gauss(noise_rng);
    tracker_error.translation() = shift;
    if (turn.norm() > 0.0)
      tracker_error.linear() = Eigen::AngleAxisd(turn.norm(), turn.normalized()).toRotationMatrix();
  }
  auto measure = [&](const Eigen::Vector3d& p) {
    Eigen::Vector3d m = tracker_error * p;
    if (tracker.noise > 0.0) {
      for (int k = 0; k < 3; ++k) m[k] += tracker.noise * gauss(noise_rng);
    }
    return m;
  };
  auto encoder = [&](const Joints& q) {
    if (tracker.encoder_resolution <= 0.0) return q;
    return Joints((q.array() / tracker.encoder_resolution).round() * tracker.encoder_resolution);
  };

  auto clear_of_table = [&](const Joints& q) {
    return hw::TableClearance(arm, q) >= options.table_clearance;
  };
  auto draw_goal = [&](bool in_volume, Joints* goal) {
    for (int k = 0; k < options.max_goal_draws; ++k) {
      Joints q;
      for (int i = 0; i < 6; ++i) q[i] = lo[i] + unit(rng) * (hi[i] - lo[i]);
      const bool ok_volume = !in_volume || InBabbleVolume(cell, options.volume, arm.TcpInWorld(q),
                                                          arm.ToolAxisInWorld(q));
      if (ok_volume && clear_of_table(q)) {
        *goal = q;
        return true;
      }
      ++summary.goals_rejected;
    }
    return false;
  };
  // The path is safe when every configuration on it, at <= 1 deg of joint motion per step, is.
  auto path_clear = [&](const Joints& a, const Joints& b) {
    const double max_step = M_PI / 180.0;
    const int steps =
        std::max(1, static_cast<int>(std::ceil((b - a).cwiseAbs().maxCoeff() / max_step)));
    for (int s = 1; s <= steps; ++s) {
      if (!clear_of_table(a + (b - a) * (static_cast<double>(s) / steps))) return false;
    }
    return true;
  };

  Joints current = arm.description.home;
  if (!clear_of_table(current)) {
    summary.status = BabbleStatus::kInvalidOptions;
    summary.message = "the home configuration of " + arm.name() + " touches the table";
    return summary;
  }
  std::vector<double> rows;  // t, q(6), tcp(3), flange(3)
  rows.reserve(static_cast<std::size_t>(options.samples) * 13);
  const double dt = 1.0 / options.sample_rate;
  double clock = 0.0;       // time of the next sample
  double move_start = 0.0;  // start time of the current move
  summary.tcp_min.setConstant(INFINITY);
  summary.tcp_max.setConstant(-INFINITY);

  io::Progress progress("babble " + arm.name(), options.samples);
  const bool show = options.show_progress;
  while (summary.samples < options.samples) {
    Joints goal;
    const bool in_volume = unit(rng) < options.goal_in_volume_share;
    if (!draw_goal(in_volume, &goal)) {
      summary.status = BabbleStatus::kVolumeUnreachable;
      summary.message = "no goal configuration with the TCP in the babbling volume found in " +
                        std::to_string(options.max_goal_draws) + " draws";
      return summary;
    }
    if (!path_clear(current, goal)) {
      ++summary.paths_rejected;
      continue;
    }
    const SyncedMove move(current, goal, vmax, amax);
    ++summary.moves;
    const double move_end = move_start + move.duration;
    for (; clock <= move_end && summary.samples < options.samples; clock += dt) {
      const Joints q = move.At(clock - move_start);
      ++summary.samples_seen;
      const Eigen::Vector3d tcp = arm.TcpInWorld(q);
      if (!InBabbleVolume(cell, options.volume, tcp, arm.ToolAxisInWorld(q))) continue;
      if (tracker.lost_share > 0.0 && unit(noise_rng) < tracker.lost_share) {
        ++summary.samples_lost;
        continue;
      }
      const hw::RobotModel::EndPoints truth = built.EndPointsInWorld(q);
      const Eigen::Vector3d tcp_recorded = measure(truth.tcp);
      const Eigen::Vector3d flange = measure(truth.flange);
      const Joints q_recorded = encoder(q);
      rows.push_back(clock);
      for (int k = 0; k < 6; ++k) rows.push_back(q_recorded[k]);
      for (int k = 0; k < 3; ++k) rows.push_back(tcp_recorded[k]);
      for (int k = 0; k < 3; ++k) rows.push_back(flange[k]);
      summary.tcp_min = summary.tcp_min.cwiseMin(tcp);
      summary.tcp_max = summary.tcp_max.cwiseMax(tcp);
      ++summary.samples;
      if (show) progress.Update(summary.samples);
    }
    current = goal;
    move_start = move_end;
  }
  if (show) progress.Finish();
  summary.simulated_time = move_start;

  const int n = summary.samples;
  log->Resize(n);
  for (int i = 0; i < n; ++i) {
    const double* r = rows.data() + static_cast<std::size_t>(i) * 13;
    log->t[i] = r[0];
    for (int k = 0; k < 6; ++k) log->q(i, k) = r[1 + k];
    for (int k = 0; k < 3; ++k) log->tcp(i, k) = r[7 + k];
    for (int k = 0; k < 3; ++k) log->flange(i, k) = r[10 + k];
  }
  summary.status = BabbleStatus::kSuccess;
  summary.wall_time =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return summary;
}

}  // namespace bodyspace::datasets
