#pragma once

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "hw/sim_program_builder.h"
#include "plan/assembly_planner.h"

namespace bodyspace::plan {

// The paper's reasoning as an event-driven simulation of every arm of the cell (any number):
// the arm that is free earliest decides next.
//  1. Its space map's activity from every part on the tray, times its reward field, ranks the
//     parts; PMP on its body model anticipates whether the best one and a hole are reachable
//     (closed by the tool sensor, the camera feedback of the paper's robots).
//  2. A hole of a stand of the part's kind: a started stand first, a new one only when enough
//     parts of that kind remain to complete it, so that completed stands are maximised.
//  3. The sub-task (home, part, hole, home) is timed and its distal points predicted by the
//     body model; against every other arm's planned sub-tasks (MotionChecker) an anticipated
//     collision makes the arm wait at home until that sub-task has ended (the other arm has
//     retreated): a wait step on the other arm's last step.
//  4. When no arm can bring a part to a hole, an arm that reaches the part places it at the
//     empty area of its shared workspace with an arm that reaches a free hole (the paper's
//     nine-step cooperation); that arm takes it after the release.
// Parts that are still left are reported with the reasons of every arm.
class EventDrivenPlanner : public AssemblyPlanner {
 public:
  EventDrivenPlanner(const PlanningSpace& space, const AssemblyPlannerOptions& options);
  PlanResult Solve(const AssemblyProblem& problem) override;

 private:
  const PlanningSpace& space_;
  AssemblyPlannerOptions options_;
};

}  // namespace bodyspace::plan
