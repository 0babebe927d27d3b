#include "plan/assembly_planner.h"

#include <sstream>

#include "io/error.h"

#include "plan/event_driven_planner.h"

namespace bodyspace::plan {

bool AssemblyPlannerOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& what) {
    if (error != nullptr) *error = what;
    return false;
  };
  std::string nested;
  if (!pmp.IsValid(&nested)) return fail("pmp." + nested);
  if (!motion.IsValid(&nested)) return fail("motion." + nested);
  if (!timing.IsValid(&nested)) return fail("timing." + nested);
  if (!activity.IsValid(&nested)) return fail("activity." + nested);
  if (!shared.IsValid(&nested)) return fail("shared." + nested);
  if (!empty_area.IsValid(&nested)) return fail("empty_area." + nested);
  if (!(approach_height > 0.0 && approach_height <= 0.3)) {
    return fail("approach_height: must be in (0, 0.3] m, got " + std::to_string(approach_height));
  }
  if (!(min_approach_height >= hw::kMinApproachHeight && min_approach_height <= approach_height)) {
    return fail("min_approach_height: must be in [" + std::to_string(hw::kMinApproachHeight) +
                " m (the pre-entry height), approach_height]");
  }
  if (!(approach_height_step > 0.0)) return fail("approach_height_step: must be > 0 m");
  if (!(gripper_time >= 0.2 && gripper_time <= 10.0)) {
    return fail("gripper_time: must be in [0.2, 10] s (the PG70 needs 0.2 s), got " +
                std::to_string(gripper_time));
  }
  if (!(map_coverage > 0.0)) return fail("map_coverage: must be > 0 m");
  if (max_sub_tasks < 1) return fail("max_sub_tasks: must be >= 1");
  if (!lookahead.IsValid(&nested)) return fail("lookahead." + nested);
  if (lookahead_max_parts < 0) return fail("lookahead_max_parts: must be >= 0");
  if (lookahead_rounds < 1 || lookahead_rounds > 10)
    return fail("lookahead_rounds: must be in [1, 10]");
  if (!optimum.IsValid(&nested)) return fail("optimum." + nested);
  if (!lookahead_exact.IsValid(&nested)) return fail("lookahead_exact." + nested);
  return true;
}

const char* ToString(AssemblyPlannerOptions::HandOver hand_over) {
  return hand_over == AssemblyPlannerOptions::HandOver::kLeastActivity ? "least-activity"
                                                                        : "aim-line";
}

AssemblyPlannerOptions::HandOver HandOverFromString(const std::string& name) {
  if (name == "aim-line") return AssemblyPlannerOptions::HandOver::kAimLine;
  if (name == "least-activity") return AssemblyPlannerOptions::HandOver::kLeastActivity;
  throw Error("unknown hand-over rule '" + name + "' (known: aim-line, least-activity)");
}

std::string AssignmentReport::BriefReport() const {
  std::ostringstream s;
  s.precision(4);
  if (!looked_ahead) return "assignment by reward field";
  s << "look-ahead " << (kept_lookahead ? "kept" : "not kept") << ": makespan "
    << lookahead_makespan << " s against the reward field's " << field_makespan
    << " s; on the model " << model_start << " -> " << model_makespan << " s (" << model_parts
    << " parts, " << model_holes << " holes, " << evaluations << " schedules, " << model_time
    << " s)";
  if (optimum != OwnOptimumStatus::kNotRun) {
    s << "; own optimum " << ToString(optimum) << " " << optimum_makespan << " s (bound "
      << optimum_bound << " s, " << optimum_nodes << " nodes)";
  }
  return s.str();
}

const char* ToString(PlanStatus status) {
  switch (status) {
    case PlanStatus::kNotRun:
      return "not-run";
    case PlanStatus::kComplete:
      return "complete";
    case PlanStatus::kPartial:
      return "partial";
    case PlanStatus::kNothingToDo:
      return "nothing-to-do";
    case PlanStatus::kInvalidOptions:
      return "invalid-options";
    case PlanStatus::kFailed:
      return "failed";
  }
  return "unknown";
}

void PlanResult::CountSubTasks() {
  insertions = relocations = waits = 0;
  wait_time = 0.0;
  for (const SubTask& s : sub_tasks) {
    ++(s.relocation ? relocations : insertions);
    if (!s.waited_for.empty()) {
      ++waits;
      wait_time += s.waited;
    }
  }
}

void PlanResult::SetStatusFromOutcome(bool free_hole) {
  if (unplaced.empty()) {
    status = insertions > 0 ? PlanStatus::kComplete : PlanStatus::kNothingToDo;
  } else {
    status = insertions > 0 || free_hole ? PlanStatus::kPartial : PlanStatus::kNothingToDo;
  }
}

std::string PlanResult::BriefReport() const {
  std::ostringstream s;
  s.precision(3);
  s << "plan " << ToString(status) << ": " << insertions << " insertions, " << relocations
    << " relocations, " << waits << " waits (" << wait_time << " s), makespan " << makespan
    << " s, " << unplaced.size() << " parts left, planned in " << planning_time * 1e3 << " ms";
  return s.str();
}

std::string PlanResult::FullReport() const {
  std::ostringstream s;
  s.precision(4);
  s << BriefReport() << "\n";
  if (!message.empty()) s << "  " << message << "\n";
  for (const SubTask& t : sub_tasks) {
    s << "  " << t.arm_name << " [" << t.t_start << ", " << t.t_end << "] s: " << t.part << " -> "
      << (t.hole ? *t.hole : "tray (for " + t.for_arm + ")");
    if (!t.waited_for.empty()) {
      s << ", waited " << t.waited << " s for " << t.waited_for << " (" << t.wait_reason << ")";
    }
    s << "\n";
  }
  for (const UnplacedPart& u : unplaced) s << "  left: " << u.part << ": " << u.reason << "\n";
  s << "  " << assignment.BriefReport() << "\n";
  s << "  PMP internal simulations: " << reaches << "\n";
  return s.str();
}

std::unique_ptr<AssemblyPlanner> AssemblyPlanner::Create(const PlanningSpace& space,
                                                         const AssemblyPlannerOptions& options) {
  return std::make_unique<EventDrivenPlanner>(space, options);
}

}  // namespace bodyspace::plan
