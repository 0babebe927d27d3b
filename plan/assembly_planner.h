#pragma once

#include <Eigen/Core>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "hw/trajectory_timing.h"
#include "hw/world.h"
#include "io/program.h"
#include "learn/space_activity.h"
#include "learn/space_empty_area.h"
#include "learn/space_shared.h"
#include "plan/arm_models.h"
#include "plan/assembly_problem.h"
#include "plan/motion_checker.h"
#include "plan/own_optimum.h"
#include "plan/pmp.h"
#include "plan/schedule_search.h"

namespace bodyspace::plan {

// The fuse-box assembly planner (Bhat & Mohan 2018, "Coupled Interaction Between Internal Models
// of Body and Space", "Goal-Directed Spatial Reasoning for Joint Operation in Shared Workspace",
// "Cooperation Between the Robots"). Roles are kept apart as in OMPL: the PlanningSpace (every
// arm's learnt body and space models), the MotionChecker (what is allowed between arms), the
// AssemblyProblem (what is asked) and the planner (the algorithm).
struct AssemblyPlannerOptions {
  PmpOptions pmp = [] {
    PmpOptions o;
    // A release needs the part's axis within 1 mm of the hole's (cell.md): half of it for the
    // arm, the rest for how the part hangs in the fingers (compensated, see below).
    o.reach_tolerance = 0.5e-3;
    o.feedback_tolerance = 5e-5;
    o.max_feedback_rounds = 8;
    return o;
  }();
  MotionCheckOptions motion;
  hw::TrajectoryTimingOptions timing;  // speed override 30 % by default
  // Height of the approach points above a grasp or insertion point (m): descents and ascents
  // are vertical over this; transits between approach points keep a held 51 mm fuse above
  // the tops of fuses standing in holes (66 mm above the tray).
  double approach_height = 0.10;
  // Near the edge of an arm's reach a point can be reachable while the point 0.10 m above it
  // is not (raising a vertical gripper shortens the horizontal reach): the approach then comes
  // down from the highest of approach_height, approach_height - approach_height_step, ... down
  // to min_approach_height that the arm reaches. The minimum keeps a held fuse's bottom above
  // a hole's opening before it is lowered in (the planner's pre-entry height, 45 mm).
  double min_approach_height = hw::kMinApproachHeight;
  double approach_height_step = 0.02;
  double gripper_time = 0.5;  // s per grasp and per release (the PG70 needs about 0.2 s)
  // The fingers centre a grasped fuse on the gripper axis (hw::WorldOptions::centring_fingers;
  // PlanAndVerify takes it from the simulator's options, so the two agree).
  bool centring_fingers = true;
  // A part or hole farther than this from every neuron of an arm's space map lies outside
  // that arm's peripersonal space (m); PMP is not even asked.
  double map_coverage = 0.10;
  // One arm in the shared cell at a time: every sub-task waits for every earlier one. The
  // conservative plan the verifier falls back to.
  bool serialise_all = false;
  // An anticipated collision makes the arm wait only until the end of the other's first step
  // after which the two motions keep clear (false: until the other's sub-task is over).
  bool wait_for_step = true;
  // Transits between approach points as straight lines in joint space where the body model
  // anticipates that the tool stays high (a PMP path otherwise): faster than PMP's task-space
  // lines, which curve in joint space.
  bool joint_transits = true;
  // An arm that reaches a part only into a stand the remaining parts cannot complete leaves it
  // to an arm that completes a stand with it (until no arm has anything else to do): otherwise
  // two arms each start a stand and neither is completed.
  bool keep_stands_completable = true;
  // The paper's second step of target selection: among the holes an arm reaches that keep
  // stands completable, the one its reward field rates highest (false: the fullest started
  // stand first, then fresh stands by reward). Filling the fullest stand first sent both arms
  // to the stand the first decision had opened, wherever it lay, and made them wait on each
  // other there; by reward each arm fills the stands on its own side. `bench plan`, 50 detected
  // layouts per kind: median makespan scattered 24.1 -> 21.0 s, redundant 21.0 -> 17.0 s, the
  // other kinds within 0.5 %, the same stands completed.
  bool holes_by_reward = true;
  // Cooperation by relocation to the empty area of the shared workspace.
  bool relocation = true;
  // Where a relocated part is put down. The paper's rule: the least activated neuron of the
  // whole shared region that both arms reach (learn::FindEmptyArea over every lower-layer
  // shared neuron, the next least activated when an arm's body model does not reach it). The
  // aim line: the shared neuron nearest a point that walks along the way from the part to the
  // hole the other arm is to fill (below, Relocation).
  enum class HandOver { kAimLine, kLeastActivity };
  HandOver hand_over = HandOver::kLeastActivity;
  // Which arm takes which part into which hole, and when. The paper's rule decides as each arm
  // becomes free (its reward field, the stands to complete); the look-ahead plans the whole
  // layout on the planner's own cycle times (plan/schedule_search.h), the arms follow that
  // schedule and the paper's rule takes whatever it leaves (relocations among them). Both plans
  // are made and the better kept (most insertions, then stands, then the shortest makespan), so
  // the look-ahead never costs a part, a stand or a second.
  enum class Assignment { kRewardField, kLookAhead };
  Assignment assignment = Assignment::kLookAhead;
  LookAheadOptions lookahead;
  // Small layouts: the local search's schedule is the incumbent of a branch and bound on the
  // same model (plan/own_optimum.h), bounded by nodes so that a layout always gets the same
  // plan; its best schedule is the one followed.
  OwnOptimumOptions lookahead_exact = [] {
    OwnOptimumOptions o;
    o.max_nodes = 30'000;
    o.time_limit = 10.0;
    return o;
  }();
  int lookahead_max_parts = 64;  // larger layouts: the reward field's rule alone
  // Schedules planned: each round's model knows the phases of the cycles planned before.
  int lookahead_rounds = 3;
  // The own optimum on the same model (the benchmark's reference): costly, not needed to plan.
  bool own_optimum = false;
  OwnOptimumOptions optimum;
  learn::ActivityOptions activity;
  learn::SharedWorkspaceOptions shared;
  // The hand-over place search; its gripper_width and clearance are replaced by the two arms'
  // grippers (the wider opening and palm of the cell file's io::GripperDescription).
  learn::EmptyAreaOptions empty_area;
  int max_sub_tasks = 200;  // a bound on the event loop

  bool IsValid(std::string* error) const;
};

enum class PlanStatus {
  kNotRun,
  kComplete,        // every fuse is planned into a hole
  kPartial,         // some fuses cannot be placed (see unplaced)
  kNothingToDo,     // no fuse, or no free hole
  kInvalidOptions,  // see AssemblyPlannerOptions::IsValid
  kFailed,          // no program that passes the simulator (PlanAndVerify)
};
const char* ToString(PlanStatus status);
const char* ToString(AssemblyPlannerOptions::HandOver hand_over);
// "aim-line" or "least-activity"; throws Error naming the known ones otherwise.
AssemblyPlannerOptions::HandOver HandOverFromString(const std::string& name);

// One sub-task of one arm: from home to a part, to a hole (or the empty area), back home.
struct SubTask {
  int arm = -1;
  std::string arm_name;
  std::string part;
  std::optional<std::string> hole;  // empty: the part is put down on the tray (relocation)
  bool relocation = false;
  std::string for_arm;  // relocation: the arm that is to take the part
  Eigen::Vector3d grasp_tcp = Eigen::Vector3d::Zero();    // world, m
  Eigen::Vector3d release_tcp = Eigen::Vector3d::Zero();  // world, m
  double decided_at = 0.0;                                // s, when the arm chose it
  double t_start = 0.0;                                   // s, its first motion
  double t_end = 0.0;                                     // s, back home
  double waited = 0.0;      // s spent waiting for other arms before it
  std::string waited_for;   // "<arm>#<step>" or empty
  std::string wait_reason;  // "collision", "part", "idle", "serial"
  int first_step = 0;       // program steps of the arm (the wait included)
  int last_step = 0;
  double score = 0.0;                            // activity x reward of the part in the arm's map
  std::vector<Eigen::Vector3d> anticipated_tcp;  // the model's TCP along the motions
};

// One decision of one arm (a panel of the paper's Fig. 6).
struct Decision {
  double time = 0.0;
  int arm = -1;
  int sub_task = -1;                                    // index into PlanResult::sub_tasks
  std::vector<std::pair<std::string, double>> ranking;  // parts by activity x reward
  std::vector<Eigen::Vector3d> conflicts;  // anticipated collision points that forced a wait
};

struct UnplacedPart {
  std::string part;
  std::string reason;
};

// How the parts were assigned (AssemblyPlannerOptions::assignment).
struct AssignmentReport {
  bool looked_ahead = false;    // the look-ahead ran
  bool kept_lookahead = false;  // its plan was the better one
  // PlanAndVerify: the reward field's program, verified too, was the better one.
  bool field_verified_better = false;
  double field_makespan = 0.0;      // s, the reward field's plan
  double lookahead_makespan = 0.0;  // s, the best plan following a look-ahead schedule
  double model_start = 0.0;         // s, the best start of the search on the model
  double model_makespan = 0.0;      // s, the look-ahead's schedule on the model
  int model_parts = 0;              // parts and free holes in the model
  int model_holes = 0;
  int evaluations = 0;
  long exact_nodes = 0;       // of the branch and bound on small layouts, over the rounds
  bool exact_proven = false;  // its last round finished: the schedule followed is the model's best
  double model_time = 0.0;    // s, building the model and searching it
  // AssemblyPlannerOptions::own_optimum: the model's optimum.
  OwnOptimumStatus optimum = OwnOptimumStatus::kNotRun;
  double optimum_makespan = 0.0;  // s
  double optimum_bound = 0.0;     // s
  int optimum_insertions = 0;
  long optimum_nodes = 0;
  double optimum_time = 0.0;  // s of search, within model_time
  std::string BriefReport() const;
};

struct PlanResult {
  PlanStatus status = PlanStatus::kNotRun;
  std::string message;
  io::Program program;
  std::vector<SubTask> sub_tasks;
  std::vector<Decision> decisions;
  std::vector<UnplacedPart> unplaced;
  int insertions = 0;
  int relocations = 0;
  int waits = 0;
  double wait_time = 0.0;      // s, summed over arms
  double makespan = 0.0;       // s
  int reaches = 0;             // PMP internal simulations
  double planning_time = 0.0;  // s
  // s, the planner's own timing, before the interlocks the verification adds (PlanAndVerify).
  double makespan_before_interlocks = 0.0;
  int completed = 0;  // stands every hole of which holds a part at the end
  AssignmentReport assignment;

  bool ok() const {
    return status == PlanStatus::kComplete || status == PlanStatus::kPartial ||
           status == PlanStatus::kNothingToDo;
  }
  // insertions, relocations, waits and wait_time from sub_tasks (every planner's last step).
  void CountSubTasks();
  // status from what was done: complete when nothing is left, partial when something was
  // inserted or a hole stays free (`free_hole`), otherwise nothing to do.
  void SetStatusFromOutcome(bool free_hole);
  std::string BriefReport() const;
  std::string FullReport() const;
};

// The algorithm, behind a small interface so that variants can be compared on the same
// fixtures. Solve() never throws for an infeasible problem: the result says what is left
// undone and why.
class AssemblyPlanner {
 public:
  virtual ~AssemblyPlanner() = default;
  virtual PlanResult Solve(const AssemblyProblem& problem) = 0;
  // The event-driven simulation of every arm (plan/event_driven_planner.h). `space` must
  // outlive the planner.
  static std::unique_ptr<AssemblyPlanner> Create(const PlanningSpace& space,
                                                 const AssemblyPlannerOptions& options);
};

}  // namespace bodyspace::plan
