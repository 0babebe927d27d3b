#include "plan/planner_strategy.h"

#include <chrono>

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
  std::string nested;
  if (!planner.IsValid(&nested)) {
    if (error != nullptr) *error = "planner." + nested;
    return false;
  }
  if (!sim.IsValid(&nested)) {
    if (error != nullptr) *error = "sim." + nested;
    return false;
  }
  if (max_attempts < 1) {
    if (error != nullptr) *error = "max_attempts: must be >= 1";
    return false;
  }
  return true;
}

const SubTask* ViolatingSubTask(const PlanResult& plan, const io::SimViolation& v) {
  for (const std::string& arm : v.arms) {
    for (const SubTask& t : plan.sub_tasks) {
      if (t.arm_name != arm) continue;
      if (v.step && *v.step >= t.first_step && *v.step <= t.last_step) return &t;
      if (!v.step && v.time >= t.t_start - 1e-9 && v.time <= t.t_end + 1e-9) return &t;
    }
  }
  for (const SubTask& t : plan.sub_tasks) {
    if (v.time >= t.t_start - 1e-9 && v.time <= t.t_end + 1e-9) return &t;
  }
  return nullptr;
}

VerifiedPlan PlanAndVerifyEngineered(const hw::Cell& cell, const io::Scene& scene,
                                     const EngineeredVerifiedOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  VerifiedPlan out;
  std::string error;
  if (!options.IsValid(&error)) {
    out.plan.status = PlanStatus::kInvalidOptions;
    out.plan.message = error;
    return out;
  }
  AssemblyProblem problem;
  problem.scene = scene;
  EngineeredPlannerOptions planner_options = options.planner;
  for (int attempt = 0; attempt < options.max_attempts; ++attempt) {
    EngineeredPlanner planner(cell, planner_options);
    PlanResult plan = planner.Solve(problem);
    VerificationAttempt record;
    record.serialised = planner_options.cell.mutex_whole_cycle;
    if (plan.status == PlanStatus::kInvalidOptions || plan.status == PlanStatus::kFailed) {
      out.plan = std::move(plan);
      break;
    }
    hw::SimulationSummary sim = hw::Simulate(cell, scene, plan.program, options.sim);
    record.verdict = sim.BriefReport();
    const bool ok = sim.ok();
    out.plan = std::move(plan);
    out.verification = std::move(sim);
    if (ok) {
      out.attempts.push_back(record);
      out.verified = true;
      break;
    }
    if (!planner_options.cell.mutex_whole_cycle) {
      planner_options.cell.mutex_whole_cycle = true;
    } else {
      const io::SimViolation* v = out.verification.FirstViolation();
      const SubTask* culprit = v != nullptr ? ViolatingSubTask(out.plan, *v) : nullptr;
      if (culprit == nullptr) {
        out.attempts.push_back(record);
        break;
      }
      record.excluded = AssemblyProblem::Key(culprit->arm_name, culprit->part);
      problem.excluded.insert(record.excluded);
      problem.exclusion_reasons.push_back({record.excluded, v->message});
    }
    out.attempts.push_back(record);
  }
  if (!out.verified && out.plan.status != PlanStatus::kInvalidOptions) {
    out.plan.status = PlanStatus::kFailed;
    out.plan.message = "no engineered plan passed the cell simulator: " + out.verification.message;
  }
  out.total_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return out;
}

}  // namespace bodyspace::plan
