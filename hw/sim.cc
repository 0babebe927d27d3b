#include "hw/sim.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>
#include <sstream>

#include "hw/sim_internal.h"
#include "hw/sim_schedule.h"
#include "io/stable_sort.h"

// Simulate runs the phases of hw/sim_internal.h in turn: the program must fit the cell and the
// scene; the executed timeline (waits, deadlocks); every arm's joint motion; the walk over the
// time grid in the tracked world; then the report's records and the verdict.

namespace bodyspace::hw {
namespace {

using io::SimViolation;
using io::StepType;
using io::ViolationKind;
using sim_internal::Event;
using sim_internal::GridWalk;
using sim_internal::Mm;
using sim_internal::Secs;
using sim_internal::Track;

// Per arm: its executed steps against the planned ones, busy, waiting and idle time; per stand:
// its holes filled before and after.
void RecordArmsAndStands(const Cell& cell, const io::Program& program,
                         const ExecutedSchedule& schedule, const std::vector<Track>& tracks,
                         const GridWalk& walk, const World& world, io::SimReport* report) {
  const std::vector<SimViolation>& violations = report->violations;
  for (int a = 0; a < static_cast<int>(tracks.size()); ++a) {
    io::SimArmRecord rec;
    rec.name = cell.arms()[a].name();
    rec.path_length = walk.path_length(a);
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
        sr.ok = !walk.StepFailed(p, static_cast<int>(k));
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
    rec.idle = std::max(0.0, report->makespan - rec.busy - rec.waiting);
    report->arms.push_back(rec);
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
    st.inserted = walk.inserted_into(static_cast<int>(o));
    st.complete = st.holes > 0 && st.filled_after == st.holes;
    report->assemblies_completed += st.complete ? 1 : 0;
    report->stands.push_back(st);
  }
  report->parts_inserted = walk.parts_inserted();
  for (int a = 0; a < static_cast<int>(tracks.size()); ++a) {
    if (world.HeldBy(a) >= 0) {
      report->warnings.push_back(cell.arms()[a].name() + " still holds " +
                                 world.objects()[world.HeldBy(a)].id + " at the end");
    }
  }
}

// The worst class of violation decides.
SimStatus Verdict(const std::vector<SimViolation>& violations) {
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
  return status;
}

}  // namespace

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

  sim_internal::CheckJointMotion(tracks, program, schedule, time_scale, options, &report);
  const std::vector<double> grid = sim_internal::TimeGrid(tracks, schedule, options.max_joint_step);

  std::optional<World> built_world;
  try {
    built_world.emplace(scene, cell.catalogue(), cell.tray(), num_arms, options.world);
  } catch (const std::exception& e) {
    return mismatch(std::string("the scene does not fit the cell's catalogue: ") + e.what());
  }
  World& world = *built_world;
  GridWalk walk(cell, program, schedule, tracks, options, &world, &summary);
  walk.Run(grid, events);

  std::vector<SimViolation>& violations = report.violations;
  io::StableSort(violations.begin(), violations.end(),
                 [](const SimViolation& x, const SimViolation& y) { return x.time < y.time; });
  RecordArmsAndStands(cell, program, schedule, tracks, walk, world, &report);
  summary.final_scene = world.AsScene();

  // The message names the first violation in time.
  const SimStatus status = Verdict(violations);
  if (violations.empty()) {
    std::ostringstream m;
    m << "safe and correct: " << report.parts_inserted << " parts inserted, makespan "
      << Secs(report.makespan);
    if (report.min_arm_clearance.measured)
      m << ", min arm clearance " << Mm(report.min_arm_clearance.distance);
    return finish(SimStatus::kOk, m.str());
  }
  // A deadlock is reported first: nothing after it runs.
  for (const SimViolation& v : violations) {
    if (v.kind == ViolationKind::kDeadlock) return finish(status, v.message);
  }
  return finish(status, violations.front().message);
}

}  // namespace bodyspace::hw
