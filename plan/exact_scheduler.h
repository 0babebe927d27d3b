#pragma once

#include <set>
#include <string>
#include <vector>

#include "hw/cell.h"
#include "io/scene.h"
#include "plan/assembly_planner.h"
#include "plan/engineered_cell.h"
#include "plan/engineered_planner.h"

namespace bodyspace::plan {

// The exact reference of the planner benchmark: branch and bound over which arm does
// which part into which hole in which order, with the engineered cell's motion-time model,
// interlock rules and relocation (plan/engineered_cell.h), so that every makespan ratio has a
// proven denominator. The search space is every dispatch sequence in which the arms take their
// sub-tasks in the order they become free (the dispatch rule of both planners) with the mutex
// granted first come, first served; a part goes to the hand-over spot only when its arm may use
// no free hole for it (the baseline's rule). The objective is lexicographic: most parts
// inserted, then most stands completed, then the shortest makespan.
//
// Bounds: the parts that still have to go in cost at least their cheapest cycle each, spread
// over the arms still free to work; a part cannot finish before its arm is free. States reached
// with the same parts done and holes filled are pruned when an earlier one was no later on every
// arm and on the mutex. Depth-first with the cheapest branches first, so the first leaf is a
// good incumbent; it stops at the time or node limit and then says so.
struct ExactSchedulerOptions {
  EngineeredCellOptions cell;
  int max_parts = 8;         // larger layouts are not attempted (status kTooLarge)
  double time_limit = 30.0;  // s of search
  long max_nodes = 20'000'000;

  bool IsValid(std::string* error) const;
};

enum class ExactStatus {
  kNotRun,
  kOptimal,      // the search finished: the schedule is optimal
  kTimeout,      // stopped at a limit: the best schedule found and a lower bound
  kTooLarge,     // more parts than max_parts
  kNothingToDo,  // no part can be placed
  kInvalidOptions,
};
const char* ToString(ExactStatus status);

struct ExactSummary {
  ExactStatus status = ExactStatus::kNotRun;
  std::string message;
  int parts = 0;
  int insertions = 0;        // of the best schedule (the possible maximum when kOptimal)
  int completed_stands = 0;  // stands with every hole filled at the end (the maximum when kOptimal)
  int relocations = 0;
  double makespan = 0.0;     // s, of the best schedule
  double lower_bound = 0.0;  // s, on the makespan of any schedule with as many insertions
  long nodes = 0;
  double search_time = 0.0;  // s
  CellSchedule schedule;     // the best one
  PlanResult plan;           // its program and sub-tasks (checkable by the simulator)

  bool proven() const { return status == ExactStatus::kOptimal; }
  std::string BriefReport() const;
};

// `excluded`: "<arm>:<part>" sub-tasks not to use (as AssemblyProblem::excluded).
ExactSummary SolveExact(const hw::Cell& cell, const io::Scene& scene,
                        const ExactSchedulerOptions& options = {},
                        const std::set<std::string>& excluded = {});

}  // namespace bodyspace::plan
