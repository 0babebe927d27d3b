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

std::optional<hw::Cell> EngineeredBelief(const hw::Cell& cell, const EngineeredCellOptions& o) {
  switch (o.kinematics) {
    case EngineeredKinematics::kExact:
      return std::nullopt;
    case EngineeredKinematics::kNominal:
      return cell.Believed({});
    case EngineeredKinematics::kCalibrated: {
      io::CellDescription d = cell.description();
      for (io::ArmDescription& a : d.arms) {
        a.deviation.reset();
        const auto it = o.calibrated_urdfs.find(a.name);
        Require(it != o.calibrated_urdfs.end(), "engineered baseline",
                "no calibrated URDF for arm '" + a.name + "' (calibrated kinematics)");
        a.urdf = it->second;
      }
      return hw::Cell::FromDescription(std::move(d));
    }
  }
  return std::nullopt;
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
  // Verified on the kinematics the baseline solves on: a nominal or calibrated integrator can
  // check its programs only against what it knows; the exact reference against the truth.
  const std::optional<hw::Cell> belief = EngineeredBelief(cell, options.planner.cell);
  return VerifyByReplanning(
      belief ? *belief : cell, scene, options.sim, options.max_attempts,
      [&](const AssemblyProblem& problem, bool conservative) {
        EngineeredPlannerOptions o = options.planner;
        // Conservative: the mutex is held for whole cycles.
        o.cell.mutex_whole_cycle = conservative;
        return EngineeredPlanner(cell, o).Solve(problem);
      },
      options.planner.cell.mutex_whole_cycle, "engineered plan");
}

}  // namespace bodyspace::plan
