#pragma once

#include <string>

#include "plan/cycle_schedule.h"

namespace bodyspace::plan {

// The cell's own optimum on the model: depth-first branch and bound over every dispatch
// sequence (the arm free first takes any cycle it can, or stops for good), with the objective of
// Better. Bounds: insertions and stands that the parts and holes left can still give, and a
// makespan no lower than the arms' free times plus the cheapest cycles of the parts still needed
// spread over the arms still working. A state is dropped when one with the same parts, holes and
// working arms was reached no later on every arm, with last cycles that constrain no more.
// Assumptions of the model (plan/cycle_schedule.h) hold: an arm never waits but for a conflict,
// and relocations are not part of it.
struct OwnOptimumOptions {
  int max_parts = 8;        // larger layouts: kTooLarge (the look-ahead's schedule only)
  double time_limit = 5.0;  // s of search
  long max_nodes = 5'000'000;

  bool IsValid(std::string* error) const;
};

enum class OwnOptimumStatus { kNotRun, kOptimal, kTimeout, kTooLarge, kNothingToDo };
const char* ToString(OwnOptimumStatus status);

struct OwnOptimum {
  OwnOptimumStatus status = OwnOptimumStatus::kNotRun;
  CycleSchedule schedule;
  ScheduleOutcome outcome;  // of the best schedule found
  // s: no schedule with as many insertions and stands is shorter (the makespan when optimal).
  double lower_bound = 0.0;
  long nodes = 0;
  double search_time = 0.0;  // s

  bool proven() const { return status == OwnOptimumStatus::kOptimal; }
  std::string BriefReport() const;
};

// `incumbent`: a schedule to start from (the look-ahead's), so that the bound prunes from the
// first node.
OwnOptimum SolveOwnOptimum(const CycleModel& model, const CycleSchedule& incumbent,
                           const OwnOptimumOptions& options = {});

}  // namespace bodyspace::plan
