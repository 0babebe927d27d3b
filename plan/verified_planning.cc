#include "plan/verified_planning.h"

#include <chrono>
#include <sstream>

namespace bodyspace::plan {

bool VerifiedPlanningOptions::IsValid(std::string* error) const {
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

std::string VerifiedPlan::BriefReport() const {
  std::ostringstream s;
  s.precision(3);
  s << plan.BriefReport() << "; " << (verified ? "verified" : "NOT verified") << " by the cell "
    << "simulator after " << attempts.size() << " attempt(s), " << total_time * 1e3 << " ms";
  return s.str();
}

namespace {

// The sub-task the simulator's first violation lies in.
const SubTask* Culprit(const PlanResult& plan, const io::SimViolation& v) {
  for (const std::string& arm : v.arms) {
    for (const SubTask& t : plan.sub_tasks) {
      if (t.arm_name != arm) continue;
      if (v.step && *v.step >= t.first_step && *v.step <= t.last_step) return &t;
      if (!v.step && v.time >= t.t_start - 1e-9 && v.time <= t.t_end + 1e-9) return &t;
    }
  }
  // A violation at a time no sub-task of the named arms covers: the one running then.
  for (const SubTask& t : plan.sub_tasks) {
    if (v.time >= t.t_start - 1e-9 && v.time <= t.t_end + 1e-9) return &t;
  }
  return nullptr;
}

}  // namespace

VerifiedPlan PlanAndVerify(const PlanningSpace& space, const io::Scene& scene,
                           const VerifiedPlanningOptions& options) {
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
  AssemblyPlannerOptions planner_options = options.planner;
  planner_options.centring_fingers = options.sim.world.centring_fingers;
  for (int attempt = 0; attempt < options.max_attempts; ++attempt) {
    auto planner = AssemblyPlanner::Create(space, planner_options);
    PlanResult plan = planner->Solve(problem);
    VerificationAttempt record;
    record.serialised = planner_options.serialise_all;
    if (plan.status == PlanStatus::kInvalidOptions) {
      out.plan = std::move(plan);
      break;
    }
    hw::SimulationSummary sim = hw::Simulate(space.cell(), scene, plan.program, options.sim);
    record.verdict = sim.BriefReport();
    const bool ok = sim.ok();
    out.plan = std::move(plan);
    out.verification = std::move(sim);
    if (ok) {
      out.attempts.push_back(record);
      out.verified = true;
      break;
    }
    // More conservative: first serialise every sub-task, then drop the one that failed.
    if (!planner_options.serialise_all) {
      planner_options.serialise_all = true;
    } else {
      const io::SimViolation* v = out.verification.FirstViolation();
      const SubTask* culprit = v != nullptr ? Culprit(out.plan, *v) : nullptr;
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
    out.plan.message = "no plan passed the cell simulator: " + out.verification.message;
  }
  out.total_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return out;
}

}  // namespace bodyspace::plan
