#pragma once

#include <functional>
#include <string>
#include <vector>

#include "hw/interlock.h"
#include "hw/sim.h"
#include "io/scene.h"
#include "plan/assembly_planner.h"

namespace bodyspace::plan {

// Planning that never hands out a program the cell simulator rejects: the plan is run
// through hw::Simulate (the true kinematics: the planner's own reasoning used only the learnt
// models); when it fails the planner re-plans more conservatively: every sub-task serialised
// when the arms came too close, and without the placement (then the sub-task) the simulator's
// first violation lies in, until a program passes or nothing is left to try.
// The simulator as the verification loop runs it: a verdict, no traces.
inline hw::SimOptions VerificationSimOptions() {
  hw::SimOptions o;
  o.record_traces = false;
  return o;
}

// What every strategy's verified-planning options check: the planner's own options, the
// simulator's and the attempt bound; `error` names the first field that is wrong.
template <class PlannerOptions>
bool CheckVerificationOptions(const PlannerOptions& planner, const hw::SimOptions& sim,
                              int max_attempts, std::string* error) {
  std::string nested;
  const char* field = nullptr;
  if (!planner.IsValid(&nested)) {
    field = "planner.";
  } else if (!sim.IsValid(&nested)) {
    field = "sim.";
  } else if (max_attempts < 1) {
    field = "";
    nested = "max_attempts: must be >= 1";
  }
  if (field == nullptr) return true;
  if (error != nullptr) *error = field + nested;
  return false;
}

struct VerifiedPlanningOptions {
  AssemblyPlannerOptions planner;
  hw::SimOptions sim = VerificationSimOptions();
  // Plans tried, the first included: a placement and then its part may each cost one.
  int max_attempts = 24;

  bool IsValid(std::string* error) const;
};

struct VerificationAttempt {
  bool serialised = false;
  hw::InterlockSummary interlocks;  // what AddInterlocks did to the attempt's program
  std::string verdict;              // the simulator's brief report
  std::string excluded;             // the sub-task dropped after it ("<arm>:<part>"), if any
};

struct VerifiedPlan {
  PlanResult plan;                     // status kFailed when no attempt passed
  hw::SimulationSummary verification;  // of the accepted plan (or the last attempt)
  std::vector<VerificationAttempt> attempts;
  // Parts and holes not planned because their detected pose is too uncertain (the scene's
  // bounds against the capture range and the insertion play; ScreenUncertainty), with why.
  std::vector<UnplacedPart> refused_parts;
  std::vector<UnplacedPart> refused_holes;
  bool verified = false;
  double total_time = 0.0;  // s, planning and verifying

  std::string BriefReport() const;
};

// The simulator options verification on a belief uses: grasp and insertion tolerances narrowed
// by `belief_error` (m), the arm-object and table margins widened by it, the arm-arm margin by
// twice it.
hw::SimOptions BeliefSimOptions(const hw::SimOptions& sim, double belief_error);

VerifiedPlan PlanAndVerify(const PlanningSpace& space, const io::Scene& scene,
                           const VerifiedPlanningOptions& options = {});

// The verification loop every strategy shares: parts and holes whose detected pose bound does not
// fit the capture range or the insertion play (ScreenUncertainty) are refused before the first
// plan; `solve(problem, conservative)` plans the
// problem (conservative: every sub-task serialised, or however the strategy keeps arms apart
// most); each plan runs through hw::Simulate on `scene`; a rejected one is re-planned first
// conservatively, then without the sub-task the first violation lies in, until a program passes,
// `max_attempts` plans were tried or nothing is left to drop (`start_conservative`: from the
// first plan on). `what` names the strategy in the failure message. With
// `exclude_placements_first` (the targeted policy, for planners that honour
// AssemblyProblem::excluded_placements) only a violation between arms makes the plan
// conservative, any other drops its sub-task at once, and an insertion is dropped as that
// placement first and as the whole sub-task only when the part fails again. The options are
// the caller's to validate.
using Replanner = std::function<PlanResult(const AssemblyProblem& problem, bool conservative)>;
VerifiedPlan VerifyByReplanning(const hw::Cell& cell, const io::Scene& scene,
                                const hw::SimOptions& sim, int max_attempts, const Replanner& solve,
                                bool start_conservative = false, const std::string& what = "plan",
                                bool exclude_placements_first = false);

// The sub-task a simulator violation lies in (nullptr when none).
const SubTask* ViolatingSubTask(const PlanResult& plan, const io::SimViolation& violation);

}  // namespace bodyspace::plan
