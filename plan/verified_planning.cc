#include "plan/verified_planning.h"

#include <algorithm>
#include <chrono>
#include <sstream>

#include "io/error.h"
#include "plan/uncertainty_screen.h"

namespace bodyspace::plan {

bool VerifiedPlanningOptions::IsValid(std::string* error) const {
  return CheckVerificationOptions(planner, sim, max_attempts, error);
}

std::string VerifiedPlan::BriefReport() const {
  std::ostringstream s;
  s.precision(3);
  s << plan.BriefReport() << "; " << (verified ? "verified" : "NOT verified") << " by the cell "
    << "simulator after " << attempts.size() << " attempt(s), " << total_time * 1e3 << " ms";
  return s.str();
}

// A violation at a time no sub-task of the named arms covers lies in the one running then.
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

namespace {

// Every arm-arm conflict of the plan gets its interlock before the simulator judges it, so that
// the program verified is the one emitted, and it stays safe whatever the arms' speeds. The
// sub-tasks follow a retimed program. Returns why the program cannot be interlocked (empty: it
// is); such a program is not accepted, even when the simulator passes it at the planned speed.
std::string InterlockProgram(const hw::Cell& cell, const io::Scene& scene,
                             const hw::SimOptions& sim, PlanResult* plan,
                             hw::InterlockSummary* summary) {
  plan->makespan_before_interlocks = plan->makespan;
  hw::InterlockOptions o;
  o.margin = sim.arm_arm_margin;
  o.max_joint_step = sim.max_joint_step;
  try {
    plan->program = hw::AddInterlocks(cell, scene, plan->program, o, summary);
  } catch (const Error& e) {
    return e.what();
  }
  for (SubTask& t : plan->sub_tasks) {
    const io::ArmProgram* ap = plan->program.Find(t.arm_name);
    if (ap == nullptr || t.last_step >= static_cast<int>(ap->steps.size())) continue;
    t.t_start = ap->steps[t.first_step].t_start;
    t.t_end = ap->steps[t.last_step].t_end;
  }
  plan->makespan = plan->program.Makespan();
  return "";
}

}  // namespace

VerifiedPlan VerifyByReplanning(const hw::Cell& cell, const io::Scene& scene,
                                const hw::SimOptions& sim_options, int max_attempts,
                                const Replanner& solve, bool start_conservative,
                                const std::string& what, bool exclude_placements_first) {
  const auto start = std::chrono::steady_clock::now();
  VerifiedPlan out;
  AssemblyProblem problem;
  problem.scene = scene;
  const UncertaintyScreen screen = ScreenUncertainty(cell.catalogue(), scene, sim_options.world);
  screen.ApplyTo(&problem);
  SetTolerances(cell.catalogue(), scene, sim_options.world, &problem);
  out.refused_parts = screen.refused_parts;
  out.refused_holes = screen.refused_holes;
  bool conservative = start_conservative;
  for (int attempt = 0; attempt < max_attempts; ++attempt) {
    PlanResult plan = solve(problem, conservative);
    VerificationAttempt record;
    record.serialised = conservative;
    if (plan.status == PlanStatus::kInvalidOptions || plan.status == PlanStatus::kFailed) {
      out.plan = std::move(plan);
      break;
    }
    const std::string unlocked =
        InterlockProgram(cell, scene, sim_options, &plan, &record.interlocks);
    hw::SimulationSummary sim = hw::Simulate(cell, scene, plan.program, sim_options);
    record.verdict = sim.BriefReport();
    bool ok = sim.ok();
    if (ok && !unlocked.empty()) {
      // Safe only at the planned speed: re-planned like a clash between the arms.
      ok = false;
      record.verdict = unlocked;
      sim.message = unlocked;
    }
    out.plan = std::move(plan);
    out.verification = std::move(sim);
    if (ok) {
      out.attempts.push_back(record);
      out.verified = true;
      break;
    }
    const io::SimViolation* v = out.verification.FirstViolation();
    const SubTask* culprit = v != nullptr ? ViolatingSubTask(out.plan, *v) : nullptr;
    // Serialising keeps arms apart; it cannot cure what one arm does alone (a carried part
    // touching a stand, a grasp off its part), which the targeted policy drops straight away
    // when it can tell whose it is.
    const bool between_arms = v == nullptr || v->kind == io::ViolationKind::kArmArm ||
                              v->kind == io::ViolationKind::kDeadlock;
    if (!conservative && (between_arms || !exclude_placements_first || culprit == nullptr)) {
      conservative = true;
    } else {
      if (culprit == nullptr) {
        out.attempts.push_back(record);
        break;
      }
      // A rejected insertion may be the hole's fault (the learnt model less accurate there, a
      // neighbouring stand in the way of the carried part), not the part's: the placement goes
      // first, and the part only when it fails again elsewhere. Dropping the part at once
      // loses it wherever a hole choice led the arm to a hole it cannot serve.
      const bool placement =
          exclude_placements_first && culprit->hole.has_value() &&
          !problem.ExcludedPlacement(culprit->arm_name, culprit->part, *culprit->hole);
      if (placement) {
        record.excluded =
            AssemblyProblem::PlacementKey(culprit->arm_name, culprit->part, *culprit->hole);
        problem.excluded_placements.insert(record.excluded);
      } else {
        record.excluded = AssemblyProblem::Key(culprit->arm_name, culprit->part);
        problem.excluded.insert(record.excluded);
      }
      problem.exclusion_reasons.push_back({record.excluded, v->message});
    }
    out.attempts.push_back(record);
  }
  // A refused part is left for its uncertainty, whatever the planner made of its exclusion.
  for (UnplacedPart& u : out.plan.unplaced) {
    for (const UnplacedPart& r : screen.refused_parts) {
      if (r.part == u.part) u.reason = r.reason;
    }
  }
  if (!out.verified && out.plan.status != PlanStatus::kInvalidOptions) {
    out.plan.status = PlanStatus::kFailed;
    out.plan.message = "no " + what + " passed the cell simulator: " + out.verification.message;
  }
  out.total_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return out;
}

hw::SimOptions BeliefSimOptions(const hw::SimOptions& sim, double belief_error) {
  hw::SimOptions o = sim;
  // A tolerance the belief's error eats entirely is kept at a sliver, so the simulator names
  // the part it cannot be sure of instead of passing it.
  constexpr double kSliver = 1e-5;  // m
  // Off the tolerances in quadrature, like an object's pose bound (hw::WorldOptions): the
  // belief's error and the object's are independent.
  auto less = [&](double tolerance) {
    return std::max(kSliver, hw::LessInQuadrature(tolerance, belief_error));
  };
  o.world.grasp_position_tolerance = less(sim.world.grasp_position_tolerance);
  o.world.insertion_tolerance = less(sim.world.insertion_tolerance);
  o.arm_object_margin += belief_error;
  o.arm_arm_margin += 2.0 * belief_error;  // both arms may be off
  o.arm_table_margin += belief_error;
  return o;
}

namespace {

// Most parts inserted and stands completed as the simulator counts them, then the shortest
// program; a verified plan before one that is not.
bool BetterVerified(const VerifiedPlan& x, const VerifiedPlan& y) {
  if (x.verified != y.verified) return x.verified;
  const io::SimReport& a = x.verification.report;
  const io::SimReport& b = y.verification.report;
  if (a.parts_inserted != b.parts_inserted) return a.parts_inserted > b.parts_inserted;
  if (a.assemblies_completed != b.assemblies_completed)
    return a.assemblies_completed > b.assemblies_completed;
  return x.plan.makespan < y.plan.makespan - 1e-9;
}

}  // namespace

VerifiedPlan PlanAndVerify(const PlanningSpace& space, const io::Scene& scene,
                           const VerifiedPlanningOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) {
    VerifiedPlan out;
    out.plan.status = PlanStatus::kInvalidOptions;
    out.plan.message = error;
    return out;
  }
  AssemblyPlannerOptions planner_options = options.planner;
  planner_options.centring_fingers = options.sim.world.centring_fingers;
  // Verified on what the planner believes, never on the arms as built: the believed cell, its
  // tolerances narrowed and its margins widened by how far the belief may be off.
  const hw::SimOptions sim = BeliefSimOptions(options.sim, space.belief_error());
  auto verify = [&](const AssemblyPlannerOptions& planner) {
    return VerifyByReplanning(
        space.believed_cell(), scene, sim, options.max_attempts,
        [&](const AssemblyProblem& problem, bool conservative) {
          AssemblyPlannerOptions o = planner;
          o.serialise_all = conservative;
          return AssemblyPlanner::Create(space, o)->Solve(problem);
        },
        planner.serialise_all, "plan", /*exclude_placements_first=*/true);
  };
  VerifiedPlan best = verify(planner_options);
  if (planner_options.assignment != AssemblyPlannerOptions::Assignment::kLookAhead ||
      (!best.plan.assignment.kept_lookahead && best.attempts.size() <= 1))
    return best;
  // The look-ahead's schedule runs its arms closer in time: its interlocks may cost more than
  // the reward field's, or the simulator may have rejected it and the re-plan serialised every
  // sub-task. The field's plan is verified on its own too and the better program kept.
  AssemblyPlannerOptions by_field = planner_options;
  by_field.assignment = AssemblyPlannerOptions::Assignment::kRewardField;
  VerifiedPlan field = verify(by_field);
  const double total = best.total_time + field.total_time;
  if (BetterVerified(field, best)) {
    field.plan.assignment = best.plan.assignment;
    field.plan.assignment.kept_lookahead = false;
    field.plan.assignment.field_verified_better = true;
    // The look-ahead's planning made the field's plan as well.
    field.plan.planning_time = best.plan.planning_time;
    best = std::move(field);
  }
  best.total_time = total;
  return best;
}

}  // namespace bodyspace::plan
