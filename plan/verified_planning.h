#pragma once

#include <string>
#include <vector>

#include "hw/sim.h"
#include "io/scene.h"
#include "plan/assembly_planner.h"

namespace bodyspace::plan {

// Planning that never hands out a program the cell simulator rejects (issue 7): the plan is run
// through hw::Simulate (the true kinematics: the planner's own reasoning used only the learnt
// models); when it fails the planner re-plans more conservatively, first with every sub-task
// serialised, then without the sub-task the simulator's first violation lies in, until a
// program passes or nothing is left to try.
struct VerifiedPlanningOptions {
  AssemblyPlannerOptions planner;
  hw::SimOptions sim = [] {
    hw::SimOptions o;
    o.record_traces = false;
    return o;
  }();
  int max_attempts = 16;  // plans tried, the first included

  bool IsValid(std::string* error) const;
};

struct VerificationAttempt {
  bool serialised = false;
  std::string verdict;   // the simulator's brief report
  std::string excluded;  // the sub-task dropped after it ("<arm>:<part>"), if any
};

struct VerifiedPlan {
  PlanResult plan;                     // status kFailed when no attempt passed
  hw::SimulationSummary verification;  // of the accepted plan (or the last attempt)
  std::vector<VerificationAttempt> attempts;
  bool verified = false;
  double total_time = 0.0;  // s, planning and verifying

  std::string BriefReport() const;
};

VerifiedPlan PlanAndVerify(const PlanningSpace& space, const io::Scene& scene,
                           const VerifiedPlanningOptions& options = {});

}  // namespace bodyspace::plan
