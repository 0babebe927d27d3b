#pragma once

#include <optional>
#include <string>

#include "hw/cell.h"
#include "hw/sim.h"
#include "io/scene.h"
#include "plan/engineered_planner.h"
#include "plan/verified_planning.h"

namespace bodyspace::plan {

// Which planner `bodyspace plan` runs: the paper's neural framework on the learnt models
// (plan/event_driven_planner.h) or the engineered baseline on the true robot descriptions
// (plan/engineered_planner.h). Both hand out only programs the cell simulator accepts.
enum class PlanStrategy { kNeural, kEngineered };
const char* ToString(PlanStrategy strategy);
// "neural" or "engineered"; throws Error naming the known ones otherwise.
PlanStrategy PlanStrategyFromString(const std::string& name);

// Verification of the engineered baseline, as PlanAndVerify does for the neural planner: the
// program runs through hw::Simulate; when it is rejected the planner re-plans with every
// sub-task holding the mutex for its whole cycle, then without the sub-task the first
// violation lies in, until a program passes or nothing is left to try.
struct EngineeredVerifiedOptions {
  EngineeredPlannerOptions planner;
  hw::SimOptions sim = VerificationSimOptions();
  int max_attempts = 16;

  bool IsValid(std::string* error) const;
};

// The cell the engineered baseline verifies on: the descriptions (nominal), the calibrated
// descriptions (calibrated), or nullopt for the exact reference (the cell itself).
std::optional<hw::Cell> EngineeredBelief(const hw::Cell& cell, const EngineeredCellOptions& o);

VerifiedPlan PlanAndVerifyEngineered(const hw::Cell& cell, const io::Scene& scene,
                                     const EngineeredVerifiedOptions& options = {});

}  // namespace bodyspace::plan
