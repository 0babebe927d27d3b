#include "hw/sim.h"

#include <algorithm>
#include <cassert>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <optional>
#include <set>
#include <sstream>

#include "hw/geometry.h"
#include "hw/reachability.h"
#include "hw/sim_schedule.h"
#include "hw/trajectory_timing.h"
#include "io/stable_sort.h"

namespace bodyspace::hw {
namespace {

using io::SimViolation;
using io::StepType;
using io::ViolationKind;

constexpr double kInfinity = std::numeric_limits<double>::infinity();
constexpr double kTimeEpsilon = kScheduleTimeEpsilon;

std::string Fixed(double v, int decimals) {
  std::ostringstream s;
  s.setf(std::ios::fixed);
  s.precision(decimals);
  s << v;
  return s.str();
}
std::string Mm(double metres) { return Fixed(metres * 1000.0, 1) + " mm"; }
std::string Secs(double s) { return Fixed(s, 3) + " s"; }
std::string At(double t) { return "t = " + Secs(t); }
// "4.2 mm apart" / "overlapping by 3.0 mm"
std::string Apart(double d) { return d >= 0 ? Mm(d) + " apart" : "overlapping by " + Mm(-d); }

// One arm's motion over the whole program, with the cell arm and the program arm it is.
struct Track : JointTrack {
  const Arm* arm = nullptr;
  int program_arm = -1;  // index into program.arms, -1 when the cell arm has no program
};

// A capsule of an arm placed in the world, with what it belongs to.
struct PlacedCapsule {
  Capsule capsule;
  Eigen::Vector3d centre;  // bounding sphere
  double bound = 0.0;      // its radius
  const std::string* name = nullptr;
  bool part = false;  // the held part, not a link
};

void Bound(PlacedCapsule* c) {
  c->centre = 0.5 * (c->capsule.a + c->capsule.b);
  c->bound = 0.5 * (c->capsule.b - c->capsule.a).norm() + c->capsule.radius;
}

// A world event: a grasp or a release at the start of its step.
struct Event {
  double time = 0.0;
  int track = 0;
  int step = 0;
};

// Geometric violations are episodes: the same kind and pair too close over consecutive samples.
class EpisodeRecorder {
 public:
  explicit EpisodeRecorder(std::vector<SimViolation>* out) : out_(out) {}

  // A violation candidate at time t, keyed by what is involved (not by which capsules: the
  // closest pair may change during one contact).
  void Offend(const std::string& key, double t, double distance, SimViolation proto) {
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
  // After every evaluated sample: episodes not seen at it have ended.
  void EndSample() {
    for (auto it = open_.begin(); it != open_.end();) {
      it = seen_.count(it->first) ? std::next(it) : open_.erase(it);
    }
    seen_.clear();
  }
  // Nothing moved up to t: every open episode lasts until then.
  void Extend(double t) {
    for (auto& [key, index] : open_) (*out_)[index].end_time = t;
  }

 private:
  std::vector<SimViolation>* out_;
  std::map<std::string, std::size_t> open_;
  std::set<std::string> seen_;
};

}  // namespace

bool SimOptions::IsValid(std::string* error) const {
  auto check = [&](double v, double lo, double hi, const char* name, const char* unit) {
    if (v >= lo && v <= hi) return true;
    if (error != nullptr) {
      std::ostringstream s;
      s << name << " = " << v << (*unit ? " " : "") << unit << ": must be in [" << lo << ", " << hi
        << "]";
      *error = s.str();
    }
    return false;
  };
  if (!(speed_limit_fraction > 0.0)) {
    if (error != nullptr) *error = "speed_limit_fraction must be in (0, 1]";
    return false;
  }
  if (!(max_joint_step > 0.0)) {
    if (error != nullptr) *error = "max_joint_step must be in (0, 1 deg]";
    return false;
  }
  for (const auto& [id, margin] : object_margins) {
    if (!(margin >= 0.0 && margin <= 0.5)) {
      if (error != nullptr) {
        *error =
            "object_margins[" + id + "] = " + std::to_string(margin) + ": must be in [0, 0.5] m";
      }
      return false;
    }
  }
  for (const auto& [arm, factor] : arm_time_scale) {
    if (!(factor >= 0.1 && factor <= 10.0)) {
      if (error != nullptr) {
        *error =
            "arm_time_scale[" + arm + "] = " + std::to_string(factor) + ": must be in [0.1, 10]";
      }
      return false;
    }
  }
  return check(arm_arm_margin, 0.0, 0.5, "arm_arm_margin", "m") &&
         check(arm_object_margin, 0.0, 0.5, "arm_object_margin", "m") &&
         check(arm_table_margin, 0.0, 0.5, "arm_table_margin", "m") &&
         check(part_object_margin, 0.0, 0.5, "part_object_margin", "m") &&
         check(speed_limit_fraction, 0.0, 1.0, "speed_limit_fraction", "") &&
         check(max_joint_step, 0.0, M_PI / 180.0, "max_joint_step", "rad") &&
         check(stated_tcp_tolerance, 0.0, 1.0, "stated_tcp_tolerance", "m") &&
         check(timing_tolerance, 0.0, 10.0, "timing_tolerance", "s") &&
         check(min_gripper_time, 0.0, 10.0, "min_gripper_time", "s") && world.IsValid(error);
}

nlohmann::json SimOptions::ToJson() const {
  nlohmann::json j = {{"arm_arm_margin", arm_arm_margin},
                      {"arm_object_margin", arm_object_margin},
                      {"arm_table_margin", arm_table_margin},
                      {"part_object_margin", part_object_margin},
                      {"object_margins", object_margins},
                      {"speed_limit_fraction", speed_limit_fraction},
                      {"check_acceleration", check_acceleration},
                      {"max_joint_step", max_joint_step},
                      {"check_scene_digest", check_scene_digest},
                      {"stated_tcp_tolerance", stated_tcp_tolerance},
                      {"timing_tolerance", timing_tolerance},
                      {"min_gripper_time", min_gripper_time},
                      {"grasp_position_tolerance", world.grasp_position_tolerance},
                      {"grasp_axis_tolerance", world.grasp_axis_tolerance},
                      {"insertion_tolerance", world.insertion_tolerance},
                      {"release_height_tolerance", world.release_height_tolerance},
                      {"release_axis_tolerance", world.release_axis_tolerance},
                      {"put_down_clearance", world.put_down_clearance},
                      {"contact_tolerance", world.contact_tolerance},
                      {"centring_fingers", world.centring_fingers},
                      {"grasp_margins", world.grasp_margins},
                      {"insertion_margins", world.insertion_margins}};
  // Only when set: reports of planned-speed runs keep their form.
  if (!arm_time_scale.empty()) j["arm_time_scale"] = arm_time_scale;
  return j;
}

const char* SimStatusName(SimStatus status) {
  switch (status) {
    case SimStatus::kOk:
      return "ok";
    case SimStatus::kUnsafe:
      return "unsafe";
    case SimStatus::kIncorrect:
      return "incorrect";
    case SimStatus::kDeadlock:
      return "deadlock";
    case SimStatus::kMismatch:
      return "mismatch";
    case SimStatus::kInvalidOptions:
      return "invalid options";
  }
  return "unknown";
}

const io::SimViolation* SimulationSummary::FirstViolation() const {
  return report.violations.empty() ? nullptr : &report.violations.front();
}

std::string SimulationSummary::BriefReport() const {
  std::ostringstream s;
  s << "sim: " << SimStatusName(status);
  if (status == SimStatus::kInvalidOptions || status == SimStatus::kMismatch) {
    s << ": " << message;
    return s.str();
  }
  s << ", makespan " << Secs(report.makespan) << ", " << report.parts_inserted
    << " parts inserted, " << report.assemblies_completed << " assemblies complete";
  if (report.min_arm_clearance.measured) {
    s << ", min arm clearance " << Mm(report.min_arm_clearance.distance);
  }
  if (!report.violations.empty()) {
    s << ", " << report.violations.size() << " violation"
      << (report.violations.size() > 1 ? "s" : "") << "; first: " << message;
  }
  s << " (" << report.samples << " samples, " << Fixed(wall_time * 1000.0, 1) << " ms)";
  return s.str();
}

std::string SimulationSummary::FullReport() const {
  std::ostringstream s;
  s << "Cell simulation\n"
    << "  status                 " << SimStatusName(status) << "\n"
    << "  verdict                " << io::SimVerdictName(report.verdict) << "\n"
    << "  message                " << message << "\n"
    << "  makespan               " << Secs(report.makespan) << " (planned "
    << Secs(report.planned_makespan) << ")\n"
    << "  parts inserted         " << report.parts_inserted << "\n"
    << "  assemblies complete    " << report.assemblies_completed << "\n";
  for (const auto& st : report.stands) {
    s << "    " << st.stand << ": " << st.filled_after << " / " << st.holes << " holes filled ("
      << st.filled_before << " before)" << (st.complete ? ", complete" : "") << "\n";
  }
  auto clearance = [&](const char* what, const io::SimClearance& c) {
    s << "  " << what;
    if (!c.measured) {
      s << "not measured\n";
      return;
    }
    s << Mm(c.distance) << " at " << Secs(c.time) << " (";
    for (std::size_t i = 0; i < c.arms.size(); ++i) {
      s << (i ? ", " : "") << c.arms[i] << (i < c.links.size() ? " " + c.links[i] : "");
    }
    for (std::size_t i = c.arms.size(); i < c.links.size(); ++i) s << ", " << c.links[i];
    s << ")\n";
  };
  clearance("min arm clearance      ", report.min_arm_clearance);
  clearance("min object clearance   ", report.min_object_clearance);
  for (const auto& a : report.arms) {
    s << "  arm " << a.name << ": busy " << Secs(a.busy) << ", waiting " << Secs(a.waiting)
      << ", idle " << Secs(a.idle) << ", " << a.steps.size() << " steps, TCP path "
      << Fixed(a.path_length, 3) << " m\n";
  }
  s << "  violations             " << report.violations.size() << "\n";
  for (const auto& v : report.violations)
    s << "    [" << io::ViolationKindName(v.kind) << "] " << v.message << "\n";
  s << "  warnings               " << report.warnings.size() << "\n";
  for (const auto& w : report.warnings) s << "    " << w << "\n";
  s << "  samples                " << report.samples << " (" << distance_queries
    << " distance queries)\n"
    << "  wall time              " << Fixed(wall_time * 1000.0, 2) << " ms\n";
  return s.str();
}

SimulationSummary Simulate(const Cell& cell, const io::Scene& scene, const io::Program& program,
                           const SimOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  SimulationSummary summary;
  io::SimReport& report = summary.report;
  report.cell = program.cell;
  report.scene_sha256 = program.scene_sha256;
  report.options = options.ToJson();
  report.planned_makespan = program.Makespan();
  auto finish = [&](SimStatus status, std::string message) {
    summary.status = status;
    summary.message = std::move(message);
    report.message = summary.message;
    switch (status) {
      case SimStatus::kOk:
        report.verdict = io::SimVerdict::kOk;
        break;
      case SimStatus::kUnsafe:
        report.verdict = io::SimVerdict::kUnsafe;
        break;
      case SimStatus::kIncorrect:
        report.verdict = io::SimVerdict::kIncorrect;
        break;
      default:
        report.verdict = io::SimVerdict::kError;
        break;
    }
    summary.wall_time =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    report.wall_time = summary.wall_time;
    return summary;
  };
  auto mismatch = [&](const std::string& message) {
    SimViolation v;
    v.kind = ViolationKind::kMismatch;
    v.message = message;
    report.violations.push_back(v);
    return finish(SimStatus::kMismatch, message);
  };

  std::string error;
  if (!options.IsValid(&error))
    return finish(SimStatus::kInvalidOptions, "invalid options: " + error);
  try {
    io::ValidateProgram(program, "program");
  } catch (const std::exception& e) {
    return mismatch(std::string("the program breaks the format's rules: ") + e.what());
  }

  // ---- The program must fit the cell and the scene. ------------------------------------------
  if (program.cell != cell.description().name) {
    return mismatch("the program is for cell \"" + program.cell + "\", this is \"" +
                    cell.description().name + "\"");
  }
  if (options.check_scene_digest && program.scene_sha256 != io::SceneDigest(scene)) {
    return mismatch("the program was planned for another scene (scene_sha256 " +
                    program.scene_sha256.substr(0, 12) + "..., this scene " +
                    io::SceneDigest(scene).substr(0, 12) + "...)");
  }
  const int num_arms = static_cast<int>(cell.arms().size());
  std::vector<Track> tracks(num_arms);
  for (int a = 0; a < num_arms; ++a) tracks[a].arm = &cell.true_arms()[a];
  for (std::size_t p = 0; p < program.arms.size(); ++p) {
    const io::ArmProgram& ap = program.arms[p];
    const int a = cell.ArmIndex(ap.name);
    if (a < 0) {
      std::string names;
      for (const auto& arm : cell.arms()) names += (names.empty() ? "" : ", ") + arm.name();
      return mismatch("the program drives arm \"" + ap.name + "\", which the cell lacks (it has " +
                      names + ")");
    }
    if (ap.joint_names != cell.arms()[a].model.joint_names()) {
      return mismatch("arm " + ap.name + ": joint_names differ from the arm's URDF joints");
    }
    tracks[a].program_arm = static_cast<int>(p);
    if ((ap.home - cell.arms()[a].home()).cwiseAbs().maxCoeff() > io::kProgramJointTolerance) {
      report.warnings.push_back(ap.name + " starts away from the cell's home configuration");
    }
  }

  // ---- The executed timeline. ----------------------------------------------------------------
  std::vector<double> time_scale(program.arms.size(), 1.0);
  for (const auto& [name, factor] : options.arm_time_scale) {
    const int p = program.ArmIndex(name);
    if (p < 0)
      return mismatch("arm_time_scale names arm \"" + name + "\", which the program lacks");
    time_scale[p] = factor;
  }
  const bool stretched = !options.arm_time_scale.empty();
  const ExecutedSchedule schedule = ExecuteSchedule(program, time_scale);
  if (!schedule.complete) {
    SimViolation v;
    v.kind = ViolationKind::kDeadlock;
    v.time = v.end_time = v.worst_time = schedule.deadlock_time;
    for (const auto& [arm, step] : schedule.cycle) v.arms.push_back(program.arms[arm].name);
    v.step = schedule.cycle.front().second;
    v.message = schedule.message;
    report.violations.push_back(v);
  }
  report.makespan = schedule.makespan;
  for (std::size_t p = 0; p < program.arms.size() && !stretched; ++p) {
    for (std::size_t k = 0; k < schedule.steps[p].size(); ++k) {
      const double shift = schedule.Shift(program, static_cast<int>(p), static_cast<int>(k));
      if (std::abs(shift) > options.timing_tolerance) {
        report.warnings.push_back(program.arms[p].name + " step " + std::to_string(k) + " runs " +
                                  Secs(std::abs(shift)) + (shift > 0 ? " later" : " earlier") +
                                  " than planned (at " + Secs(schedule.steps[p][k].start) +
                                  "): a wait's stated times disagree with the awaited step");
        break;  // the first per arm; the rest follow from it
      }
    }
  }

  // Keyframes per arm and world events.
  std::vector<Event> events;
  for (int a = 0; a < num_arms; ++a) {
    Track& tr = tracks[a];
    if (tr.program_arm < 0) {
      tr.Add(0.0, tr.arm->home());
      continue;
    }
    static_cast<JointTrack&>(tr) =
        ExecutedTrack(program, schedule, tr.program_arm, time_scale[tr.program_arm]);
    const io::ArmProgram& ap = program.arms[tr.program_arm];
    const auto& executed = schedule.steps[tr.program_arm];
    for (std::size_t k = 0; k < executed.size(); ++k) {
      const StepType type = ap.steps[k].type;
      if (type == StepType::kGrasp || type == StepType::kRelease) {
        events.push_back({executed[k].start, a, static_cast<int>(k)});
      }
    }
  }
  io::StableSort(events.begin(), events.end(),
                 [](const Event& x, const Event& y) { return x.time < y.time; });

  // ---- Joint limits, speeds and accelerations (per arm, from its samples). -------------------
  std::vector<SimViolation>& violations = report.violations;
  for (int a = 0; a < num_arms; ++a) {
    const Track& tr = tracks[a];
    if (tr.program_arm < 0) continue;
    const io::ArmProgram& ap = program.arms[tr.program_arm];
    const RobotModel& model = tr.arm->model;
    const auto& executed = schedule.steps[tr.program_arm];
    bool left_range = false;
    std::vector<double> run_t;
    std::vector<Joints> run_q;
    std::vector<int> run_step;
    auto flush_run = [&] {
      if (run_t.size() >= 2) {
        const LimitExcess e =
            FindLimitExcess(run_t, run_q, model.max_velocity(), model.max_acceleration(),
                            options.speed_limit_fraction, options.check_acceleration);
        if (e.found) {
          SimViolation v;
          v.kind = e.acceleration ? ViolationKind::kJointAcceleration : ViolationKind::kJointSpeed;
          v.time = v.end_time = v.worst_time = e.time;
          v.arms = {ap.name};
          v.links = {model.joint_names()[e.joint]};
          v.step = run_step[std::min<std::size_t>(e.sample, run_step.size() - 1)];
          v.distance = e.value;
          v.limit = e.limit;
          v.where = tr.arm->TcpInWorld(run_q[e.sample]);
          v.message = At(e.time) + ": " + ap.name + " step " + std::to_string(*v.step) + ": " +
                      model.joint_names()[e.joint] + " " +
                      (e.acceleration ? "accelerates at " + Fixed(e.value, 2) + " rad/s^2, limit " +
                                            Fixed(e.limit, 2) + " rad/s^2"
                                      : "moves at " + Fixed(e.value, 3) + " rad/s, limit " +
                                            Fixed(e.limit, 3) + " rad/s") +
                      " (" + Fixed(options.speed_limit_fraction * 100.0, 0) + " % of rated)";
          violations.push_back(v);
        }
      }
      run_t.clear();
      run_q.clear();
      run_step.clear();
    };
    for (std::size_t k = 0; k < executed.size(); ++k) {
      const io::ProgramStep& s = ap.steps[k];
      if (s.type != StepType::kMove) {
        flush_run();  // the arm is at rest during any other step
        continue;
      }
      const double scale = time_scale[tr.program_arm];
      bool limit_reported = false;  // one limit violation per step says what is wrong
      for (std::size_t i = 0; i < s.trajectory.t.size(); ++i) {
        const Joints& q = s.trajectory.q[i];
        const double t = executed[k].start + scale * (s.trajectory.t[i] - s.t_start);
        if (!(i == 0 && !run_t.empty())) {  // consecutive moves share their boundary sample
          run_t.push_back(t);
          run_q.push_back(q);
          run_step.push_back(static_cast<int>(k));
        }
        for (int j = 0; j < RobotModel::kNumJoints && !limit_reported; ++j) {
          const bool low = q[j]<model.lower()[j] - 1e-9, high = q[j]> model.upper()[j] + 1e-9;
          if (low || high) {
            SimViolation v;
            v.kind = ViolationKind::kJointLimit;
            v.time = v.end_time = v.worst_time = t;
            v.arms = {ap.name};
            v.links = {model.joint_names()[j]};
            v.step = static_cast<int>(k);
            v.distance = low ? model.lower()[j] - q[j] : q[j] - model.upper()[j];
            v.limit = low ? model.lower()[j] : model.upper()[j];
            v.where = tr.arm->TcpInWorld(q);
            v.message = At(t) + ": " + ap.name + " step " + std::to_string(k) + ": " +
                        model.joint_names()[j] + " = " + Fixed(q[j], 4) + " rad is beyond its " +
                        (low ? "lower" : "upper") + " limit " + Fixed(*v.limit, 4) + " rad";
            violations.push_back(v);
            limit_reported = true;
          }
        }
        if (!left_range && !tr.arm->WithinWorkingRange(q, 1e-6)) {
          left_range = true;
          report.warnings.push_back(ap.name + " leaves its working joint range (the learnt " +
                                    "models' domain) at " + Secs(t) + " in step " +
                                    std::to_string(k));
        }
      }
    }
    flush_run();
  }

  // ---- The time grid. --------------------------------------------------------------------------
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
  {
    std::vector<double> fine;
    fine.reserve(grid.size());
    std::vector<Track> probe = tracks;  // own cursors
    std::vector<Joints> previous(num_arms), now(num_arms);
    for (int a = 0; a < num_arms; ++a) previous[a] = probe[a].At(grid.front());
    fine.push_back(grid.front());
    for (std::size_t i = 1; i < grid.size(); ++i) {
      double largest = 0.0;
      for (int a = 0; a < num_arms; ++a) {
        now[a] = probe[a].At(grid[i]);
        largest = std::max(largest, (now[a] - previous[a]).cwiseAbs().maxCoeff());
      }
      const int pieces = static_cast<int>(std::ceil(largest / options.max_joint_step - 1e-6));
      for (int p = 1; p < pieces; ++p) {
        fine.push_back(grid[i - 1] + (grid[i] - grid[i - 1]) * p / pieces);
      }
      fine.push_back(grid[i]);
      std::swap(previous, now);
    }
    grid.swap(fine);
  }

  // ---- Walk the grid.
  // -----------------------------------------------------------------------------
  std::optional<World> built_world;
  try {
    built_world.emplace(scene, cell.catalogue(), cell.tray(), num_arms, options.world);
  } catch (const std::exception& e) {
    return mismatch(std::string("the scene does not fit the cell's catalogue: ") + e.what());
  }
  World& world = *built_world;
  const Box table = TableBox(cell.tray());
  std::vector<std::vector<PlacedCapsule>> placed(num_arms);
  std::vector<std::string> part_names(num_arms);
  std::vector<Joints> last_q(num_arms);
  std::vector<bool> evaluated_once(num_arms, false);
  std::vector<Eigen::Isometry3d> world_from_tcp(num_arms, Eigen::Isometry3d::Identity());
  std::vector<std::size_t> step_cursor(num_arms, 0);
  summary.trace_arms.resize(num_arms);
  summary.trace_times.resize(num_arms);
  summary.tcp_traces.resize(num_arms);
  for (int a = 0; a < num_arms; ++a) summary.trace_arms[a] = cell.arms()[a].name();
  std::vector<double> path_length(num_arms, 0.0);
  std::vector<Eigen::Vector3d> last_tcp(num_arms, Eigen::Vector3d::Zero());
  std::vector<bool> have_tcp(num_arms, false);
  std::vector<std::string> inserted_log;  // "fuse3 -> stand1/h2"
  std::vector<std::vector<std::string>> stand_inserted(world.objects().size());
  std::set<std::pair<int, int>> failed_steps;  // (program arm, step)

  // The step of track a running at time t (monotone in t).
  auto step_at = [&](int a, double t) -> std::optional<int> {
    const Track& tr = tracks[a];
    if (tr.program_arm < 0) return std::nullopt;
    const auto& ex = schedule.steps[tr.program_arm];
    if (ex.empty()) return std::nullopt;
    std::size_t& c = step_cursor[a];
    // A step runs over (start, end]: a sample at a boundary belongs to the step ending there
    // (the configuration a move arrives at is that move's doing).
    while (c + 1 < ex.size() && ex[c].end < t - kTimeEpsilon) ++c;
    return ex[c].index;
  };
  auto arm_name = [&](int a) -> const std::string& { return cell.arms()[a].name(); };
  auto pose_of = [&](int a, const Joints& q) {
    const Arm& arm = cell.true_arms()[a];
    return Eigen::Isometry3d(arm.world_from_base * arm.model.BaseFromTcp(q));
  };

  std::vector<Track> cursor_tracks = tracks;
  EpisodeRecorder episodes(&violations);
  io::SimClearance& arm_min = report.min_arm_clearance;
  io::SimClearance& object_min = report.min_object_clearance;
  arm_min.distance = object_min.distance = kInfinity;
  std::size_t next_event = 0;
  int queries = 0;
  RobotModel::Frames frames;

  for (std::size_t gi = 0; gi < grid.size(); ++gi) {
    const double t = grid[gi];
    // World events at or before t (grasps and releases happen while the arm is still).
    bool world_changed = gi == 0;
    while (next_event < events.size() && events[next_event].time <= t + kTimeEpsilon) {
      const Event& ev = events[next_event++];
      const Track& tr = cursor_tracks[ev.track];
      const io::ArmProgram& ap = program.arms[tr.program_arm];
      const io::ProgramStep& s = ap.steps[ev.step];
      const Joints q = cursor_tracks[ev.track].At(ev.time);
      const Eigen::Isometry3d tcp = pose_of(ev.track, q);
      const ExecutedStep& ex = schedule.steps[tr.program_arm][ev.step];
      const bool grasp = s.type == StepType::kGrasp;
      WorldAction result;
      if (ex.end - ex.start < options.min_gripper_time - 1e-9) {
        result.message = std::string(grasp ? "the grasp" : "the release") + " lasts " +
                         Secs(ex.end - ex.start) + ", the gripper needs " +
                         Secs(options.min_gripper_time);
      } else if (grasp) {
        result = world.Grasp(ev.track, s.object, tcp);
      } else {
        result = world.Release(ev.track, s.object, s.hole.value_or(""), tcp);
        if (result.ok && s.hole) {
          const int h = world.FindHole(*s.hole);
          const std::string entry = s.object + " -> " + *s.hole;
          stand_inserted[world.holes()[h].stand].push_back(entry);
          inserted_log.push_back(entry);
        }
      }
      world_changed = true;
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
        v.message = At(ex.start) + ": " + ap.name + " step " + std::to_string(ev.step) + ", " +
                    what + " fails: " + result.message;
        violations.push_back(v);
        failed_steps.insert({tr.program_arm, ev.step});
      }
      const double stated = (s.tcp - tcp.translation()).norm();
      if (stated > options.stated_tcp_tolerance) {
        report.warnings.push_back(ap.name + " step " + std::to_string(ev.step) + " (" + what +
                                  "): the stated TCP is " + Mm(stated) + " from the true TCP");
      }
    }

    // Configurations; skip the sample when nothing moved.
    bool moved = world_changed;
    std::vector<Joints> q(num_arms);
    for (int a = 0; a < num_arms; ++a) {
      q[a] = cursor_tracks[a].At(t);
      if (!evaluated_once[a] || q[a] != last_q[a]) moved = true;
    }
    if (!moved) {
      episodes.Extend(t);
      continue;
    }
    ++report.samples;
    for (int a = 0; a < num_arms; ++a) {
      const Arm& arm = cell.true_arms()[a];
      const bool recompute = !evaluated_once[a] || q[a] != last_q[a] || world_changed;
      last_q[a] = q[a];
      evaluated_once[a] = true;
      if (!recompute) continue;
      arm.model.ForwardKinematics(q[a], &frames);
      const Eigen::Isometry3d tcp = arm.world_from_base * frames[RobotModel::kTcpFrame];
      world_from_tcp[a] = tcp;
      world.MoveHeld(a, tcp);
      auto& caps = placed[a];
      caps.clear();
      const auto& link_caps = arm.model.capsules();
      for (int c = 0; c < static_cast<int>(link_caps.size()); ++c) {
        const Capsule local = arm.model.CapsuleAt(c, frames);
        PlacedCapsule p;
        p.capsule =
            Capsule{arm.world_from_base * local.a, arm.world_from_base * local.b, local.radius};
        p.name = &link_caps[c].name;
        Bound(&p);
        caps.push_back(p);
      }
      const int held = world.HeldBy(a);
      if (held >= 0) {
        part_names[a] = "part:" + world.objects()[held].id;
        PlacedCapsule p;
        p.capsule = world.PartCapsule(held);
        p.name = &part_names[a];
        p.part = true;
        Bound(&p);
        caps.push_back(p);
      }
      if (have_tcp[a]) path_length[a] += (tcp.translation() - last_tcp[a]).norm();
      last_tcp[a] = tcp.translation();
      have_tcp[a] = true;
      if (options.record_traces) {
        summary.trace_times[a].push_back(t);
        summary.tcp_traces[a].push_back(tcp.translation());
      }
    }

    // Arm against arm: every capsule of one against every capsule of the other.
    for (int a = 0; a < num_arms; ++a) {
      for (int b = a + 1; b < num_arms; ++b) {
        double worst = kInfinity;
        const PlacedCapsule *wa = nullptr, *wb = nullptr;
        for (const PlacedCapsule& ca : placed[a]) {
          for (const PlacedCapsule& cb : placed[b]) {
            const double bound = (ca.centre - cb.centre).norm() - ca.bound - cb.bound;
            if (bound >= options.arm_arm_margin && bound >= arm_min.distance && bound >= worst) {
              continue;
            }
            ++queries;
            const double d = CapsuleDistance(ca.capsule, cb.capsule);
            if (d < arm_min.distance) {
              arm_min.measured = true;
              arm_min.distance = d;
              arm_min.time = t;
              arm_min.arms = {arm_name(a), arm_name(b)};
              arm_min.links = {*ca.name, *cb.name};
            }
            if (d < worst) worst = d, wa = &ca, wb = &cb;
          }
        }
        if (wa != nullptr && worst < options.arm_arm_margin) {
          SimViolation v;
          v.kind = ViolationKind::kArmArm;
          v.arms = {arm_name(a), arm_name(b)};
          v.links = {*wa->name, *wb->name};
          v.step = step_at(a, t);
          v.limit = options.arm_arm_margin;
          v.where = 0.5 * (wa->centre + wb->centre);
          v.message = At(t) + ": " + arm_name(a) + " " + *wa->name + " and " + arm_name(b) + " " +
                      *wb->name + " " + Apart(worst) + " (margin " + Mm(options.arm_arm_margin) +
                      ")";
          episodes.Offend("arm-arm/" + arm_name(a) + "/" + arm_name(b), t, worst, v);
        }
      }
    }

    // Arms and held parts against the table and the static objects.
    auto note_object_clearance = [&](double d, int a, const std::string& link,
                                     const std::string& what) {
      if (d < object_min.distance) {
        object_min.measured = true;
        object_min.distance = d;
        object_min.time = t;
        object_min.arms = {arm_name(a)};
        object_min.links = {link, what};
      }
    };
    const int num_objects = static_cast<int>(world.objects().size());
    for (int a = 0; a < num_arms; ++a) {
      const int held = world.HeldBy(a);
      double table_worst = kInfinity;
      const PlacedCapsule* table_capsule = nullptr;
      for (const PlacedCapsule& c : placed[a]) {
        if (c.part) continue;
        const double low = std::min(c.capsule.a.z(), c.capsule.b.z()) - c.capsule.radius;
        if (low < std::max(options.arm_table_margin, object_min.distance)) {
          ++queries;
          const double d = CapsuleBoxDistance(c.capsule, table);
          note_object_clearance(d, a, *c.name, "table");
          if (d < table_worst) table_worst = d, table_capsule = &c;
        }
      }
      if (table_capsule != nullptr && table_worst < options.arm_table_margin) {
        SimViolation v;
        v.kind = ViolationKind::kArmTable;
        v.arms = {arm_name(a)};
        v.links = {*table_capsule->name, "table"};
        v.step = step_at(a, t);
        v.limit = options.arm_table_margin;
        v.where = table_capsule->centre;
        v.message = At(t) + ": " + arm_name(a) + " " + *table_capsule->name + " and the table " +
                    Apart(table_worst) + " (margin " + Mm(options.arm_table_margin) + ")";
        episodes.Offend("arm-table/" + arm_name(a), t, table_worst, v);
      }
      for (int o = 0; o < num_objects; ++o) {
        const WorldObject& obj = world.objects()[o];
        if (!obj.IsStatic()) continue;
        Eigen::Vector3d centre;
        double radius = 0.0;
        world.BoundingSphere(o, &centre, &radius);
        double worst = kInfinity;
        const PlacedCapsule* worst_capsule = nullptr;
        const auto own = options.object_margins.find(obj.id);
        const double extra = own != options.object_margins.end() ? own->second : 0.0;
        for (const PlacedCapsule& c : placed[a]) {
          const double margin =
              extra + (c.part ? options.part_object_margin : options.arm_object_margin);
          const double bound = (c.centre - centre).norm() - c.bound - radius;
          if (bound >= margin && bound >= object_min.distance) continue;
          ++queries;
          const double d =
              c.part ? world.PartToObject(held, o) : world.CapsuleToObject(c.capsule, o);
          if (!std::isfinite(d)) continue;  // a part entering its hole
          note_object_clearance(d, a, *c.name, "object:" + obj.id);
          if (d < margin && d - margin < worst) {
            worst = d - margin;
            worst_capsule = &c;
          }
        }
        if (worst_capsule != nullptr) {
          const bool part = worst_capsule->part;
          const double margin =
              extra + (part ? options.part_object_margin : options.arm_object_margin);
          const double d = worst + margin;
          SimViolation v;
          v.kind = part ? ViolationKind::kPartObject : ViolationKind::kArmObject;
          v.arms = {arm_name(a)};
          v.links = {*worst_capsule->name, "object:" + obj.id};
          v.step = step_at(a, t);
          v.limit = margin;
          v.where = worst_capsule->centre;
          v.message = At(t) + ": " + arm_name(a) + " " + *worst_capsule->name + " and " + obj.id +
                      " " + Apart(d) + " (margin " + Mm(margin) + ")";
          episodes.Offend(
              std::string(part ? "part-object/" : "arm-object/") + arm_name(a) + "/" + obj.id, t, d,
              v);
        }
      }
      if (held >= 0) {
        const double above = world.PartAboveTable(held);
        note_object_clearance(above, a, part_names[a], "table");
        if (above < -options.world.contact_tolerance) {
          SimViolation v;
          v.kind = ViolationKind::kPartTable;
          v.arms = {arm_name(a)};
          v.links = {part_names[a], "table"};
          v.step = step_at(a, t);
          v.limit = options.world.contact_tolerance;
          v.where = world.objects()[held].Bottom();
          v.message = At(t) + ": " + arm_name(a) + " pushes " + world.objects()[held].id + " " +
                      Mm(-above) + " into the table (tolerance " +
                      Mm(options.world.contact_tolerance) + ")";
          episodes.Offend("part-table/" + arm_name(a), t, above, v);
        }
      }
    }
    episodes.EndSample();
  }
  summary.distance_queries = queries;
  if (!arm_min.measured) arm_min = io::SimClearance{};
  if (!object_min.measured) object_min = io::SimClearance{};

  // ---- Report. ---------------------------------------------------------------------------------
  io::StableSort(violations.begin(), violations.end(),
                 [](const SimViolation& x, const SimViolation& y) { return x.time < y.time; });
  for (int a = 0; a < num_arms; ++a) {
    io::SimArmRecord rec;
    rec.name = arm_name(a);
    rec.path_length = path_length[a];
    const int p = tracks[a].program_arm;
    if (p >= 0) {
      const io::ArmProgram& ap = program.arms[p];
      for (std::size_t k = 0; k < schedule.steps[p].size(); ++k) {
        const io::ProgramStep& s = ap.steps[k];
        const ExecutedStep& e = schedule.steps[p][k];
        io::SimStepRecord sr;
        sr.index = s.index;
        sr.type = io::StepTypeName(s.type);
        sr.start = e.start;
        sr.end = e.end;
        sr.planned_start = s.t_start;
        sr.planned_end = s.t_end;
        switch (s.type) {
          case StepType::kMove:
            break;
          case StepType::kGrasp:
            sr.label = s.object;
            break;
          case StepType::kRelease:
            sr.label = s.object + " -> " + s.hole.value_or("tray");
            break;
          case StepType::kWait:
            sr.label = s.wait_arm + "#" + std::to_string(s.wait_step);
            break;
        }
        sr.ok = failed_steps.count({p, static_cast<int>(k)}) == 0;
        (s.type == StepType::kWait ? rec.waiting : rec.busy) += e.end - e.start;
        rec.steps.push_back(sr);
      }
    }
    for (const SimViolation& v : violations) {
      if (!v.step || v.arms.empty() || v.arms[0] != rec.name) continue;
      for (auto& sr : rec.steps) {
        if (sr.index == *v.step) sr.ok = false;
      }
    }
    rec.idle = std::max(0.0, report.makespan - rec.busy - rec.waiting);
    report.arms.push_back(rec);
  }
  for (std::size_t o = 0; o < world.objects().size(); ++o) {
    const WorldObject& obj = world.objects()[o];
    if (!obj.IsStand()) continue;
    io::SimStandRecord st;
    st.stand = obj.id;
    for (const WorldHole& h : world.holes()) {
      if (h.stand != static_cast<int>(o)) continue;
      ++st.holes;
      st.filled_before += h.hole.filled ? 1 : 0;
      st.filled_after += h.part >= 0 ? 1 : 0;
    }
    st.inserted = stand_inserted[o];
    st.complete = st.holes > 0 && st.filled_after == st.holes;
    report.assemblies_completed += st.complete ? 1 : 0;
    report.stands.push_back(st);
  }
  report.parts_inserted = static_cast<int>(inserted_log.size());
  for (int a = 0; a < num_arms; ++a) {
    if (world.HeldBy(a) >= 0) {
      report.warnings.push_back(arm_name(a) + " still holds " +
                                world.objects()[world.HeldBy(a)].id + " at the end");
    }
  }
  summary.final_scene = world.AsScene();

  // Verdict: the worst class of violation decides; the message names the first in time.
  SimStatus status = SimStatus::kOk;
  for (const SimViolation& v : violations) {
    switch (io::VerdictOf(v.kind)) {
      case io::SimVerdict::kError:
        status = SimStatus::kDeadlock;
        break;
      case io::SimVerdict::kUnsafe:
        if (status != SimStatus::kDeadlock) status = SimStatus::kUnsafe;
        break;
      case io::SimVerdict::kIncorrect:
        if (status == SimStatus::kOk) status = SimStatus::kIncorrect;
        break;
      case io::SimVerdict::kOk:
        break;
    }
  }
  if (violations.empty()) {
    std::ostringstream m;
    m << "safe and correct: " << report.parts_inserted << " parts inserted, makespan "
      << Secs(report.makespan);
    if (arm_min.measured) m << ", min arm clearance " << Mm(arm_min.distance);
    return finish(SimStatus::kOk, m.str());
  }
  // A deadlock is reported first: nothing after it runs.
  for (const SimViolation& v : violations) {
    if (v.kind == ViolationKind::kDeadlock) return finish(status, v.message);
  }
  return finish(status, violations.front().message);
}

}  // namespace bodyspace::hw
