#include "plan/planner_strategy.h"

#include "io/error.h"

namespace bodyspace::plan {

const char* ToString(PlanStrategy strategy) {
  switch (strategy) {
    case PlanStrategy::kNeural:
      return "neural";
    case PlanStrategy::kEngineered:
      return "engineered";
  }
  return "unknown";
}

PlanStrategy PlanStrategyFromString(const std::string& name) {
  if (name == "neural") return PlanStrategy::kNeural;
  if (name == "engineered") return PlanStrategy::kEngineered;
  throw Error("unknown planning strategy '" + name + "' (known: neural, engineered)");
}

bool EngineeredVerifiedOptions::IsValid(std::string* error) const {
  return CheckVerificationOptions(planner, sim, max_attempts, error);
}

VerifiedPlan PlanAndVerifyEngineered(const hw::Cell& cell, const io::Scene& scene,
                                     const EngineeredVerifiedOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) {
    VerifiedPlan out;
    out.plan.status = PlanStatus::kInvalidOptions;
    out.plan.message = error;
    return out;
  }
  return VerifyByReplanning(
      cell, scene, options.sim, options.max_attempts,
      [&](const AssemblyProblem& problem, bool conservative) {
        EngineeredPlannerOptions o = options.planner;
        // Conservative: the mutex is held for whole cycles.
        o.cell.mutex_whole_cycle = conservative;
        return EngineeredPlanner(cell, o).Solve(problem);
      },
      options.planner.cell.mutex_whole_cycle, "engineered plan");
}

}  // namespace bodyspace::plan
