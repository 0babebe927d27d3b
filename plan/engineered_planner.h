#pragma once

#include <string>
#include <vector>

#include "hw/cell.h"
#include "plan/assembly_planner.h"
#include "plan/engineered_cell.h"

namespace bodyspace::plan {

// "A typical industrial solution" (Bhat & Mohan 2018): the baseline the neural
// framework is measured against. No learnt model: inverse kinematics from the true robot
// descriptions (Orocos KDL, plan/kdl_kinematics.h), static zones with the shared band as a
// mutex, nearest-part-first ordering and relocation through a fixed hand-over spot
// (plan/engineered_cell.h). Each part goes to the arm whose zone holds it (a part in the band:
// the arm whose station is nearest); the arm takes its parts nearest to its home first. A part
// goes into a hole of a stand already started (the fullest first), else of a new stand when
// enough parts of its kind are left to complete it, else of any stand; the nearest such hole the
// arm may use. When the arm may use none, another arm that may take the part itself gets it;
// otherwise it is put down at the hand-over spot and taken from there by an arm with a hole.
// The arm that is free earliest dispatches next, as in the neural planner.
struct EngineeredPlannerOptions {
  EngineeredCellOptions cell;
  int max_sub_tasks = 200;  // a bound on the dispatch loop

  bool IsValid(std::string* error) const;
};

// A dispatch sequence placed in time under the interlock rules.
struct CellSchedule {
  std::vector<CellTask> tasks;
  std::vector<Dispatched> cycles;  // in dispatch order; a relocation has two
  std::vector<int> task_of;        // cycles[k] belongs to tasks[task_of[k]]
  double makespan = 0.0;           // s
};

// Times `tasks` in order (each task's cycles dispatched one after the other). False with `why`
// when a cycle cannot be built.
bool ScheduleTasks(EngineeredCell& cell, const std::vector<CellTask>& tasks, CellSchedule* schedule,
                   std::string* why);

// The program of a schedule (waits for the part and for the mutex as wait steps) and the plan's
// sub-tasks, counts and makespan. `scene` is the one `cell` was set up with.
PlanResult ScheduleToPlan(EngineeredCell& cell, const io::Scene& scene,
                          const CellSchedule& schedule);

// Preference among the holes arm `a` may use for `part`, given which holes are taken and how
// many parts of each kind are still to be placed (see EngineeredPlanner): started stands
// (fullest first), then new stands that can be completed, then any; nearest first within each.
std::vector<int> PreferredHoles(EngineeredCell& cell, int a, int part,
                                const std::vector<char>& taken,
                                const std::map<std::string, int>& remaining);

class EngineeredPlanner : public AssemblyPlanner {
 public:
  // The cell must outlive the planner.
  EngineeredPlanner(const hw::Cell& cell, const EngineeredPlannerOptions& options);
  PlanResult Solve(const AssemblyProblem& problem) override;

 private:
  const hw::Cell& cell_;
  EngineeredPlannerOptions options_;
};

}  // namespace bodyspace::plan
