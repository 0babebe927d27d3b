#include "plan/event_driven_planner.h"

#include <chrono>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "plan/event_driven_session.h"

namespace bodyspace::plan {

using event_driven::Clock;
using event_driven::MeasuredPhases;
using event_driven::ReachEntry;
using event_driven::Session;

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
