#include "plan/event_driven_planner.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <deque>
#include <limits>
#include <sstream>

#include "hw/world.h"
#include "io/error.h"
#include "io/stable_sort.h"
#include "io/statistics.h"
#include "learn/space_objects.h"
#include "plan/cycle_schedule.h"
#include "plan/jaw_clearance.h"
#include "plan/own_optimum.h"
#include "plan/schedule_search.h"

namespace bodyspace::plan {
namespace {

using Clock = std::chrono::steady_clock;

std::string Mm(double metres) {
  std::ostringstream s;
  s.precision(3);
  s << metres * 1e3 << " mm";
  return s.str();
}

// PMP's relaxation leaves a joint path of small steps with kinks of a fraction of a milliradian
// (the closed loop's corrections, the step clamp, the wrist's rest field); timed as it is,
// every kink is a change of direction the arm must brake for, and a 10 cm descent took 9 s.
// Douglas-Peucker in joint space drops the samples within `tolerance` (rad, on every joint) of
// the chord between the ones kept, so the timing sees the path's shape, not its noise; the
// ends are kept exactly (the final one is where the tool sensor said the target is).
std::vector<hw::Joints> SimplifyJointPath(const std::vector<hw::Joints>& path, double tolerance) {
  if (path.size() <= 2) return path;
  std::vector<char> keep(path.size(), 0);
  keep.front() = keep.back() = 1;
  std::vector<std::pair<std::size_t, std::size_t>> stack = {{0, path.size() - 1}};
  while (!stack.empty()) {
    const auto [i, j] = stack.back();
    stack.pop_back();
    const hw::Joints chord = path[j] - path[i];
    const double length2 = chord.squaredNorm();
    double worst = 0.0;
    std::size_t at = i;
    for (std::size_t k = i + 1; k < j; ++k) {
      const hw::Joints rel = path[k] - path[i];
      const double t = length2 > 0.0 ? std::clamp(rel.dot(chord) / length2, 0.0, 1.0) : 0.0;
      const double d = (rel - t * chord).cwiseAbs().maxCoeff();
      if (d > worst) worst = d, at = k;
    }
    if (worst > tolerance) {
      keep[at] = 1;
      stack.push_back({i, at});
      stack.push_back({at, j});
    }
  }
  std::vector<hw::Joints> out;
  for (std::size_t k = 0; k < path.size(); ++k) {
    if (keep[k]) out.push_back(path[k]);
  }
  return out;
}

// A step of a sub-task as the program builder takes it.
struct Action {
  io::StepType type = io::StepType::kMove;
  std::vector<hw::Joints> path;  // kMove: waypoints after where the arm stands
  Eigen::Vector3d tcp = Eigen::Vector3d::Zero();
};

// A sub-task as planned, before it is placed in time.
struct Cycle {
  std::vector<Action> actions;
  std::vector<double> ends;  // s from the cycle's start, per action
  double duration = 0.0;
  PredictedMotion predicted;
  std::vector<Eigen::Vector3d> anticipated_tcp;
  Eigen::Vector3d grasp_tcp = Eigen::Vector3d::Zero();
  Eigen::Vector3d release_tcp = Eigen::Vector3d::Zero();
  // Where the part's grasp point ends up after the release (world, m), as the tool sensor sees
  // the gripper open.
  Eigen::Vector3d part_grasp_after = Eigen::Vector3d::Zero();
};

struct Part {
  std::string id;
  const io::ObjectKind* kind = nullptr;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // base centre on the tray
  bool on_tray = true;
  bool claimed = false;  // a planned sub-task takes it
  bool placed = false;   // planned into a hole
  int version = 0;       // bumped when the part is moved (reach caches)
  // Available only after this step of this arm (a relocation's release).
  int after_arm = -1;
  int after_step = -1;
  double after_time = 0.0;
  bool relocated = false;
  std::string last_failure;  // the simulator's or the planner's last word on it
};

// What a reach near a part or in a hole needs beyond the planner's own tolerances (0: those).
struct ReachPrecision {
  double tolerance = 0.0;       // m, of the point below
  double axis_tolerance = 0.0;  // rad, the gripper axis from vertical
  double lever = 0.0;           // m down the tool's axis from the TCP: the point that must be on
                                // the target's vertical (0: the TCP itself)
};

struct Hole {
  io::HoleInWorld geometry;
  std::string accepts;
  int stand = -1;
  bool taken = false;          // filled in the scene or claimed by a planned sub-task
  std::vector<double> reward;  // per arm, its reward field at the hole's top
};

struct Stand {
  std::string id;
  std::string accepts;
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  std::vector<int> holes;
  std::vector<double> reward;  // per arm, its reward field at the centre
  int Taken(const std::vector<Hole>& all) const {
    int n = 0;
    for (int h : holes) n += all[h].taken ? 1 : 0;
    return n;
  }
};

// A planned sub-task in time, for the collision checks of later ones.
struct Placed {
  int arm = -1;
  double t_start = 0.0;
  double t_end = 0.0;
  int first_step = 0;
  int last_step = 0;
  const PredictedMotion* predicted = nullptr;
};

struct ReachEntry {
  bool ok = false;
  std::string why;
  double height = 0.0;  // m, of the approach point `above` over the point
  double miss = 0.0;    // m, how far the failing reach stayed from its target
  ReachResult above, at;
};

// The phases of the cycles the sessions of one problem planned (s), by "<arm>:<part>",
// "<arm>:<hole>" and "<arm>:<part>><hole>": what the look-ahead's model takes instead of its
// estimates, since they are the cycles the arms will run.
struct MeasuredPhase {
  double duration = 0.0;
  std::vector<Eigen::Vector3d> motion;  // as CycleModel::Phase::motion
};
struct MeasuredPhases {
  std::map<std::string, MeasuredPhase> to_part, at_part, transit, in_hole, home;
};

class Session {
 public:
  // `reach_cache`: reaches from home by target, shared by the sessions of one problem (the
  // reward field's plan and the look-ahead's ask for the same ones).
  Session(const PlanningSpace& space, const AssemblyPlannerOptions& options,
          const AssemblyProblem& problem, std::map<std::string, ReachEntry>* reach_cache,
          MeasuredPhases* measured)
      : space_(space),
        options_(options),
        problem_(problem),
        checker_(options.motion),
        activity_(options.activity),
        builder_(space.cell(), problem.scene, options.timing),
        reach_cache_(*reach_cache),
        measured_(*measured) {
    const int n = space.num_arms();
    for (int a = 0; a < n; ++a) {
      const hw::Arm& arm = space.arm(a);
      reachers_.emplace_back(space.models(a).body, arm.work_lower(), arm.work_upper(), options.pmp);
      bodies_.emplace_back(space.models(a).body);
    }
    shared_.resize(n);
    for (int a = 0; a < n; ++a) {
      for (int b = 0; b < n; ++b) {
        shared_[a].push_back(a == b
                                 ? learn::SharedWorkspace{}
                                 : learn::FindSharedWorkspace(space.models(a).map,
                                                              space.models(b).map, options.shared));
      }
    }
    const io::Catalogue& catalogue = space.cell().catalogue();
    for (const io::SceneObject& o : problem.scene.objects) {
      const io::ObjectKind& kind = catalogue.Get(o.kind);
      if (kind.IsStand()) {
        Stand s;
        s.id = o.id;
        s.accepts = kind.accepts;
        s.centre = o.position + Eigen::Vector3d(0, 0, kind.height);
        for (const io::HoleInWorld& h : io::HolesOf(o, kind)) {
          Hole hole;
          hole.geometry = h;
          hole.accepts = kind.accepts;
          hole.stand = static_cast<int>(stands_.size());
          hole.taken = h.filled;
          s.holes.push_back(static_cast<int>(holes_.size()));
          holes_.push_back(hole);
        }
        stands_.push_back(s);
      } else {
        Part p;
        p.id = o.id;
        p.kind = &kind;
        p.position = o.position;
        parts_.push_back(p);
      }
    }
    // The fields are fixed for the session and every hole ranking asks for them: looked up
    // once (a best-matching unit is a search over the whole map).
    for (int a = 0; a < n; ++a) {
      const learn::RewardField& reward = space.models(a).reward;
      const learn::SpaceMap& map = space.models(a).map;
      for (Hole& h : holes_) h.reward.push_back(reward.At(map, h.geometry.top));
      for (Stand& st : stands_) st.reward.push_back(reward.At(map, st.centre));
    }
  }

  PlanResult Run() {
    const auto start = Clock::now();
    PlanResult result;
    const int n = space_.num_arms();
    std::vector<char> idle(n, 0);
    int sub_tasks = 0;
    while (sub_tasks < options_.max_sub_tasks) {
      int a = -1;
      for (int k = 0; k < n; ++k) {
        if (idle[k]) continue;
        if (a < 0 || builder_.Now(Name(k)) < builder_.Now(Name(a))) a = k;
      }
      if (a < 0) {
        // Every arm left its last parts for holes that would spoil a stand another arm could
        // complete; when no arm moves any more, those holes are better than none.
        if (spoiling_allowed_) break;
        spoiling_allowed_ = true;
        std::fill(idle.begin(), idle.end(), 0);
        continue;
      }
      if (!DecideAndCommit(a, &result)) {
        idle[a] = 1;  // until another arm changes the world
        continue;
      }
      ++sub_tasks;
      std::fill(idle.begin(), idle.end(), 0);
    }
    result.program = builder_.Build();
    for (const Part& p : parts_) {
      if (!p.placed) result.unplaced.push_back({p.id, WhyNot(p)});
    }
    result.CountSubTasks();
    result.makespan = result.program.Makespan();
    result.reaches = reaches_;
    bool free_hole = false;
    for (const Hole& h : holes_) free_hole = free_hole || !h.taken;
    result.SetStatusFromOutcome(free_hole);
    for (const Stand& st : stands_) {
      result.completed += st.Taken(holes_) == static_cast<int>(st.holes.size()) ? 1 : 0;
    }
    std::ostringstream m;
    m << result.insertions << " insertions, " << result.relocations << " relocations, "
      << result.unplaced.size() << " parts left";
    result.message = m.str();
    result.planning_time = std::chrono::duration<double>(Clock::now() - start).count();
    return result;
  }

  // The look-ahead's model of what is left to do (plan/cycle_schedule.h), estimated from the same
  // reaches the cycles are planned from; Calibrate puts in what was planned since. `part_of` /
  // `hole_of` map the model's slots to the session's.
  CycleModel EstimateCycleModel(std::vector<int>* part_of, std::vector<int>* hole_of) {
    CycleModel m;
    const int n = space_.num_arms();
    m.num_arms = n;
    m.threshold = checker_.options().threshold;
    m.time_step = checker_.options().time_step;
    m.serialise_all = options_.serialise_all;
    std::map<std::string, int> kinds;
    auto kind_of = [&](const std::string& k) {
      return kinds.emplace(k, static_cast<int>(kinds.size())).first->second;
    };
    std::map<int, int> stand_of;
    for (int i = 0; i < static_cast<int>(parts_.size()); ++i) {
      const Part& p = parts_[i];
      if (!p.on_tray || p.claimed) continue;
      m.parts.push_back({p.id, kind_of(p.kind->name)});
      part_of->push_back(i);
    }
    for (int h = 0; h < static_cast<int>(holes_.size()); ++h) {
      if (holes_[h].taken) continue;
      const int st = holes_[h].stand;
      if (!stand_of.count(st)) {
        stand_of[st] = static_cast<int>(m.stands.size());
        m.stands.push_back({static_cast<int>(stands_[st].holes.size()), stands_[st].Taken(holes_)});
      }
      m.holes.push_back({holes_[h].geometry.name, kind_of(holes_[h].accepts), stand_of[st]});
      hole_of->push_back(h);
    }
    m.Allocate();
    const io::Catalogue& catalogue = space_.cell().catalogue();
    for (int a = 0; a < n; ++a) {
      const hw::Joints& home = space_.arm(a).home();
      auto time = [&](std::vector<hw::Joints> path) {
        const hw::TrajectoryTimingResult t =
            hw::TimeJointPath(path, space_.arm(a).model, options_.timing);
        return t.ok() ? t.path.duration() : CycleModel::kNever;
      };
      // A vertical move as the program will have it: the descent's samples, simplified as the
      // cycle's are; the way back up takes as long.
      auto vertical = [&](const ReachEntry& e, double tolerance) {
        return time(SimplifyJointPath(e.at.joint_path, tolerance));
      };
      auto footprint = [&](std::initializer_list<hw::Joints> qs) {
        CycleModel::Footprint f;
        for (const hw::Joints& q : qs) {
          const PredictedMotion pm = checker_.Predict(bodies_[a], {0.0}, {q});
          f.push_back(pm.flange.front());
          f.push_back(pm.wrist.front());
        }
        return f;
      };
      std::vector<const ReachEntry*> at_hole(m.holes.size(), nullptr);
      for (std::size_t k = 0; k < m.holes.size(); ++k) {
        const Hole& h = holes_[(*hole_of)[k]];
        const io::ObjectKind& kind = catalogue.Get(h.accepts);
        const Eigen::Vector3d point = hw::InsertionPointOf(h.geometry, kind);
        if (!InSpace(a, point)) continue;
        const ReachEntry& e = ReachPoint(a, point, InsertionPrecision(h, point));
        if (!e.ok) continue;
        at_hole[k] = &e;
        auto& place = m.place[m.PlaceIndex(a, static_cast<int>(k))];
        place[0] = {2.0 * vertical(e, kHolePathTolerance) + options_.gripper_time,
                    footprint({e.above.q, e.at.q}),
                    {}};
        place[1] = {time({e.above.q, home}), footprint({e.above.q}), {}};
      }
      for (std::size_t k = 0; k < m.parts.size(); ++k) {
        const Part& p = parts_[(*part_of)[k]];
        if (problem_.Excluded(Name(a), p.id) || !InSpace(a, GraspPoint(p))) continue;
        const ReachEntry& g = ReachPoint(a, GraspPoint(p), GraspPrecision(p));
        if (!g.ok) continue;
        auto& pick = m.pick[m.PickIndex(a, static_cast<int>(k))];
        pick[0] = {time({home, g.above.q}), footprint({g.above.q}), {}};
        pick[1] = {2.0 * vertical(g, kPathTolerance) + options_.gripper_time,
                   footprint({g.above.q, g.at.q}),
                   {}};
        for (std::size_t j = 0; j < m.holes.size(); ++j) {
          if (at_hole[j] == nullptr || m.holes[j].kind != m.parts[k].kind) continue;
          if (problem_.ExcludedPlacement(Name(a), p.id, m.holes[j].name)) continue;
          const hw::Joints& to = at_hole[j]->above.q;
          m.transit[m.TransitIndex(a, static_cast<int>(k), static_cast<int>(j))] = {
              time({g.above.q, to}), footprint({hw::Joints(0.5 * (g.above.q + to))}), {}};
        }
      }
    }
    return m;
  }

  // The phases of cycles planned before (by any session of the problem) replace the model's
  // estimates; the other estimates are scaled by the median ratio of planned to estimated over
  // the arm's phases of the same kind. The estimates time straight joint lines and the reaches'
  // raw descents; the planned cycles add via points, straightened descents and turned jaws.
  void Calibrate(CycleModel* m) const {
    for (int a = 0; a < space_.num_arms(); ++a) Calibrate(a, m);
    m->Bound();
  }
  void Calibrate(int a, CycleModel* m) const {
    const std::string arm = Name(a) + ":";
    std::vector<std::pair<CycleModel::Phase*, std::string>> kinds[CycleModel::kPhases];
    for (std::size_t k = 0; k < m->parts.size(); ++k) {
      auto& pick = m->pick[m->PickIndex(a, static_cast<int>(k))];
      kinds[0].emplace_back(&pick[0], arm + m->parts[k].id);
      kinds[1].emplace_back(&pick[1], arm + m->parts[k].id);
      for (std::size_t j = 0; j < m->holes.size(); ++j) {
        kinds[2].emplace_back(
            &m->transit[m->TransitIndex(a, static_cast<int>(k), static_cast<int>(j))],
            arm + m->parts[k].id + ">" + m->holes[j].name);
      }
    }
    for (std::size_t j = 0; j < m->holes.size(); ++j) {
      auto& place = m->place[m->PlaceIndex(a, static_cast<int>(j))];
      kinds[3].emplace_back(&place[0], arm + m->holes[j].name);
      kinds[4].emplace_back(&place[1], arm + m->holes[j].name);
    }
    const std::map<std::string, MeasuredPhase>* tables[CycleModel::kPhases] = {
        &measured_.to_part, &measured_.at_part, &measured_.transit, &measured_.in_hole,
        &measured_.home};
    for (int kind = 0; kind < CycleModel::kPhases; ++kind) {
      std::vector<double> ratios;
      for (const auto& [phase, key] : kinds[kind]) {
        const auto it = tables[kind]->find(key);
        if (it != tables[kind]->end() && phase->duration < CycleModel::kNever &&
            phase->duration > 1e-6)
          ratios.push_back(it->second.duration / phase->duration);
      }
      const double ratio = ratios.empty() ? 1.0 : io::Median(ratios);
      for (auto& [phase, key] : kinds[kind]) {
        if (!(phase->duration < CycleModel::kNever)) continue;
        const auto it = tables[kind]->find(key);
        if (it == tables[kind]->end()) {
          phase->duration *= ratio;
        } else {
          phase->duration = it->second.duration;
          phase->motion = it->second.motion;
        }
      }
    }
  }

  // The arms follow `schedule` (of a model built by BuildCycleModel with these maps) before
  // the reward field's rule decides anything.
  void Follow(const CycleSchedule& schedule, const std::vector<int>& part_of,
              const std::vector<int>& hole_of) {
    planned_.assign(space_.num_arms(), {});
    reserved_.assign(parts_.size(), 0);
    for (int a = 0; a < static_cast<int>(schedule.arms.size()); ++a) {
      for (const PlannedCycle& c : schedule.arms[a]) {
        planned_[a].emplace_back(part_of[c.part], hole_of[c.hole]);
        reserved_[part_of[c.part]] = 1;
      }
    }
  }

 private:
  const std::string& Name(int a) const { return space_.arm(a).name(); }

  Eigen::Vector3d GraspPoint(const Part& p) const {
    io::SceneObject o;
    o.position = p.position;
    return hw::GraspPointOf(o, *p.kind);
  }
  Eigen::Vector3d InsertionPoint(const Hole& h, const Part& p) const {
    return hw::InsertionPointOf(h.geometry, *p.kind);
  }
  // What a grasp or an insertion asks of the reaches down to it, from its verification
  // tolerance (narrowed by the belief's error and the object's pose bound): a share of it for
  // the TCP, the rest for how the part hangs (the gripper's tilt over the lever below, the
  // path between the descent's corrections).
  static constexpr double kReachShare = 0.5;
  ReachPrecision GraspPrecision(const Part& p) const {
    ReachPrecision r;
    r.tolerance = NarrowedTolerance(problem_.grasp_tolerances, p.id);
    return r;
  }
  // `tcp_target`: the TCP at the release. The part's axis crosses the hole's opening between
  // its lower end (entering) and the opening's height (released): aiming at the middle of the
  // two halves the offset a tilt makes at either, and the tilt may take the rest of the play
  // there.
  ReachPrecision InsertionPrecision(const Hole& h, const Eigen::Vector3d& tcp_target) const {
    ReachPrecision r;
    const double half_depth = 0.5 * h.geometry.depth;
    r.lever = std::max(0.0, tcp_target.z() - h.geometry.top.z() + half_depth);
    r.tolerance = NarrowedTolerance(problem_.insertion_tolerances, h.geometry.name);
    const auto it = problem_.insertion_tolerances.find(h.geometry.name);
    if (it != problem_.insertion_tolerances.end() && half_depth > 0.0)
      r.axis_tolerance = (1.0 - kReachShare) * it->second / half_depth;
    return r;
  }
  double NarrowedTolerance(const std::map<std::string, double>& tolerances,
                           const std::string& key) const {
    const auto it = tolerances.find(key);
    if (it == tolerances.end()) return 0.0;
    const double t = kReachShare * it->second;
    // The planner's own where it is no wider, so that reach caches are shared.
    return t < options_.pmp.reach_tolerance ? t : 0.0;
  }

  // A reach on the body model, closed by the tool sensor the way that keeps the true path
  // straight, not only its end: the model's bias at the start (predicted minus measured TCP)
  // is added to the target, so the internal simulation's straight line is the true straight
  // line up to how the bias changes along it; what is left at the end is measured and
  // corrected by short further reaches. (PMP's own closed loop corrects the end only: the true
  // path then ends with a detour as large as the model's error, inside a hole.)
  // Moves whose path only has to stay high (`straight` false) use PMP's own closed loop.
  // `precision` narrows the tolerances for a target that needs more (an insertion whose
  // hole's pose bound leaves little of the play) and says which point of the tool's axis must
  // be on the target's vertical.
  std::optional<ReachResult> Reach(int a, const hw::Joints& from, const Eigen::Vector3d& target,
                                   std::string* why, bool straight = false,
                                   const ReachPrecision& precision = {}) {
    ReachProblem problem;
    problem.start = from;
    problem.target = target;
    problem.tcp_offset = space_.arm(a).model.tcp_offset();
    const TcpSensor* sensor = space_.sensor(a);
    ++reaches_;
    if (sensor == nullptr || !straight) {
      ReachResult r = reachers_[a].Reach(problem, sensor);
      if (!r.IsReached()) {
        if (why != nullptr) *why = r.message.empty() ? ToString(r.status) : r.message;
        last_miss_ = r.measured_miss.value_or(r.predicted_miss);
        return std::nullopt;
      }
      return r;
    }
    const Eigen::Vector3d bias = bodies_[a].Outputs(from).head<3>() - sensor->Measure(from).tcp;
    problem.target = target + bias;
    ReachResult r = reachers_[a].Reach(problem);
    const PmpOptions& pmp = reachers_[a].options();
    const double reach_tolerance = precision.tolerance > 0.0
                                       ? std::min(precision.tolerance, pmp.reach_tolerance)
                                       : pmp.reach_tolerance;
    const double axis_tolerance = precision.axis_tolerance > 0.0
                                      ? std::min(precision.axis_tolerance, pmp.axis_tolerance)
                                      : pmp.axis_tolerance;
    for (int round = 0;; ++round) {
      if (r.status == ReachStatus::kInvalid) break;
      const TcpSensor::Reading m = sensor->Measure(r.q);
      const Eigen::Vector3d down = m.Approach();
      const Eigen::Vector3d axis = -down;
      // The point `lever` down the tool's axis is what must be over the target: a tilted
      // gripper puts a carried part's lower end off the TCP's vertical.
      const Eigen::Vector3d miss =
          target - m.tcp + precision.lever * (-Eigen::Vector3d::UnitZ() - down);
      const double axis_error = std::acos(std::clamp(axis.normalized().z(), -1.0, 1.0));
      r.measured_miss = miss.norm();
      r.measured_axis_error = axis_error;
      if (miss.norm() <= reach_tolerance && axis_error <= axis_tolerance) {
        r.status = ReachStatus::kReached;
        return r;
      }
      if (round >= pmp.max_feedback_rounds || miss.norm() > 0.05) break;
      problem.start = r.q;
      problem.target += miss;
      ++reaches_;
      ReachResult more = reachers_[a].Reach(problem);
      if (more.status == ReachStatus::kInvalid) break;
      r.joint_path.insert(r.joint_path.end(), more.joint_path.begin() + 1, more.joint_path.end());
      r.tcp_path.insert(r.tcp_path.end(), more.tcp_path.begin() + 1, more.tcp_path.end());
      r.q = more.q;
      r.predicted_miss = more.predicted_miss;
      r.steps += more.steps;
      ++r.feedback_rounds;
    }
    last_miss_ = r.measured_miss.value_or(r.predicted_miss);
    if (why != nullptr) {
      std::ostringstream s;
      s << "ends " << Mm(r.measured_miss.value_or(r.predicted_miss)) << " from the target";
      if (r.measured_axis_error)
        s << ", gripper " << *r.measured_axis_error * 180 / M_PI << " deg from vertical";
      *why = s.str();
    }
    return std::nullopt;
  }

  // Down to `point` from where the arm stands above it, through a point kPreEntry above it
  // where a carried part is just above a hole's opening, so that the last centimetres (into
  // the hole, around a fuse) are corrected from a measurement taken right there. The path
  // between is pulled onto the target's vertical afterwards (StraightenVertical).
  std::optional<ReachResult> Descend(int a, const hw::Joints& from, const Eigen::Vector3d& point,
                                     std::string* why, const ReachPrecision& precision = {}) {
    auto pre = Reach(a, from, point + Eigen::Vector3d(0, 0, kPreEntry), why, true, precision);
    if (!pre) return std::nullopt;
    auto at = Reach(a, pre->q, point, why, true, precision);
    if (!at) return std::nullopt;
    pre->joint_path.insert(pre->joint_path.end(), at->joint_path.begin() + 1, at->joint_path.end());
    pre->tcp_path.insert(pre->tcp_path.end(), at->tcp_path.begin() + 1, at->tcp_path.end());
    pre->q = at->q;
    pre->measured_miss = at->measured_miss;
    pre->measured_axis_error = at->measured_axis_error;
    pre->steps += at->steps;
    pre->feedback_rounds += at->feedback_rounds;
    return pre;
  }
  // m: the pre-entry point's height above the final one: a 51 mm fuse's bottom 20 mm above a
  // 25 mm deep hole's opening, so that the simulator's capsule around the part (it reaches the
  // part's radius below its base) stays clear of the stand's top until the part is over the
  // hole within tolerance.
  static constexpr double kPreEntry = hw::kMinApproachHeight;
  static constexpr double kReleaseLift = 0.0005;  // m
  // rad on every joint a simplified path may leave the relaxation's: about 0.1 mm at the TCP
  // on the vertical moves (into holes, around fuses), about 10 mm on the transits between
  // approach points, which only have to stay high (the simulator checks what they pass).
  static constexpr double kPathTolerance = 1e-4;
  // Into a hole the play left by the pose bounds may be a few tenths of a millimetre: 1e-4 rad
  // on every joint of a long arm adds up to that between the kept samples.
  static constexpr double kHolePathTolerance = 2e-5;
  static constexpr double kTransitTolerance = 1e-2;
  // m a carried part's bottom must keep above the tray level of its grasp point in transit:
  // tops of fuses in holes stand 66 mm above the tray, the 51 mm fuses on it lower.
  static constexpr double kTransitClearance = 0.075;

  // Transits (home to above a part, above a part to above its target) need not be straight in
  // task space, only high enough: a straight line in joint space between the configurations
  // PMP reached at their ends is the fastest way there (no joint turns back). The body model
  // anticipates where the tool goes on it; the line is taken when the anticipated TCP nowhere
  // sinks more than kLineSag below the lower end (a PMP line between the same points keeps
  // that height), otherwise the PMP path is kept. Returns the line's waypoints after `from`.
  std::optional<std::vector<hw::Joints>> JointLine(int a, const std::vector<hw::Joints>& through) {
    if (!options_.joint_transits || through.size() < 2) return std::nullopt;
    for (std::size_t k = 1; k < through.size(); ++k) {
      const hw::Joints& q0 = through[k - 1];
      const hw::Joints& q1 = through[k];
      const double floor =
          std::min(bodies_[a].Outputs(q0).z(), bodies_[a].Outputs(q1).z()) - kLineSag;
      // About one sample per 0.5 deg of the joint that moves most: the TCP's sag between two
      // samples is then well below a millimetre.
      const int samples =
          std::max(2, static_cast<int>(std::ceil((q1 - q0).cwiseAbs().maxCoeff() / 0.0087)));
      for (int i = 1; i < samples; ++i) {
        const hw::Joints q = q0 + (q1 - q0) * (static_cast<double>(i) / samples);
        if (bodies_[a].Outputs(q).z() < floor) return std::nullopt;
      }
    }
    return std::vector<hw::Joints>(through.begin() + 1, through.end());
  }
  static constexpr double kLineSag = 0.003;  // m

  // The approach heights to try, highest first.
  std::vector<double> ApproachHeights() const {
    std::vector<double> h;
    for (double z = options_.approach_height; z > options_.min_approach_height + 1e-9;
         z -= options_.approach_height_step) {
      h.push_back(z);
    }
    h.push_back(options_.min_approach_height);
    return h;
  }

  // Whether the arm's space map represents `p` at all (its peripersonal space).
  bool InSpace(int a, const Eigen::Vector3d& p, double* distance = nullptr) const {
    double d = 0.0;
    space_.models(a).map.Nearest(p, &d);
    if (distance != nullptr) *distance = d;
    return d <= options_.map_coverage;
  }

  // The arm's anticipation of a vertical approach to `point` from home: above it, then down.
  const ReachEntry& ReachPoint(int a, const Eigen::Vector3d& point,
                               const ReachPrecision& precision = {}) {
    std::ostringstream key;
    key << a << ":" << std::lround(point.x() * 1e5) << ":" << std::lround(point.y() * 1e5) << ":"
        << std::lround(point.z() * 1e5) << ":" << std::lround(precision.tolerance * 1e7) << ":"
        << std::lround(precision.axis_tolerance * 1e6) << ":" << std::lround(precision.lever * 1e5);
    auto it = reach_cache_.find(key.str());
    if (it != reach_cache_.end()) return it->second;
    ReachEntry e;
    double d = 0.0;
    if (!InSpace(a, point, &d)) {
      e.why = "outside its space map (nearest neuron " + Mm(d) + " away)";
      e.miss = d;
    } else {
      std::string why;
      std::optional<ReachResult> above;
      for (double h : ApproachHeights()) {
        above = Reach(a, space_.arm(a).home(), point + Eigen::Vector3d(0, 0, h), &why);
        if (above) {
          e.height = h;
          break;
        }
      }
      if (!above) {
        e.miss = last_miss_;
        e.why = "PMP does not reach above it (" + Mm(options_.min_approach_height) +
                " up or more): " + why;
      } else {
        auto at = Descend(a, above->q, point, &why, precision);
        if (!at) {
          e.miss = last_miss_;
          e.why = "PMP does not reach it: " + why;
        } else {
          e.ok = true;
          e.above = std::move(*above);
          e.at = std::move(*at);
        }
      }
    }
    return reach_cache_.emplace(key.str(), std::move(e)).first->second;
  }

  Eigen::Vector3d Measured(int a, const ReachResult& r) {
    if (space_.sensor(a) != nullptr) return space_.sensor(a)->Measure(r.q).tcp;
    return bodies_[a].Outputs(r.q).head<3>();
  }
  // The TCP as a reach with ReachPrecision::lever sees it: the point `lever` down the tool's
  // axis, raised by `lever` (the TCP itself when the axis is vertical).
  Eigen::Vector3d MeasuredAt(int a, const hw::Joints& q, double lever) {
    ReachResult r;
    r.q = q;
    if (lever <= 0.0 || space_.sensor(a) == nullptr) return Measured(a, r);
    const TcpSensor::Reading m = space_.sensor(a)->Measure(q);
    return m.tcp + lever * (m.Approach() + Eigen::Vector3d::UnitZ());
  }

  // Plans home -> part -> target -> home. `target` is where the part's grasp point is to be
  // at the release. Fails with `why` (and `part_side` telling whether the part was the
  // problem).
  std::optional<Cycle> PlanCycle(int a, const Part& part, const Eigen::Vector3d& target,
                                 int target_hole, std::string* why, bool* part_side) {
    const ReachEntry& g = ReachPoint(a, GraspPoint(part), GraspPrecision(part));
    *part_side = true;
    if (!g.ok) {
      *why = g.why;
      return std::nullopt;
    }
    *part_side = false;
    const Eigen::Vector3d grasp = GraspPoint(part);
    // How the part will hang in the fingers: its grasp point relative to the measured TCP;
    // centring fingers put its axis on the gripper's, so only the height error remains (and
    // the camera's error on the part's position does not travel on into the hole).
    Eigen::Vector3d offset = grasp - Measured(a, g.at);
    if (options_.centring_fingers) offset.head<2>().setZero();
    // Half a millimetre above the floor or the tray: the last correction may overshoot by
    // that much, and the part may press in by only contact_tolerance (0.5 mm).
    const Eigen::Vector3d tcp_target = target - offset + Eigen::Vector3d(0, 0, kReleaseLift);
    std::string w;
    // Straight up with the part (the descent's corrections reversed could press it into the
    // tray) as high as the arm came down, across, down from the highest approach point the
    // arm reaches over the target.
    auto lift = Reach(a, g.at.q, grasp + Eigen::Vector3d(0, 0, g.height), &w, true);
    if (!lift && !g.at.joint_path.empty()) {
      // At the edge of the reach the relaxation from the grasp configuration can stall where
      // the descent did not: back up the way the arm came down. Its first samples undo the
      // descent's last correction (a fraction of a millimetre, within the tray contact
      // tolerance); the simulator judges it.
      lift = g.at;
      std::reverse(lift->joint_path.begin(), lift->joint_path.end());
      lift->q = g.above.q;
    }
    if (!lift) {
      *why = "PMP does not lift the part: " + w;
      return std::nullopt;
    }
    std::optional<ReachResult> above;
    double above_height = 0.0;
    for (double h : ApproachHeights()) {
      above = Reach(a, lift->q, tcp_target + Eigen::Vector3d(0, 0, h), &w);
      above_height = h;
      if (above) break;
    }
    if (!above) {
      *why = "PMP does not reach above the target: " + w;
      return std::nullopt;
    }
    // A transit that starts or ends low would carry the part's bottom through the tops of the
    // fuses standing on the tray or in holes: it goes over a via point halfway, high enough.
    std::optional<ReachResult> via;
    std::optional<hw::Joints> via_q;
    if (std::min(g.height, above_height) < kTransitClearance) {
      const Eigen::Vector3d mid = 0.5 * (grasp + tcp_target);
      for (double h : ApproachHeights()) {
        if (h < kTransitClearance) break;
        via = Reach(a, lift->q, mid + Eigen::Vector3d(0, 0, h), &w);
        if (via) break;
      }
      if (via) {
        auto over = Reach(a, via->q, tcp_target + Eigen::Vector3d(0, 0, above_height), &w);
        if (over) {
          via_q = via->q;
          via->joint_path.insert(via->joint_path.end(), over->joint_path.begin() + 1,
                                 over->joint_path.end());
          via->q = over->q;
          above = std::move(*via);
        }
      }
    }
    const ReachPrecision release_precision =
        target_hole >= 0 ? InsertionPrecision(holes_[target_hole], tcp_target) : ReachPrecision{};
    auto at = Descend(a, above->q, tcp_target, &w, release_precision);
    if (!at) {
      *why = "PMP does not reach the target: " + w;
      return std::nullopt;
    }
    ReachResult to_grasp = g.above, down = g.at;
    if (auto line = JointLine(a, {space_.arm(a).home(), to_grasp.q})) {
      to_grasp.joint_path = {space_.arm(a).home()};
      to_grasp.joint_path.insert(to_grasp.joint_path.end(), line->begin(), line->end());
    }
    {
      std::vector<hw::Joints> through = {lift->q};
      if (via_q) through.push_back(*via_q);
      through.push_back(above->q);
      if (auto line = JointLine(a, through)) {
        above->joint_path = {lift->q};
        above->joint_path.insert(above->joint_path.end(), line->begin(), line->end());
      }
    }
    // Turn the jaws so that the fingers clear the neighbours. On a description j6 moves
    // neither the TCP nor the flange; on an arm as built the tool sits a fraction of a
    // millimetre off j6's axis, so turning it swings the TCP on a small circle: the descents
    // are shifted back by joints 1-5 (TurnJ6KeepingTcp), or a 0.5 mm reach becomes a 1 mm miss.
    const double grasp_j6 = J6ForJawYaw(a, down.q, BestJawYaw(a, grasp, &part, -1));
    BlendJ6(&to_grasp.joint_path, grasp_j6);
    TurnJ6KeepingTcp(a, &down.joint_path, grasp_j6, Measured(a, down));
    StraightenVertical(a, &down.joint_path, grasp, 0.0);
    down.q = down.joint_path.back();
    const Eigen::Vector3d at_tcp = MeasuredAt(a, at->q, release_precision.lever);
    const double release_j6 = J6ForJawYaw(a, at->q, BestJawYaw(a, target, &part, target_hole));
    if (!above->joint_path.empty()) above->joint_path.front() = down.joint_path.back();
    lift->q = down.joint_path.back();
    BlendJ6(&above->joint_path, release_j6);
    TurnJ6KeepingTcp(a, &at->joint_path, release_j6, at_tcp, release_precision.lever);
    StraightenVertical(a, &at->joint_path, tcp_target, release_precision.lever);
    at->q = at->joint_path.back();

    Cycle c;
    c.grasp_tcp = grasp;
    c.release_tcp = tcp_target;
    c.part_grasp_after = Measured(a, *at) + offset;
    auto tail = [](const std::vector<hw::Joints>& path, double tolerance = kPathTolerance) {
      const std::vector<hw::Joints> simple = SimplifyJointPath(path, tolerance);
      return std::vector<hw::Joints>(simple.begin() + (simple.empty() ? 0 : 1), simple.end());
    };
    auto back = [](const std::vector<hw::Joints>& path) {
      const std::vector<hw::Joints> simple = SimplifyJointPath(path, kPathTolerance);
      std::vector<hw::Joints> r(simple.rbegin(), simple.rend());
      if (!r.empty()) r.erase(r.begin());
      return r;
    };
    c.actions.push_back({io::StepType::kMove, tail(to_grasp.joint_path, kTransitTolerance), {}});
    c.actions.push_back({io::StepType::kMove, tail(down.joint_path), {}});
    c.actions.push_back({io::StepType::kGrasp, {}, grasp});
    SetJ6(&lift->joint_path, grasp_j6);
    c.actions.push_back({io::StepType::kMove, tail(lift->joint_path), {}});
    c.actions.push_back({io::StepType::kMove, tail(above->joint_path, kTransitTolerance), {}});
    c.actions.push_back({io::StepType::kMove, tail(at->joint_path, kHolePathTolerance), {}});
    c.actions.push_back({io::StepType::kRelease, {}, tcp_target});
    c.actions.push_back({io::StepType::kMove, back(at->joint_path), {}});
    c.actions.push_back({io::StepType::kMove, {space_.arm(a).home()}, {}});
    if (!Time(a, &c, why)) return std::nullopt;
    return c;
  }

  // The jaw direction (yaw, rad) at `p` that keeps the fingers farthest from the other
  // objects as perceived: parts on the tray (but `part`), parts in holes (claimed ones too) and
  // stands (but the one of `hole`, which the fingers stay above), for arm `a`'s fingers as its
  // cell file describes its gripper.
  double BestJawYaw(int a, const Eigen::Vector3d& p, const Part* part, int hole) const {
    JawObstacles obstacles;
    for (const Part& q : parts_) {
      if (&q == part || !q.on_tray) continue;
      obstacles.discs.push_back({q.position.head<2>(), 0.5 * q.kind->diameter});
    }
    for (int h = 0; h < static_cast<int>(holes_.size()); ++h) {
      if (h == hole || !holes_[h].taken) continue;
      obstacles.discs.push_back(
          {holes_[h].geometry.top.head<2>(), 0.5 * holes_[h].geometry.diameter});
    }
    const int own_stand = hole >= 0 ? holes_[hole].stand : -1;
    const io::Catalogue& catalogue = space_.cell().catalogue();
    for (int s = 0; s < static_cast<int>(stands_.size()); ++s) {
      if (s == own_stand) continue;
      const io::SceneObject* o = problem_.scene.Find(stands_[s].id);
      const io::ObjectKind& kind = catalogue.Get(o->kind);
      obstacles.boxes.push_back({o->position.head<2>(), o->yaw, kind.length, kind.width});
    }
    return plan::BestJawYaw(p.head<2>(), obstacles,
                            space_.arm(a).description.gripper.finger_offset);
  }

  // j6 at `q` for the jaws to open along `yaw` (mod pi: the jaws are symmetric), the smallest
  // turn within the working range, measured with the jaw sensor.
  double J6ForJawYaw(int a, const hw::Joints& q, double yaw) const {
    const JawSensor& sensor = space_.jaw_sensor(a);
    return plan::J6ForJawYaw(space_.arm(a), q, yaw,
                             [&](const hw::Joints& x) { return sensor.JawYaw(x); });
  }
  // Sets j6 along a descent and moves joints 1-5 of every point by the one correction that
  // brings the end's TCP back to `tcp` (where it was measured before the turn): a vertical
  // descent keeps its wrist orientation, so the swing is the same along it. Gauss-Newton on the
  // body model's Jacobian, closed by the tool sensor where there is one.
  // `lever`: the point down the tool's axis that is kept (MeasuredAt), for a tool whose axis
  // is off j6's: turning it tilts the axis another way, which moves a carried part's lower end.
  void TurnJ6KeepingTcp(int a, std::vector<hw::Joints>* path, double j6, const Eigen::Vector3d& tcp,
                        double lever = 0.0) {
    if (path->empty()) return;
    SetJ6(path, j6);
    hw::Joints end = path->back();
    const hw::Joints before = end;
    Eigen::VectorXd outputs;
    Eigen::Matrix<double, Eigen::Dynamic, 6> jacobian;
    for (int round = 0; round < 4; ++round) {
      const Eigen::Vector3d miss = tcp - MeasuredAt(a, end, lever);
      if (miss.norm() < 2e-5) break;
      bodies_[a].Evaluate(end, &outputs, &jacobian);
      const Eigen::Matrix<double, 3, 5> j = jacobian.topLeftCorner<3, 5>();
      const Eigen::Matrix<double, 5, 1> step =
          j.transpose() * (j * j.transpose()).ldlt().solve(miss);
      end.head<5>() += step;
    }
    const hw::Joints shift = end - before;
    for (hw::Joints& q : *path) q.head<5>() += shift.head<5>();
  }
  // Every sample of a vertical move into a hole or down to a part pulled onto the target's
  // vertical, as the belief measures it (MeasuredAt with `lever`), by joints 1-5 through the
  // body model's Jacobian. Between the descent's corrections the path bends as the model's bias
  // changes along it, which a low-precision model makes a fraction of a millimetre inside a
  // hole. Full below the pre-entry point, blended in over the centimetre above it so that the
  // move still starts where the transit ended; no sample goes below the target.
  void StraightenVertical(int a, std::vector<hw::Joints>* path, const Eigen::Vector3d& target,
                          double lever) {
    if (space_.sensor(a) == nullptr) return;
    constexpr double kBlend = 0.01;  // m
    const double full_below = target.z() + kPreEntry;
    Eigen::VectorXd outputs;
    Eigen::Matrix<double, Eigen::Dynamic, 6> jacobian;
    for (std::size_t k = 1; k < path->size(); ++k) {
      hw::Joints& q = (*path)[k];
      for (int round = 0; round < 3; ++round) {
        const Eigen::Vector3d p = MeasuredAt(a, q, lever);
        const double weight = std::clamp((full_below + kBlend - p.z()) / kBlend, 0.0, 1.0);
        // Nor below the target: a reach's correction rounds may overshoot the end of a step
        // downwards before coming back, which in a hole presses the part through its floor.
        const Eigen::Vector3d miss(weight * (target.x() - p.x()), weight * (target.y() - p.y()),
                                   std::max(0.0, target.z() - p.z()));
        if (miss.norm() < 1e-5) break;
        bodies_[a].Evaluate(q, &outputs, &jacobian);
        const Eigen::Matrix<double, 3, 5> j = jacobian.topLeftCorner<3, 5>();
        q.head<5>() += j.transpose() * (j * j.transpose()).ldlt().solve(miss);
      }
    }
  }
  static void SetJ6(std::vector<hw::Joints>* path, double j6) {
    for (hw::Joints& q : *path) q[5] = j6;
  }
  // j6 turns evenly along the path, from where it starts to `j6` at the end.
  static void BlendJ6(std::vector<hw::Joints>* path, double j6) {
    if (path->size() < 2) return;
    const double from = path->front()[5];
    for (std::size_t k = 1; k < path->size(); ++k) {
      (*path)[k][5] = from + (j6 - from) * static_cast<double>(k) / (path->size() - 1);
    }
  }

  // Times the cycle exactly as the program builder will and predicts its distal points.
  bool Time(int a, Cycle* c, std::string* why) {
    std::vector<double> t;
    std::vector<hw::Joints> q;
    hw::Joints here = space_.arm(a).home();
    double now = 0.0;
    t.push_back(0.0);
    q.push_back(here);
    for (const Action& action : c->actions) {
      if (action.type != io::StepType::kMove) {
        now += options_.gripper_time;
        t.push_back(now);
        q.push_back(here);
        c->ends.push_back(now);
        continue;
      }
      std::vector<hw::Joints> waypoints = {here};
      waypoints.insert(waypoints.end(), action.path.begin(), action.path.end());
      const hw::TrajectoryTimingResult timed =
          hw::TimeJointPath(waypoints, space_.arm(a).model, options_.timing);
      if (!timed.ok()) {
        *why = "motion timing: " + timed.message;
        return false;
      }
      for (std::size_t k = 1; k < timed.path.t.size(); ++k) {
        t.push_back(now + timed.path.t[k]);
        q.push_back(timed.path.q[k]);
      }
      if (timed.path.t.size() >= 2) {
        now += timed.path.duration();
        here = timed.path.q.back();
      }
      c->ends.push_back(now);
    }
    c->duration = now;
    c->predicted = checker_.Predict(bodies_[a], t, q);
    for (std::size_t k = 0; k < q.size(); k += 8) {
      c->anticipated_tcp.push_back(bodies_[a].Outputs(q[k]).head<3>());
    }
    return true;
  }

  // Holes of the part's kind the arm reaches, in the order of preference; `fallback` gets the
  // holes of new stands that cannot be completed with the parts left.
  std::vector<int> Holes(int a, const Part& p, std::vector<int>* fallback) {
    const std::string& kind = p.kind->name;
    int remaining = 0;
    for (const Part& q : parts_) remaining += (q.on_tray && !q.claimed && q.kind->name == kind);
    int open_in_started = 0;
    std::vector<int> started, fresh;
    for (int s = 0; s < static_cast<int>(stands_.size()); ++s) {
      if (stands_[s].accepts != kind) continue;
      const int taken = stands_[s].Taken(holes_);
      const int size = static_cast<int>(stands_[s].holes.size());
      if (taken == size) continue;
      if (taken > 0) {
        open_in_started += size - taken;
        started.push_back(s);
      } else {
        fresh.push_back(s);
      }
    }
    std::sort(started.begin(), started.end(),
              [&](int x, int y) { return stands_[x].Taken(holes_) > stands_[y].Taken(holes_); });
    std::sort(fresh.begin(), fresh.end(), [&](int x, int y) {
      if (stands_[x].holes.size() != stands_[y].holes.size()) {
        return stands_[x].holes.size() < stands_[y].holes.size();
      }
      return stands_[x].reward[a] > stands_[y].reward[a];
    });
    std::vector<int> out;
    auto add = [&](int s, std::vector<int>* to) {
      for (int h : stands_[s].holes) {
        if (holes_[h].taken) continue;
        if (problem_.ExcludedPlacement(Name(a), p.id, holes_[h].geometry.name)) continue;
        if (ReachPoint(a, InsertionPoint(holes_[h], p),
                       InsertionPrecision(holes_[h], InsertionPoint(holes_[h], p)))
                .ok)
          to->push_back(h);
      }
    };
    for (int s : started) add(s, &out);
    for (int s : fresh) {
      const int size = static_cast<int>(stands_[s].holes.size());
      add(s, remaining - open_in_started >= size ? &out : fallback);
    }
    if (options_.holes_by_reward) {
      io::StableSort(out.begin(), out.end(),
                     [&](int x, int y) { return holes_[x].reward[a] > holes_[y].reward[a]; });
    }
    return out;
  }

  // Whether some arm other than `except` can bring the part into a hole of a stand that the
  // parts left can still complete (not a fallback hole).
  bool SomeArmCompletesWithIt(const Part& p, int except) {
    for (int b = 0; b < space_.num_arms(); ++b) {
      if (b == except || problem_.Excluded(Name(b), p.id)) continue;
      if (!ReachPoint(b, GraspPoint(p), GraspPrecision(p)).ok) continue;
      std::vector<int> fallback;
      if (!Holes(b, p, &fallback).empty()) return true;
    }
    return false;
  }

  // Whether some arm other than `except` can bring the part to a free hole itself.
  bool SomeArmDoesItDirectly(const Part& p, int except) {
    for (int b = 0; b < space_.num_arms(); ++b) {
      if (b == except || problem_.Excluded(Name(b), p.id)) continue;
      if (!ReachPoint(b, GraspPoint(p), GraspPrecision(p)).ok) continue;
      std::vector<int> fallback;
      if (!Holes(b, p, &fallback).empty() || !fallback.empty()) return true;
    }
    return false;
  }

  io::Scene CurrentScene(const Part* without) const {
    io::Scene scene;
    for (const io::SceneObject& o : problem_.scene.objects) {
      if (space_.cell().catalogue().Get(o.kind).IsStand()) scene.objects.push_back(o);
    }
    for (const Part& p : parts_) {
      if (!p.on_tray || &p == without) continue;
      io::SceneObject o;
      o.id = p.id;
      o.kind = p.kind->name;
      o.position = p.position;
      scene.objects.push_back(o);
    }
    return scene;
  }

  struct Choice {
    int part = -1;
    int hole = -1;  // -1: relocation
    int for_arm = -1;
    double score = 0.0;
    Cycle cycle;
  };

  // The paper's ranking of a part for an arm: the map's activity from the part's centroid
  // times the reward.
  double Score(int a, const Part& p) const {
    learn::Points3 input(1, 3);
    input.row(0) = (p.position + Eigen::Vector3d(0, 0, 0.5 * p.kind->height)).transpose();
    const Eigen::VectorXd x = activity_.PerInput(space_.models(a).map, input).col(0);
    return x.dot(space_.models(a).reward.values());
  }

  // The arm's next cycle of the look-ahead's schedule that can still be planned; a cycle
  // whose part or hole went elsewhere, or that PMP does not plan, is dropped.
  std::optional<Choice> NextPlanned(int a, Decision* decision) {
    if (planned_.empty()) return std::nullopt;
    while (!planned_[a].empty()) {
      const auto [i, h] = planned_[a].front();
      planned_[a].pop_front();
      reserved_[i] = 0;
      Part& p = parts_[i];
      if (!p.on_tray || p.claimed || holes_[h].taken || problem_.Excluded(Name(a), p.id) ||
          problem_.ExcludedPlacement(Name(a), p.id, holes_[h].geometry.name))
        continue;
      std::string why;
      bool part_side = false;
      auto c = PlanCycle(a, p, InsertionPoint(holes_[h], p), h, &why, &part_side);
      if (!c) {
        p.last_failure = why;
        continue;
      }
      // The field's ranking for the record (the paper's Fig. 6): the schedule decided.
      for (const auto& [score, k] : Ranked(a, false))
        decision->ranking.push_back({parts_[k].id, score});
      return Choice{i, h, -1, Score(a, p), std::move(*c)};
    }
    return std::nullopt;
  }

  // The parts on the tray in the arm's space, best first (`skip_reserved`: but those the
  // look-ahead's schedule holds for an arm).
  std::vector<std::pair<double, int>> Ranked(int a, bool skip_reserved) const {
    std::vector<std::pair<double, int>> ranked;
    for (int i = 0; i < static_cast<int>(parts_.size()); ++i) {
      const Part& p = parts_[i];
      if (!p.on_tray || p.claimed || problem_.Excluded(Name(a), p.id)) continue;
      if (skip_reserved && !reserved_.empty() && reserved_[i]) continue;
      if (!InSpace(a, GraspPoint(p))) continue;
      ranked.push_back({Score(a, p), i});
    }
    std::sort(ranked.begin(), ranked.end(), [](const auto& x, const auto& y) {
      return x.first != y.first ? x.first > y.first : x.second < y.second;
    });
    return ranked;
  }

  std::optional<Choice> Decide(int a, Decision* decision) {
    if (auto planned = NextPlanned(a, decision)) return planned;
    const std::vector<std::pair<double, int>> ranked = Ranked(a, true);
    for (const auto& [score, i] : ranked) decision->ranking.push_back({parts_[i].id, score});
    for (const auto& [score, i] : ranked) {
      Part& p = parts_[i];
      if (!ReachPoint(a, GraspPoint(p), GraspPrecision(p)).ok) continue;
      std::vector<int> fallback;
      std::vector<int> holes = Holes(a, p, &fallback);
      const bool relocate_first = holes.empty() && options_.relocation;
      auto try_holes = [&](const std::vector<int>& list) -> std::optional<Choice> {
        int tries = 0;
        for (int h : list) {
          if (++tries > 3) break;
          std::string why;
          bool part_side = false;
          auto c = PlanCycle(a, p, InsertionPoint(holes_[h], p), h, &why, &part_side);
          if (c) return Choice{i, h, -1, score, std::move(*c)};
          p.last_failure = why;
          if (part_side) break;
        }
        return std::nullopt;
      };
      if (auto c = try_holes(holes)) return c;
      if (relocate_first && !SomeArmDoesItDirectly(p, a)) {
        if (auto c = Relocation(a, i, score)) return c;
      }
      // A fallback hole starts a stand the parts left cannot complete: leave the part to an
      // arm that completes one with it, until no arm has anything else to do.
      if (options_.keep_stands_completable && !spoiling_allowed_ && SomeArmCompletesWithIt(p, a))
        continue;
      if (auto c = try_holes(fallback)) return c;
    }
    return std::nullopt;
  }

  std::optional<Choice> Relocation(int a, int i, double score) {
    Part& p = parts_[i];
    const std::vector<learn::ObjectFootprint> footprints =
        learn::FootprintsOf(CurrentScene(&p), space_.cell().catalogue());
    const learn::SpaceMap& map = space_.models(a).map;
    for (int b = 0; b < space_.num_arms(); ++b) {
      if (b == a || problem_.Excluded(Name(b), p.id)) continue;
      std::vector<int> fallback;
      std::vector<int> holes = Holes(b, p, &fallback);
      if (holes.empty()) holes = fallback;
      if (holes.empty()) continue;
      // The empty area of the shared workspace (the paper's criterion: no object within the
      // gripper's width, here also a footprint clearance). The paper's emptiest neuron lies on
      // the region's rim, where the other arm's reach ends, so the place is searched for near
      // the way from the part to the hole the other arm is to fill instead, among neurons of
      // the map's lower layer (a neuron high above the tray says that the arm reaches there,
      // not down on the tray below it). A place either arm's body model does not reach is
      // struck off.
      std::vector<int> candidates;
      for (int n : shared_[a][b].neurons) {
        if (map.weight(n).z() <= kLowerLayer) candidates.push_back(n);
      }
      // The hand-over point walks along the way from the part to the hole: it starts halfway
      // and, when one arm's anticipation stays short of a place, moves towards that arm by how
      // far it stayed (the maps' shared region is wider than where both reach the tray with
      // a vertical gripper, so the midpoint is often beyond one of them).
      const Eigen::Vector2d from = p.position.head<2>();
      const Eigen::Vector2d goal = holes_[holes.front()].geometry.top.head<2>();
      const Eigen::Vector2d way = goal - from;
      const double length = std::max(way.norm(), 1e-6);
      double along = 0.5 * length;
      const io::TrayDescription& tray = space_.cell().tray();
      const double edge = 0.5 * p.kind->diameter + 0.01;
      std::optional<Cycle> c;
      bool admissible = false;
      // The paper's rule, when chosen, first; the aim line when it finds no place that both
      // arms reach and that PMP plans into (the least activated places can all lie where one
      // arm's reach ends).
      const bool by_activity =
          options_.hand_over == AssemblyPlannerOptions::HandOver::kLeastActivity;
      // The place must let both grippers open and descend: T is the wider opening, the gap the
      // wider palm (the cell file's grippers).
      learn::EmptyAreaOptions area_options = options_.empty_area;
      const io::GripperDescription& giver = space_.arm(a).description.gripper;
      const io::GripperDescription& taker = space_.arm(b).description.gripper;
      area_options.gripper_width = std::max(giver.opening, taker.opening);
      area_options.clearance = std::max(giver.palm_half_width, taker.palm_half_width);
      for (int rule = by_activity ? 0 : 1; rule < 2 && !c; ++rule) {
        const bool least_activity = rule == 0;
        std::vector<char> tried(candidates.size(), 0);
        along = 0.5 * length;
        for (int tries = 0; !c && tries < kRelocationTries;) {
          int best = -1;
          learn::EmptyArea area;
          if (least_activity) {
            // The paper's rule: the least activated admissible neuron of the whole shared region
            // (of those not tried yet).
            std::vector<int> left;
            for (int k = 0; k < static_cast<int>(candidates.size()); ++k) {
              if (!tried[k]) left.push_back(candidates[k]);
            }
            if (left.empty()) break;
            area = learn::FindEmptyArea(map, left, footprints, area_options);
            if (!area.found()) break;
            for (int k = 0; k < static_cast<int>(candidates.size()); ++k) {
              if (candidates[k] == area.neuron) best = k;
            }
            if (best < 0) break;
            tried[best] = 1;
          } else {
            const Eigen::Vector2d aim = from + way * (along / length);
            double best_d = std::numeric_limits<double>::infinity();
            for (int k = 0; k < static_cast<int>(candidates.size()); ++k) {
              if (tried[k]) continue;
              const double dk = (map.weight(candidates[k]).head<2>() - aim).norm();
              if (dk < best_d) best_d = dk, best = k;
            }
            if (best < 0) break;
            tried[best] = 1;
            area = learn::FindEmptyArea(map, std::vector<int>{candidates[best]}, footprints,
                                        area_options);
            if (!area.found()) continue;
          }
          io::SceneObject spot;
          spot.position = Eigen::Vector3d(area.position.x(), area.position.y(), 0.0);
          if ((spot.position.head<2>().array() < tray.min_xy.array() + edge).any() ||
              (spot.position.head<2>().array() > tray.max_xy.array() - edge).any()) {
            continue;
          }
          admissible = true;
          ++tries;
          const Eigen::Vector3d put = hw::GraspPointOf(spot, *p.kind);
          const ReachEntry& by_a = ReachPoint(a, put);
          const ReachEntry& by_b = ReachPoint(b, put);
          if (!by_a.ok || !by_b.ok) {
            if (!by_a.ok) {
              p.last_failure =
                  "relocation: " + Name(a) + " does not reach the empty area: " + by_a.why;
            } else {
              p.last_failure = Name(b) + " would not reach the empty area: " + by_b.why;
            }
            // Towards the arm that stays short; when both do, the point stays and the next-nearest
            // neuron is tried.
            const double shift = std::max(by_a.ok ? 0.0 : by_a.miss, by_b.ok ? 0.0 : by_b.miss);
            if (by_a.ok != by_b.ok) {
              along =
                  std::clamp(along + (by_b.ok ? -1.0 : 1.0) * std::max(shift, 0.01), 0.0, length);
            }
            continue;
          }
          std::string why;
          bool part_side = false;
          c = PlanCycle(a, p, put, -1, &why, &part_side);
          if (!c) p.last_failure = "relocation: " + why;
        }
      }
      if (!admissible) p.last_failure = "no empty area shared with " + Name(b);
      if (!c) continue;
      return Choice{i, -1, b, score, std::move(*c)};
    }
    return std::nullopt;
  }
  static constexpr std::size_t kCycleActions = 9;  // PlanCycle's
  // Empty places tried per relocation (each costs a few internal simulations).
  static constexpr int kRelocationTries = 40;
  bool spoiling_allowed_ = false;
  // m above the tray: the map's lower layer, where parts lie (a fuse's grasp point is 41 mm
  // up, its approach points 45-100 mm above that).
  static constexpr double kLowerLayer = 0.15;

  bool DecideAndCommit(int a, PlanResult* result) {
    Decision decision;
    decision.arm = a;
    decision.time = builder_.Now(Name(a));
    std::optional<Choice> choice = Decide(a, &decision);
    if (!choice) return false;
    Part& part = parts_[choice->part];
    const Cycle& cycle = choice->cycle;

    // When the arm may start: the part must be there, and no anticipated collision.
    double t = builder_.Now(Name(a));
    int wait_arm = -1, wait_step = -1;
    std::string wait_reason;
    if (part.after_arm >= 0 && part.after_time > t) {
      t = part.after_time;
      wait_arm = part.after_arm;
      wait_step = part.after_step;
      wait_reason = "part";
    }
    cycles_.push_back(std::make_unique<Cycle>(cycle));
    const PredictedMotion* mine = &cycles_.back()->predicted;
    for (bool moved = true; moved;) {
      moved = false;
      for (const Placed& other : placed_) {
        if (other.arm == a) continue;
        if (other.t_end <= t + 1e-9 || other.t_start >= t + cycle.duration - 1e-9) continue;
        bool conflict = options_.serialise_all;
        if (!conflict) {
          double when = 0.0;
          Eigen::Vector3d pa, pb;
          const double d =
              checker_.Clearance(*mine, t, *other.predicted, other.t_start, &when, &pa, &pb);
          conflict = d < checker_.options().threshold;
          if (conflict) decision.conflicts.push_back(0.5 * (pa + pb));
        }
        if (conflict) {
          // Not necessarily until the other is home: until the end of its first step after
          // which the whole of this motion keeps clear of the rest of the other's. The wait is
          // on that step's end, an event both controllers see, not on a clock.
          int step = other.last_step;
          if (!options_.serialise_all && options_.wait_for_step) {
            const io::ArmProgram& steps = builder_.ArmSteps(Name(other.arm));
            for (int k = other.first_step; k < other.last_step; ++k) {
              const double end = steps.steps[k].t_end;
              if (end <= t + 1e-9) continue;
              if (checker_.Clearance(*mine, end, *other.predicted, other.t_start) >=
                  checker_.options().threshold) {
                step = k;
                break;
              }
            }
          }
          t = builder_.ArmSteps(Name(other.arm)).steps[step].t_end;
          wait_arm = other.arm;
          wait_step = step;
          wait_reason = options_.serialise_all ? "serial" : "collision";
          moved = true;
        }
      }
    }

    SubTask s;
    s.arm = a;
    s.arm_name = Name(a);
    s.part = part.id;
    s.decided_at = decision.time;
    s.score = choice->score;
    s.grasp_tcp = cycle.grasp_tcp;
    s.release_tcp = cycle.release_tcp;
    s.anticipated_tcp = cycle.anticipated_tcp;
    s.first_step = static_cast<int>(builder_.ArmSteps(Name(a)).steps.size());
    if (wait_arm >= 0 && t > builder_.Now(Name(a)) + 1e-12) {
      s.waited = t - builder_.Now(Name(a));
      builder_.WaitFor(Name(a), Name(wait_arm), wait_step);
      s.waited_for = Name(wait_arm) + "#" + std::to_string(wait_step);
      s.wait_reason = wait_reason;
    }
    s.t_start = builder_.Now(Name(a));
    for (const Action& action : cycle.actions) {
      switch (action.type) {
        case io::StepType::kMove:
          builder_.MoveAlong(Name(a), action.path);
          break;
        case io::StepType::kGrasp:
          builder_.Grasp(Name(a), part.id, action.tcp, options_.gripper_time);
          break;
        case io::StepType::kRelease: {
          std::optional<std::string> hole;
          if (choice->hole >= 0) hole = holes_[choice->hole].geometry.name;
          builder_.Release(Name(a), part.id, hole, action.tcp, options_.gripper_time);
          if (choice->hole < 0) {
            // The part is available from the end of this release.
            part.after_arm = a;
            part.after_step = static_cast<int>(builder_.ArmSteps(Name(a)).steps.size()) - 1;
            part.after_time = builder_.Now(Name(a));
          }
          break;
        }
        case io::StepType::kWait:
          break;
      }
    }
    s.t_end = builder_.Now(Name(a));
    s.last_step = static_cast<int>(builder_.ArmSteps(Name(a)).steps.size()) - 1;
    placed_.push_back({a, s.t_start, s.t_end, s.first_step, s.last_step, mine});

    if (choice->hole >= 0 && !part.relocated && cycle.ends.size() == kCycleActions) {
      // Actions: to above the part, down, grasp, up, across, down, release, up, home.
      const std::vector<double>& e = cycle.ends;
      const std::string& hole = holes_[choice->hole].geometry.name;
      const PredictedMotion& m = cycle.predicted;
      auto phase = [&](double from, double to) {
        MeasuredPhase p;
        p.duration = to - from;
        const int last = static_cast<int>(m.flange.size()) - 1;
        const int i0 = std::clamp(static_cast<int>(std::lround(from / m.time_step)), 0, last);
        const int i1 = std::clamp(static_cast<int>(std::lround(to / m.time_step)), 0, last);
        for (int i = i0; i <= i1; ++i) {
          p.motion.push_back(m.flange[i]);
          p.motion.push_back(m.wrist[i]);
        }
        return p;
      };
      measured_.to_part[Name(a) + ":" + part.id] = phase(0.0, e[0]);
      measured_.at_part[Name(a) + ":" + part.id] = phase(e[0], e[3]);
      measured_.transit[Name(a) + ":" + part.id + ">" + hole] = phase(e[3], e[4]);
      measured_.in_hole[Name(a) + ":" + hole] = phase(e[4], e[7]);
      measured_.home[Name(a) + ":" + hole] = phase(e[7], e[8]);
    }
    if (choice->hole >= 0) {
      holes_[choice->hole].taken = true;
      s.hole = holes_[choice->hole].geometry.name;
      part.on_tray = false;
      part.placed = true;
      part.claimed = true;
    } else {
      s.relocation = true;
      s.for_arm = Name(choice->for_arm);
      part.relocated = true;
      part.position = cycle.part_grasp_after -
                      Eigen::Vector3d(0, 0, part.kind->height - part.kind->grasp_below_top);
      ++part.version;
    }
    decision.sub_task = static_cast<int>(result->sub_tasks.size());
    result->sub_tasks.push_back(std::move(s));
    result->decisions.push_back(std::move(decision));
    return true;
  }

  std::string WhyNot(const Part& p) {
    bool hole_of_kind = false;
    for (const Hole& h : holes_)
      hole_of_kind = hole_of_kind || (!h.taken && h.accepts == p.kind->name);
    if (!hole_of_kind) return "no free hole of a stand for " + p.kind->name;
    std::ostringstream s;
    for (int a = 0; a < space_.num_arms(); ++a) {
      s << (a ? "; " : "") << Name(a) << ": ";
      if (problem_.Excluded(Name(a), p.id)) {
        s << "rejected by the cell simulator";
        for (const auto& [key, why] : problem_.exclusion_reasons) {
          if (key == AssemblyProblem::Key(Name(a), p.id)) s << " (" << why << ")";
        }
        continue;
      }
      const ReachEntry& e = ReachPoint(a, GraspPoint(p), GraspPrecision(p));
      if (!e.ok) {
        s << "cannot reach the part: " << e.why;
        continue;
      }
      std::vector<int> fallback;
      if (Holes(a, p, &fallback).empty() && fallback.empty()) {
        s << "reaches the part but no free hole of its kind";
        const std::string rejected = AssemblyProblem::Key(Name(a), p.id) + ">";
        for (const auto& [key, why] : problem_.exclusion_reasons) {
          if (key.rfind(rejected, 0) == 0)
            s << "; into " << key.substr(rejected.size()) << " rejected by the cell simulator ("
              << why << ")";
        }
      } else {
        s << "reaches the part and a hole, but the motion failed";
      }
      if (!p.last_failure.empty()) s << " (" << p.last_failure << ")";
    }
    return s.str();
  }

  const PlanningSpace& space_;
  const AssemblyPlannerOptions& options_;
  const AssemblyProblem& problem_;
  MotionChecker checker_;
  learn::ActivityField activity_;
  hw::ProgramBuilder builder_;
  std::vector<PmpReacher> reachers_;
  std::vector<BodyEvaluator> bodies_;
  std::vector<std::vector<learn::SharedWorkspace>> shared_;
  std::vector<Part> parts_;
  std::vector<Hole> holes_;
  std::vector<Stand> stands_;
  std::map<std::string, ReachEntry>& reach_cache_;
  MeasuredPhases& measured_;
  // The look-ahead's schedule: per arm the (part, hole) cycles still to run, in order, and the
  // parts one of them holds for an arm (the reward field's rule leaves them alone).
  std::vector<std::deque<std::pair<int, int>>> planned_;
  std::vector<char> reserved_;
  std::vector<std::unique_ptr<Cycle>> cycles_;
  std::vector<Placed> placed_;
  int reaches_ = 0;
  double last_miss_ = 0.0;  // m, of the last reach that failed
};

}  // namespace

EventDrivenPlanner::EventDrivenPlanner(const PlanningSpace& space,
                                       const AssemblyPlannerOptions& options)
    : space_(space), options_(options) {}

namespace {

// Most insertions, then most completed stands, then the shortest makespan.
bool BetterPlan(const PlanResult& x, const PlanResult& y) {
  if (x.insertions != y.insertions) return x.insertions > y.insertions;
  if (x.completed != y.completed) return x.completed > y.completed;
  return x.makespan < y.makespan - 1e-9;
}

// A plan's insertions as a schedule of the model (those the model can express).
CycleSchedule ScheduleOf(const PlanResult& plan, const CycleModel& model) {
  std::map<std::string, int> part_slot, hole_slot;
  for (std::size_t k = 0; k < model.parts.size(); ++k) part_slot[model.parts[k].id] = k;
  for (std::size_t k = 0; k < model.holes.size(); ++k) hole_slot[model.holes[k].name] = k;
  CycleSchedule s;
  s.arms.assign(model.num_arms, {});
  for (const SubTask& t : plan.sub_tasks) {
    if (!t.hole || !part_slot.count(t.part) || !hole_slot.count(*t.hole)) continue;
    const PlannedCycle c{part_slot[t.part], hole_slot[*t.hole]};
    if (model.Feasible(t.arm, c.part, c.hole)) s.arms[t.arm].push_back(c);
  }
  return s;
}

}  // namespace

PlanResult EventDrivenPlanner::Solve(const AssemblyProblem& problem) {
  PlanResult result;
  std::string error;
  if (!options_.IsValid(&error)) {
    result.status = PlanStatus::kInvalidOptions;
    result.message = error;
    return result;
  }
  std::map<std::string, ReachEntry> reaches;
  MeasuredPhases measured;
  Session field(space_, options_, problem, &reaches, &measured);
  PlanResult by_field = field.Run();
  if (options_.assignment != AssemblyPlannerOptions::Assignment::kLookAhead) return by_field;
  AssignmentReport report;
  report.looked_ahead = true;
  report.field_makespan = by_field.makespan;
  double planning = by_field.planning_time;
  int reaches_made = by_field.reaches;
  PlanResult best = std::move(by_field);
  // Each round's cycles are planned, and so measured: the next round's model knows them.
  std::vector<CycleSchedule> tried;
  // Every round's session starts from the same layout and shares the reaches, so the estimates
  // are made once; each round's model is them with the phases planned so far put in.
  std::optional<CycleModel> estimates;
  std::vector<int> part_of, hole_of;
  for (int round = 0; round < options_.lookahead_rounds; ++round) {
    const auto round_start = Clock::now();
    Session ahead(space_, options_, problem, &reaches, &measured);
    if (!estimates) estimates = ahead.EstimateCycleModel(&part_of, &hole_of);
    if (static_cast<int>(estimates->parts.size()) > options_.lookahead_max_parts) break;
    CycleModel model = *estimates;
    ahead.Calibrate(&model);
    LookAheadResult searched =
        ImproveSchedule(model, {ScheduleOf(best, model)}, options_.lookahead);
    if (round == 0) report.model_start = searched.start.makespan;
    report.evaluations += searched.evaluations;
    if (static_cast<int>(model.parts.size()) <= options_.lookahead_exact.max_parts) {
      const OwnOptimum exact = SolveOwnOptimum(model, searched.schedule, options_.lookahead_exact);
      if (Better(exact.outcome, searched.outcome)) {
        searched.schedule = exact.schedule;
        searched.outcome = exact.outcome;
      }
      report.exact_nodes += exact.nodes;
      report.exact_proven = exact.proven();
    }
    report.model_makespan = searched.outcome.makespan;
    report.model_parts = static_cast<int>(model.parts.size());
    report.model_holes = static_cast<int>(model.holes.size());
    bool seen = false;  // then the model has nothing new to say
    for (const CycleSchedule& t : tried) seen = seen || t.arms == searched.schedule.arms;
    if (options_.own_optimum && (seen || round + 1 == options_.lookahead_rounds)) {
      const OwnOptimum optimum = SolveOwnOptimum(model, searched.schedule, options_.optimum);
      report.optimum = optimum.status;
      report.optimum_makespan = optimum.outcome.makespan;
      report.optimum_bound = optimum.lower_bound;
      report.optimum_insertions = optimum.outcome.insertions;
      report.optimum_nodes = optimum.nodes;
      report.optimum_time = optimum.search_time;
    }
    report.model_time += std::chrono::duration<double>(Clock::now() - round_start).count();
    if (seen) break;
    tried.push_back(searched.schedule);
    ahead.Follow(searched.schedule, part_of, hole_of);
    PlanResult by_schedule = ahead.Run();
    planning += by_schedule.planning_time;
    reaches_made += by_schedule.reaches;
    if (report.lookahead_makespan == 0.0 || by_schedule.makespan < report.lookahead_makespan)
      report.lookahead_makespan = by_schedule.makespan;
    if (BetterPlan(by_schedule, best)) {
      best = std::move(by_schedule);
      report.kept_lookahead = true;
    }
  }
  best.planning_time = planning + report.model_time;
  best.reaches = reaches_made;
  best.assignment = report;
  return best;
}

}  // namespace bodyspace::plan
