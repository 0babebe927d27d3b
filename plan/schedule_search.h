#pragma once

#include <string>
#include <vector>

#include "plan/cycle_schedule.h"

namespace bodyspace::plan {

// The planner's look-ahead over a CycleModel: which arm takes which part into which hole and in
// what order, over the whole layout at once. A greedy choice (the paper's reward field, or the
// cycle that ends first) cannot express "the faster arm takes one more part"; a local search
// over whole schedules can. Seeded and bounded by a count of schedules played out, not by a
// clock, so that the same layout always gives the same plan.
struct LookAheadOptions {
  int max_evaluations = 3000;  // schedules played out on the model, per round
  // Schedules tried without a better one before the search restarts from the best with a kick.
  int restart_after = 300;
  unsigned seed = 1;

  bool IsValid(std::string* error) const;
};

struct LookAheadResult {
  CycleSchedule schedule;
  ScheduleOutcome outcome;
  ScheduleOutcome start;  // the best of the schedules it started from
  int evaluations = 0;
};

// Earliest-finish list scheduling: the holes to fill first chosen to complete the most stands
// (per kind, the stands that need the fewest parts first), then the arm free first takes the
// cycle into one of them that ends soonest.
CycleSchedule ConstructSchedule(const CycleModel& model);

// Improves on the best of `starts` (invalid ones are ignored; none valid: the constructed
// schedule) by moving cycles between arms and positions, swapping them, changing their holes
// and adding parts left out. Never returns a schedule worse than its best start.
LookAheadResult ImproveSchedule(const CycleModel& model, const std::vector<CycleSchedule>& starts,
                                const LookAheadOptions& options = {});

}  // namespace bodyspace::plan
