#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "hw/reachability.h"
#include "hw/sim_internal.h"

namespace bodyspace::hw::sim_internal {
namespace {

using io::SimViolation;
using io::StepType;
using io::ViolationKind;

constexpr double kInfinity = std::numeric_limits<double>::infinity();
constexpr double kTimeEpsilon = kScheduleTimeEpsilon;

void Bound(PlacedCapsule* c) {
  c->centre = 0.5 * (c->capsule.a + c->capsule.b);
  c->bound = 0.5 * (c->capsule.b - c->capsule.a).norm() + c->capsule.radius;
}

}  // namespace

std::string Fixed(double v, int decimals) {
  std::ostringstream s;
  s.setf(std::ios::fixed);
  s.precision(decimals);
  s << v;
  return s.str();
}

std::vector<double> TimeGrid(const std::vector<Track>& tracks, const ExecutedSchedule& schedule,
                             double max_joint_step) {
  std::vector<double> grid = {0.0, schedule.makespan};
  for (const Track& tr : tracks) grid.insert(grid.end(), tr.t.begin(), tr.t.end());
  for (const auto& arm_steps : schedule.steps) {
    for (const ExecutedStep& e : arm_steps) {
      grid.push_back(e.start);
      grid.push_back(e.end);
    }
  }
  SortUniqueTimes(&grid);
  // Refine where an arm moves more than max_joint_step between grid points (a program sampled
  // at 1 deg needs nothing here unless options ask for finer steps).
  const std::size_t num_arms = tracks.size();
  std::vector<double> fine;
  fine.reserve(grid.size());
  std::vector<Track> probe = tracks;  // own cursors
  std::vector<Joints> previous(num_arms), now(num_arms);
  for (std::size_t a = 0; a < num_arms; ++a) previous[a] = probe[a].At(grid.front());
  fine.push_back(grid.front());
  for (std::size_t i = 1; i < grid.size(); ++i) {
    double largest = 0.0;
    for (std::size_t a = 0; a < num_arms; ++a) {
      now[a] = probe[a].At(grid[i]);
      largest = std::max(largest, (now[a] - previous[a]).cwiseAbs().maxCoeff());
    }
    const int pieces = static_cast<int>(std::ceil(largest / max_joint_step - 1e-6));
    for (int p = 1; p < pieces; ++p) {
      fine.push_back(grid[i - 1] + (grid[i] - grid[i - 1]) * p / pieces);
    }
    fine.push_back(grid[i]);
    std::swap(previous, now);
  }
  return fine;
}

void EpisodeRecorder::Offend(const std::string& key, double t, double distance,
                             SimViolation proto) {
  seen_.insert(key);
  auto it = open_.find(key);
  if (it != open_.end()) {
    SimViolation& v = (*out_)[it->second];
    v.end_time = t;
    if (distance < *v.distance) {
      v.distance = distance;
      v.worst_time = t;
    }
    return;
  }
  proto.time = proto.end_time = proto.worst_time = t;
  proto.distance = distance;
  open_[key] = out_->size();
  out_->push_back(std::move(proto));
}

void EpisodeRecorder::EndSample() {
  for (auto it = open_.begin(); it != open_.end();) {
    it = seen_.count(it->first) ? std::next(it) : open_.erase(it);
  }
  seen_.clear();
}

void EpisodeRecorder::Extend(double t) {
  for (auto& [key, index] : open_) (*out_)[index].end_time = t;
}

GridWalk::GridWalk(const Cell& cell, const io::Program& program, const ExecutedSchedule& schedule,
                   const std::vector<Track>& tracks, const SimOptions& options, World* world,
                   SimulationSummary* summary)
    : cell_(cell),
      program_(program),
      schedule_(schedule),
      options_(options),
      world_(*world),
      summary_(*summary),
      report_(summary->report),
      num_arms_(static_cast<int>(tracks.size())),
      table_(TableBox(cell.tray())),
      tracks_(tracks),
      episodes_(&summary->report.violations),
      placed_(num_arms_),
      part_names_(num_arms_),
      last_q_(num_arms_),
      evaluated_once_(num_arms_, false),
      step_cursor_(num_arms_, 0),
      path_length_(num_arms_, 0.0),
      last_tcp_(num_arms_, Eigen::Vector3d::Zero()),
      have_tcp_(num_arms_, false),
      stand_inserted_(world->objects().size()) {
  summary_.trace_arms.resize(num_arms_);
  summary_.trace_times.resize(num_arms_);
  summary_.tcp_traces.resize(num_arms_);
  for (int a = 0; a < num_arms_; ++a) summary_.trace_arms[a] = ArmName(a);
}

void GridWalk::Run(const std::vector<double>& grid, const std::vector<Event>& events) {
  io::SimClearance& arm_min = report_.min_arm_clearance;
  io::SimClearance& object_min = report_.min_object_clearance;
  arm_min.distance = object_min.distance = kInfinity;
  std::size_t next_event = 0;
  std::vector<Joints> q(num_arms_);
  for (std::size_t gi = 0; gi < grid.size(); ++gi) {
    const double t = grid[gi];
    // World events at or before t (grasps and releases happen while the arm is still).
    bool world_changed = gi == 0;
    while (next_event < events.size() && events[next_event].time <= t + kTimeEpsilon) {
      Apply(events[next_event++]);
      world_changed = true;
    }
    // Configurations; skip the sample when nothing moved.
    bool moved = world_changed;
    for (int a = 0; a < num_arms_; ++a) {
      q[a] = tracks_[a].At(t);
      if (!evaluated_once_[a] || q[a] != last_q_[a]) moved = true;
    }
    if (!moved) {
      episodes_.Extend(t);
      continue;
    }
    ++report_.samples;
    for (int a = 0; a < num_arms_; ++a) {
      const bool recompute = !evaluated_once_[a] || q[a] != last_q_[a] || world_changed;
      last_q_[a] = q[a];
      evaluated_once_[a] = true;
      if (recompute) Place(a, q[a], t);
    }
    CheckArmPairs(t);
    CheckTableAndObjects(t);
    episodes_.EndSample();
  }
  summary_.distance_queries = queries_;
  if (!arm_min.measured) arm_min = io::SimClearance{};
  if (!object_min.measured) object_min = io::SimClearance{};
}

void GridWalk::Apply(const Event& ev) {
  const Track& tr = tracks_[ev.track];
  const io::ArmProgram& ap = program_.arms[tr.program_arm];
  const io::ProgramStep& s = ap.steps[ev.step];
  const Joints q = tracks_[ev.track].At(ev.time);
  const Arm& arm = cell_.true_arms()[ev.track];
  const Eigen::Isometry3d tcp(arm.world_from_base * arm.model.BaseFromTcp(q));
  const ExecutedStep& ex = schedule_.steps[tr.program_arm][ev.step];
  const bool grasp = s.type == StepType::kGrasp;
  WorldAction result;
  if (ex.end - ex.start < options_.min_gripper_time - 1e-9) {
    result.message = std::string(grasp ? "the grasp" : "the release") + " lasts " +
                     Secs(ex.end - ex.start) + ", the gripper needs " +
                     Secs(options_.min_gripper_time);
  } else if (grasp) {
    result = world_.Grasp(ev.track, s.object, tcp);
  } else {
    result = world_.Release(ev.track, s.object, s.hole.value_or(""), tcp);
    if (result.ok && s.hole) {
      const int h = world_.FindHole(*s.hole);
      stand_inserted_[world_.holes()[h].stand].push_back(s.object + " -> " + *s.hole);
    }
  }
  const std::string what =
      grasp ? "grasp of " + s.object
            : "release of " + s.object + (s.hole ? " into " + *s.hole : " onto the tray");
  if (!result.ok) {
    SimViolation v;
    v.kind = grasp ? ViolationKind::kGrasp : ViolationKind::kRelease;
    v.time = v.end_time = v.worst_time = ex.start;
    v.arms = {ap.name};
    v.links = {"object:" + s.object};
    v.step = ev.step;
    if (result.limit > 0) {
      v.distance = result.error;
      v.limit = result.limit;
    }
    v.where = tcp.translation();
    v.message = At(ex.start) + ": " + ap.name + " step " + std::to_string(ev.step) + ", " + what +
                " fails: " + result.message;
    report_.violations.push_back(v);
    failed_steps_.insert({tr.program_arm, ev.step});
  }
  const double stated = (s.tcp - tcp.translation()).norm();
  if (stated > options_.stated_tcp_tolerance) {
    report_.warnings.push_back(ap.name + " step " + std::to_string(ev.step) + " (" + what +
                               "): the stated TCP is " + Mm(stated) + " from the true TCP");
  }
}

void GridWalk::Place(int a, const Joints& q, double t) {
  const Arm& arm = cell_.true_arms()[a];
  arm.model.ForwardKinematics(q, &frames_);
  const Eigen::Isometry3d tcp = arm.world_from_base * frames_[RobotModel::kTcpFrame];
  world_.MoveHeld(a, tcp);
  auto& caps = placed_[a];
  caps.clear();
  const auto& link_caps = arm.model.capsules();
  for (int c = 0; c < static_cast<int>(link_caps.size()); ++c) {
    const Capsule local = arm.model.CapsuleAt(c, frames_);
    PlacedCapsule p;
    p.capsule = Capsule{arm.world_from_base * local.a, arm.world_from_base * local.b, local.radius};
    p.name = &link_caps[c].name;
    Bound(&p);
    caps.push_back(p);
  }
  const int held = world_.HeldBy(a);
  if (held >= 0) {
    part_names_[a] = "part:" + world_.objects()[held].id;
    PlacedCapsule p;
    p.capsule = world_.PartCapsule(held);
    p.name = &part_names_[a];
    p.part = true;
    Bound(&p);
    caps.push_back(p);
  }
  if (have_tcp_[a]) path_length_[a] += (tcp.translation() - last_tcp_[a]).norm();
  last_tcp_[a] = tcp.translation();
  have_tcp_[a] = true;
  if (options_.record_traces) {
    summary_.trace_times[a].push_back(t);
    summary_.tcp_traces[a].push_back(tcp.translation());
  }
}

int GridWalk::parts_inserted() const {
  int n = 0;
  for (const auto& inserted : stand_inserted_) n += static_cast<int>(inserted.size());
  return n;
}

std::optional<int> GridWalk::StepAt(int a, double t) {
  const Track& tr = tracks_[a];
  if (tr.program_arm < 0) return std::nullopt;
  const auto& ex = schedule_.steps[tr.program_arm];
  if (ex.empty()) return std::nullopt;
  std::size_t& c = step_cursor_[a];
  // A step runs over (start, end]: a sample at a boundary belongs to the step ending there
  // (the configuration a move arrives at is that move's doing).
  while (c + 1 < ex.size() && ex[c].end < t - kTimeEpsilon) ++c;
  return ex[c].index;
}

}  // namespace bodyspace::hw::sim_internal
