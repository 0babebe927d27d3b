#include "plan/engineered_planner.h"

#include <algorithm>
#include <chrono>
#include <map>
#include <sstream>

#include "hw/sim_program_builder.h"
#include "io/error.h"
#include "io/stable_sort.h"

namespace bodyspace::plan {

bool EngineeredPlannerOptions::IsValid(std::string* error) const {
  std::string nested;
  if (!cell.IsValid(&nested)) {
    if (error != nullptr) *error = "cell." + nested;
    return false;
  }
  if (max_sub_tasks < 1) {
    if (error != nullptr) *error = "max_sub_tasks: must be >= 1";
    return false;
  }
  return true;
}

bool ScheduleTasks(EngineeredCell& cell, const std::vector<CellTask>& tasks, CellSchedule* schedule,
                   std::string* why) {
  schedule->tasks = tasks;
  schedule->cycles.clear();
  schedule->task_of.clear();
  schedule->makespan = 0.0;
  CellClock clock;
  clock.arm_free.assign(cell.num_arms(), 0.0);
  std::vector<const MotionCycle*> cycles;
  for (int t = 0; t < static_cast<int>(tasks.size()); ++t) {
    if (!cell.TaskCycles(tasks[t], &cycles, why)) return false;
    double ready = 0.0;
    int ready_from = -1;
    for (const MotionCycle* c : cycles) {
      const int index = static_cast<int>(schedule->cycles.size());
      const Dispatched d = EngineeredCell::Dispatch(*c, index, ready, ready_from, &clock);
      ready = d.release_end;
      ready_from = index;
      schedule->makespan = std::max(schedule->makespan, d.end);
      schedule->cycles.push_back(d);
      schedule->task_of.push_back(t);
    }
  }
  return true;
}

PlanResult ScheduleToPlan(EngineeredCell& cell, const io::Scene& scene,
                          const CellSchedule& schedule) {
  PlanResult result;
  hw::ProgramBuilder builder(cell.cell(), scene, cell.options().timing);
  const int n = static_cast<int>(schedule.cycles.size());
  std::vector<int> release_index(n, -1), leave_index(n, -1);
  for (int k = 0; k < n; ++k) {
    const Dispatched& d = schedule.cycles[k];
    const MotionCycle& c = *d.cycle;
    const CellTask& task = schedule.tasks[schedule.task_of[k]];
    const EngineeredCell::Part& part = cell.parts()[task.part];
    const std::string& name = cell.ArmName(c.arm);
    const bool drop = task.pickup_arm >= 0 && c.arm == task.arm && k + 1 < n &&
                      schedule.task_of[k + 1] == schedule.task_of[k];
    SubTask s;
    s.arm = c.arm;
    s.arm_name = name;
    s.part = part.id;
    s.relocation = drop;
    if (drop) s.for_arm = cell.ArmName(task.pickup_arm);
    if (!drop) s.hole = cell.holes()[task.hole].geometry.name;
    s.grasp_tcp = c.grasp_tcp;
    s.release_tcp = c.release_tcp;
    s.decided_at = d.start;
    s.first_step = static_cast<int>(builder.ArmSteps(name).steps.size());
    auto wait_for = [&](int other, int step, double seconds, const char* reason) {
      const std::string& other_name = cell.ArmName(schedule.cycles[other].cycle->arm);
      builder.WaitFor(name, other_name, step);
      if (s.waited_for.empty()) {
        s.waited_for = other_name + "#" + std::to_string(step);
        s.wait_reason = reason;
      }
      s.waited += seconds;
    };
    if (d.home_wait > 0.0 && d.home_wait_for >= 0) {
      wait_for(d.home_wait_for, release_index[d.home_wait_for], d.home_wait, "part");
    }
    s.t_start = builder.Now(name);
    for (int i = 0; i < static_cast<int>(c.steps.size()); ++i) {
      const CycleStep& step = c.steps[i];
      if (i == c.enter && d.mutex_wait > 0.0 && d.mutex_wait_for >= 0) {
        wait_for(d.mutex_wait_for, leave_index[d.mutex_wait_for], d.mutex_wait, "zone");
      }
      switch (step.type) {
        case io::StepType::kMove:
          builder.MoveAlong(name, step.path);
          break;
        case io::StepType::kGrasp:
          builder.Grasp(name, part.id, step.tcp, cell.options().gripper_time);
          break;
        case io::StepType::kRelease: {
          std::optional<std::string> hole;
          if (!drop) hole = cell.holes()[task.hole].geometry.name;
          builder.Release(name, part.id, hole, step.tcp, cell.options().gripper_time);
          break;
        }
        case io::StepType::kWait:
          break;
      }
      const int last = static_cast<int>(builder.ArmSteps(name).steps.size()) - 1;
      if (i == c.release_step) release_index[k] = last;
      if (i == c.leave) leave_index[k] = last;
    }
    s.t_end = builder.Now(name);
    s.last_step = static_cast<int>(builder.ArmSteps(name).steps.size()) - 1;
    result.sub_tasks.push_back(std::move(s));
  }
  result.CountSubTasks();
  result.program = builder.Build();
  result.makespan = result.program.Makespan();
  return result;
}

std::vector<int> PreferredHoles(EngineeredCell& cell, int a, int part,
                                const std::vector<char>& taken,
                                const std::map<std::string, int>& remaining) {
  const EngineeredCell::Part& p = cell.parts()[part];
  const std::string& kind = p.kind->name;
  auto is_taken = [&](int h) { return taken[h] != 0 || cell.holes()[h].filled; };
  struct Group {
    std::vector<std::pair<double, int>> holes;
  };
  std::vector<std::pair<int, std::vector<int>>> started;  // (taken count, usable holes)
  std::vector<int> completable, fallback;
  int open_in_started = 0;
  std::vector<int> fresh;
  for (int s = 0; s < static_cast<int>(cell.stands().size()); ++s) {
    const EngineeredCell::Stand& stand = cell.stands()[s];
    if (stand.accepts != kind) continue;
    int n_taken = 0;
    for (int h : stand.holes) n_taken += is_taken(h);
    const int size = static_cast<int>(stand.holes.size());
    if (n_taken == size) continue;
    if (n_taken > 0) {
      open_in_started += size - n_taken;
      std::vector<int> usable;
      for (int h : stand.holes) {
        if (!is_taken(h) && cell.UsableHole(a, h, *p.kind)) usable.push_back(h);
      }
      started.push_back({n_taken, usable});
    } else {
      fresh.push_back(s);
    }
  }
  auto it = remaining.find(kind);
  const int left = it == remaining.end() ? 0 : it->second;
  for (int s : fresh) {
    const EngineeredCell::Stand& stand = cell.stands()[s];
    const int size = static_cast<int>(stand.holes.size());
    std::vector<int>& to = left - open_in_started >= size ? completable : fallback;
    for (int h : stand.holes) {
      if (cell.UsableHole(a, h, *p.kind)) to.push_back(h);
    }
  }
  auto distance = [&](int h) {
    return (cell.holes()[h].geometry.top.head<2>() - p.grasp.head<2>()).norm();
  };
  auto by_distance = [&](std::vector<int>* v) {
    io::StableSort(v->begin(), v->end(), [&](int x, int y) { return distance(x) < distance(y); });
  };
  io::StableSort(started.begin(), started.end(),
                 [](const auto& x, const auto& y) { return x.first > y.first; });
  std::vector<int> out;
  for (auto& [n_taken, usable] : started) {
    by_distance(&usable);
    out.insert(out.end(), usable.begin(), usable.end());
  }
  by_distance(&completable);
  by_distance(&fallback);
  out.insert(out.end(), completable.begin(), completable.end());
  out.insert(out.end(), fallback.begin(), fallback.end());
  return out;
}

EngineeredPlanner::EngineeredPlanner(const hw::Cell& cell, const EngineeredPlannerOptions& options)
    : cell_(cell), options_(options) {}

PlanResult EngineeredPlanner::Solve(const AssemblyProblem& problem) {
  const auto start = std::chrono::steady_clock::now();
  PlanResult result;
  std::string error;
  if (!options_.IsValid(&error)) {
    result.status = PlanStatus::kInvalidOptions;
    result.message = error;
    return result;
  }
  EngineeredCell cell(cell_, problem.scene, options_.cell);
  const int n = cell.num_arms();
  const auto& parts = cell.parts();
  auto excluded = [&](int a, int p) { return problem.Excluded(cell.ArmName(a), parts[p].id); };
  auto station = [&](int a) { return cell.arms()[a].TcpInWorld(cell.arms()[a].home()); };
  auto station_distance = [&](int a, int p) {
    return (parts[p].grasp.head<2>() - station(a).head<2>()).norm();
  };

  std::vector<std::vector<int>> queue(n);
  std::map<int, std::string> left;  // part -> reason
  std::map<std::string, int> remaining;
  for (int p = 0; p < static_cast<int>(parts.size()); ++p) {
    std::vector<int> allowed;
    for (int a = 0; a < n; ++a) {
      if (cell.UsablePart(a, p) && !excluded(a, p)) allowed.push_back(a);
    }
    if (allowed.empty()) {
      std::ostringstream why;
      for (int a = 0; a < n; ++a) {
        why << (a ? "; " : "") << cell.ArmName(a) << ": ";
        const auto& r = parts[p].reaching;
        if (excluded(a, p)) {
          why << "rejected by the cell simulator";
        } else if (std::find(r.begin(), r.end(), a) == r.end()) {
          why << cell.ReachWhy(a, p);
        } else {
          why << "in " << cell.ArmName(parts[p].owner) << "'s exclusive zone";
        }
      }
      left[p] = why.str();
      continue;
    }
    int owner = parts[p].owner;
    if (std::find(allowed.begin(), allowed.end(), owner) == allowed.end()) {
      owner = *std::min_element(allowed.begin(), allowed.end(), [&](int x, int y) {
        return station_distance(x, p) < station_distance(y, p);
      });
    }
    queue[owner].push_back(p);
    ++remaining[parts[p].kind->name];
  }
  auto sort_queue = [&](int a) {
    io::StableSort(queue[a].begin(), queue[a].end(),
                   [&](int x, int y) { return station_distance(a, x) < station_distance(a, y); });
  };
  for (int a = 0; a < n; ++a) sort_queue(a);

  std::vector<char> taken(cell.holes().size(), 0);
  // A hole whose detected pose is too uncertain takes no part.
  for (std::size_t h = 0; h < taken.size(); ++h) {
    if (problem.refused_holes.count(cell.holes()[h].geometry.name) != 0) taken[h] = 1;
  }
  std::vector<char> handed(parts.size(), 0);
  std::vector<CellTask> tasks;
  CellClock clock;
  clock.arm_free.assign(n, 0.0);
  std::vector<const MotionCycle*> cycles;
  int dispatched = 0;
  for (int guard = 0; guard < options_.max_sub_tasks * 4; ++guard) {
    int a = -1;
    for (int k = 0; k < n; ++k) {
      if (queue[k].empty()) continue;
      if (a < 0 || clock.arm_free[k] < clock.arm_free[a]) a = k;
    }
    if (a < 0 || static_cast<int>(tasks.size()) >= options_.max_sub_tasks) break;
    const int p = queue[a].front();
    queue[a].erase(queue[a].begin());
    std::optional<CellTask> chosen;
    std::string why;
    for (int h : PreferredHoles(cell, a, p, taken, remaining)) {
      CellTask t{a, p, h, -1};
      if (cell.TaskCycles(t, &cycles, &why)) {
        chosen = t;
        break;
      }
    }
    if (!chosen && !handed[p]) {
      // Another arm that may take the part itself and has a hole for it.
      int other = -1;
      for (int b = 0; b < n; ++b) {
        if (b == a || excluded(b, p) || !cell.UsablePart(b, p)) continue;
        if (!PreferredHoles(cell, b, p, taken, remaining).empty()) {
          other = b;
          break;
        }
      }
      if (other >= 0) {
        handed[p] = 1;
        queue[other].push_back(p);
        sort_queue(other);
        continue;
      }
    }
    if (!chosen && cell.HandoverReached(a)) {
      for (int b = 0; b < n && !chosen; ++b) {
        if (b == a || excluded(b, p) || !cell.HandoverReached(b)) continue;
        for (int h : PreferredHoles(cell, b, p, taken, remaining)) {
          CellTask t{a, p, h, b};
          if (cell.TaskCycles(t, &cycles, &why)) {
            chosen = t;
            break;
          }
        }
      }
    }
    if (!chosen) {
      left[p] = why.empty() ? cell.ArmName(a) + " may use no free hole of " + parts[p].kind->name +
                                  " and no arm takes it over (" + cell.handover_message() + ")"
                            : why;
      continue;
    }
    cell.TaskCycles(*chosen, &cycles, &why);
    double ready = 0.0;
    int ready_from = -1;
    for (const MotionCycle* c : cycles) {
      const Dispatched d = EngineeredCell::Dispatch(*c, dispatched++, ready, ready_from, &clock);
      ready = d.release_end;
      ready_from = dispatched - 1;
    }
    taken[chosen->hole] = 1;
    --remaining[parts[p].kind->name];
    tasks.push_back(*chosen);
  }

  CellSchedule schedule;
  if (!ScheduleTasks(cell, tasks, &schedule, &error)) {
    result.status = PlanStatus::kFailed;
    result.message = "engineered schedule: " + error;
    return result;
  }
  const double planning =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  PlanResult built = ScheduleToPlan(cell, problem.scene, schedule);
  built.planning_time = planning;
  for (const auto& [p, why] : left) built.unplaced.push_back({parts[p].id, why});
  bool free_hole = false;
  for (int h = 0; h < static_cast<int>(cell.holes().size()); ++h)
    free_hole = free_hole || (!taken[h] && !cell.holes()[h].filled);
  built.SetStatusFromOutcome(free_hole);
  std::ostringstream m;
  m << "engineered: " << built.insertions << " insertions, " << built.relocations
    << " relocations, " << built.unplaced.size() << " parts left; " << cell.handover_message();
  built.message = m.str();
  return built;
}

}  // namespace bodyspace::plan
