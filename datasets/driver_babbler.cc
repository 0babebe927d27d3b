#include "datasets/driver_babbler.h"

#include <chrono>
#include <cmath>
#include <random>
#include <sstream>

#include "hw/geometry.h"
#include "hw/reachability.h"
#include "io/progress.h"

namespace bodyspace::datasets {

using hw::Joints;

bool DriverBabbleOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& what) {
    if (error != nullptr) *error = what;
    return false;
  };
  if (!(max_speed_override > 0.0 && max_speed_override <= 1.0)) {
    return fail("max_speed_override: must be in (0, 1]");
  }
  if (!(keep_out_margin >= 0.0)) return fail("keep_out_margin: must be >= 0 m");
  if (!(other_arm_margin >= 0.0)) return fail("other_arm_margin: must be >= 0 m");
  if (!(goal_tolerance > 0.0 && goal_tolerance < 0.1)) {
    return fail("goal_tolerance: must be in (0, 0.1) rad");
  }
  if (!(settle_time > 0.0)) return fail("settle_time: must be > 0 s");
  if (dry_run && dry_run_out == nullptr) return fail("dry_run: needs a stream to print to");
  return true;
}

namespace {

// The other arms, parked at home, as capsules in the world.
std::vector<hw::Capsule> OtherArms(const hw::Cell& cell, const hw::Arm& arm) {
  std::vector<hw::Capsule> out;
  for (const hw::Arm& other : cell.arms()) {
    if (other.name() == arm.name()) continue;
    for (const hw::Capsule& c : other.CapsulesInWorld(other.home())) out.push_back(c);
  }
  return out;
}

std::string ConfigurationProblem(const hw::Cell& cell, const hw::Arm& arm,
                                 const BabbleOptions& babble, const DriverBabbleOptions& o,
                                 const std::vector<hw::Capsule>& others, const Joints& q) {
  std::ostringstream s;
  for (int i = 0; i < 6; ++i) {
    if (!(q[i] >= arm.model.lower()[i] && q[i] <= arm.model.upper()[i])) {
      s << "j" << i + 1 << " = " << q[i] << " rad outside the joint limits ["
        << arm.model.lower()[i] << ", " << arm.model.upper()[i] << "]";
      return s.str();
    }
  }
  const double table = hw::TableClearance(arm, q);
  if (table < babble.table_clearance) {
    s << "a link is " << table << " m from the table (needs " << babble.table_clearance << ")";
    return s.str();
  }
  const std::vector<hw::Capsule> links = arm.CapsulesInWorld(q);
  for (const io::KeepOutBox& box : cell.description().keep_out) {
    const hw::Box b{box.min, box.max};
    for (const hw::Capsule& c : links) {
      if (hw::CapsuleBoxDistance(c, b) < o.keep_out_margin) {
        return "a link enters keep-out box \"" + box.name + "\" (margin " +
               std::to_string(o.keep_out_margin) + " m)";
      }
    }
  }
  for (const hw::Capsule& other : others) {
    for (const hw::Capsule& c : links) {
      if (hw::CapsuleDistance(c, other) < o.other_arm_margin) {
        return "a link comes within " + std::to_string(o.other_arm_margin) +
               " m of another arm at its home";
      }
    }
  }
  return "";
}

std::string Format(const Joints& q) {
  std::ostringstream s;
  s.precision(6);
  s << "[";
  for (int i = 0; i < 6; ++i) s << (i ? ", " : "") << q[i];
  s << "]";
  return s.str();
}

}  // namespace

std::string UnsafeReason(const hw::Cell& cell, const hw::Arm& arm, const BabbleOptions& babble,
                         const DriverBabbleOptions& options, const Joints& q) {
  return ConfigurationProblem(cell, arm, babble, options, OtherArms(cell, arm), q);
}

BabbleSummary RunDriverBabble(const hw::Cell& cell, const BabbleOptions& babble,
                              const DriverBabbleOptions& options, hw::ArmDriver* driver,
                              io::BabbleLog* log, DriverBabbleRecord* record) {
  const auto wall_start = std::chrono::steady_clock::now();
  BabbleSummary summary;
  summary.arm = babble.arm;
  summary.driver = driver->Describe();
  log->Resize(0);
  if (record != nullptr) record->host_time.clear();
  std::string error;
  if (!babble.IsValid(&error) || !options.IsValid(&error)) {
    summary.status = BabbleStatus::kInvalidOptions;
    summary.message = error;
    return summary;
  }
  if (cell.ArmIndex(babble.arm) < 0) {
    summary.status = BabbleStatus::kInvalidOptions;
    summary.message = "no arm \"" + babble.arm + "\" in the cell";
    return summary;
  }
  const hw::Arm& arm = cell.arm(babble.arm);
  const BabbleOptions& b = babble;
  summary.speed_override = std::min(b.speed_override, options.max_speed_override);
  const Joints vmax = arm.model.max_velocity() * summary.speed_override;
  const std::vector<hw::Capsule> others = OtherArms(cell, arm);
  auto problem = [&](const Joints& q) {
    return ConfigurationProblem(cell, arm, b, options, others, q);
  };

  std::vector<double> rows;  // t, q(6), tcp(3), flange(3)
  std::vector<double> host_times;
  summary.tcp_min.setConstant(INFINITY);
  summary.tcp_max.setConstant(-INFINITY);
  // Fills the log from the rows and finishes the summary; every exit goes through here.
  auto finish = [&](BabbleStatus status, const std::string& message) {
    summary.status = status;
    summary.message = message;
    if (status != BabbleStatus::kSuccess) driver->Stop();  // best effort: the link may be gone
    const int n = static_cast<int>(rows.size() / 13);
    log->Resize(n);
    for (int i = 0; i < n; ++i) {
      const double* r = rows.data() + static_cast<std::size_t>(i) * 13;
      log->t[i] = r[0];
      for (int k = 0; k < 6; ++k) log->q(i, k) = r[1 + k];
      for (int k = 0; k < 3; ++k) log->tcp(i, k) = r[7 + k];
      for (int k = 0; k < 3; ++k) log->flange(i, k) = r[10 + k];
    }
    if (record != nullptr) record->host_time = host_times;
    if (n == 0) summary.tcp_min = summary.tcp_max = Eigen::Vector3d::Zero();
    if (n > 0 && summary.simulated_time == 0.0) summary.simulated_time = log->t[n - 1];
    summary.wall_time =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
    return summary;
  };
  auto failed = [&](const hw::DriverResult& r) {
    summary.driver_status = hw::ToString(r.status);
    return finish(BabbleStatus::kDriverFailed, r.message);
  };

  hw::DriverResult r = driver->Connect();
  if (!r.ok()) return failed(r);
  hw::JointState state;
  r = driver->ReadJointState(&state);
  if (!r.ok()) return failed(r);
  const std::string start_problem = problem(state.q);
  if (!start_problem.empty()) {
    return finish(BabbleStatus::kUnsafeStart,
                  "the arm stands at " + Format(state.q) + ": " + start_problem +
                      "; jog it to a safe configuration (e.g. home) first");
  }
  const double t0 = state.time;
  double last_t = -INFINITY;
  double next_sample = 0.0;
  const double dt = 1.0 / b.sample_rate;
  // The same seeds as the simulated babbling draw the same goal candidates.
  std::mt19937_64 rng(b.seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const Joints lo = arm.work_lower(), hi = arm.work_upper();
  // Records the state when it falls on the sampling grid and lies in the babbling volume.
  auto consider = [&](const hw::JointState& s) {
    const double t = s.time - t0;
    if (t < next_sample || t <= last_t) return;
    next_sample = std::floor(t / dt) * dt + dt;
    ++summary.samples_seen;
    const Eigen::Vector3d tcp = arm.TcpInWorld(s.q);
    if (!InBabbleVolume(cell, b.volume, tcp, arm.ToolAxisInWorld(s.q))) return;
    const Eigen::Vector3d flange = arm.FlangeInWorld(s.q);
    rows.push_back(t);
    for (int k = 0; k < 6; ++k) rows.push_back(s.q[k]);
    for (int k = 0; k < 3; ++k) rows.push_back(tcp[k]);
    for (int k = 0; k < 3; ++k) rows.push_back(flange[k]);
    host_times.push_back(s.host_time);
    last_t = t;
    summary.tcp_min = summary.tcp_min.cwiseMin(tcp);
    summary.tcp_max = summary.tcp_max.cwiseMax(tcp);
    ++summary.samples;
  };
  consider(state);

  io::Progress progress("babble " + arm.name() + " via " + driver->Describe(), b.samples);
  Joints current = state.q;
  int blocked_paths = 0;  // consecutive goals whose path was unsafe
  while (summary.samples < b.samples) {
    Joints goal;
    bool found = false;
    const bool in_volume = unit(rng) < b.goal_in_volume_share;
    for (int k = 0; k < b.max_goal_draws && !found; ++k) {
      for (int i = 0; i < 6; ++i) goal[i] = lo[i] + unit(rng) * (hi[i] - lo[i]);
      found = (!in_volume ||
               InBabbleVolume(cell, b.volume, arm.TcpInWorld(goal), arm.ToolAxisInWorld(goal))) &&
              problem(goal).empty();
      if (!found) ++summary.goals_rejected;
    }
    if (!found) {
      return finish(
          BabbleStatus::kVolumeUnreachable,
          "no safe goal configuration found in " + std::to_string(b.max_goal_draws) + " draws");
    }
    // The controller moves in a joint-space straight line; all of it must be safe.
    const int steps = std::max(
        1, static_cast<int>(std::ceil((goal - current).cwiseAbs().maxCoeff() / (M_PI / 180.0))));
    bool path_ok = true;
    for (int s = 1; s < steps && path_ok; ++s) {
      path_ok = problem(current + (goal - current) * (static_cast<double>(s) / steps)).empty();
    }
    if (!path_ok) {
      ++summary.paths_rejected;
      // From some starts no straight path is safe (an arm wedged beside a keep-out box).
      if (++blocked_paths >= b.max_goal_draws) {
        return finish(BabbleStatus::kVolumeUnreachable,
                      "no safe straight joint path from " + Format(current) + " in " +
                          std::to_string(blocked_paths) + " goals; jog the arm elsewhere");
      }
      continue;
    }
    blocked_paths = 0;
    hw::TrajectoryPoint point;
    point.q = goal;
    point.velocity = summary.speed_override;
    point.duration = ((goal - current).cwiseAbs().array() / vmax.array()).maxCoeff();
    ++summary.moves;
    if (options.dry_run) {
      std::ostream& out = *options.dry_run_out;
      out.precision(6);
      out << "JOINT_TRAJ_PT seq=" << summary.points_sent << " q_rad=" << Format(goal)
          << " velocity=" << point.velocity << " duration_s=" << point.duration << "\n";
    }
    r = driver->StreamTrajectory({point});
    if (!r.ok()) return failed(r);
    ++summary.points_sent;
    // Follow the arm to the goal, recording on the way.
    const double move_start = state.time;
    const double deadline = move_start + 2.0 * point.duration + options.settle_time;
    for (;;) {
      r = driver->ReadJointState(&state);
      if (!r.ok()) return failed(r);
      consider(state);
      if (b.show_progress) progress.Update(summary.samples);
      if ((state.q - goal).cwiseAbs().maxCoeff() <= options.goal_tolerance) break;
      if (state.time > deadline) {
        std::ostringstream s;
        s << "the arm did not reach goal " << summary.points_sent << " " << Format(goal)
          << " within " << deadline - move_start << " s (it stands at " << Format(state.q) << ")";
        return finish(BabbleStatus::kGoalNotReached, s.str());
      }
      if (summary.samples >= b.samples) break;
    }
    current = state.q;
  }
  if (b.show_progress) progress.Finish();
  summary.simulated_time = state.time - t0;
  driver->Stop();
  std::ostringstream capped;
  if (summary.speed_override < b.speed_override) {
    capped << "speed override capped at " << options.max_speed_override;
  }
  return finish(BabbleStatus::kSuccess, capped.str());
}

}  // namespace bodyspace::datasets
