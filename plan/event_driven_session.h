#pragma once

// The event-driven planner's session (plan/event_driven_planner.h): the world one plan of a
// problem is made in, its reaches, its cycles and the arms' decisions. Internal to plan/: the
// planner's files share it (event_driven_session.cc builds and runs a session,
// event_driven_reach.cc plans and times an arm's reaches and cycles, event_driven_decide.cc
// ranks the parts and commits an arm's decision).

#include <chrono>
#include <deque>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "hw/world.h"
#include "learn/space_objects.h"
#include "plan/cycle_schedule.h"
#include "plan/event_driven_planner.h"
#include "plan/jaw_clearance.h"
#include "plan/own_optimum.h"
#include "plan/schedule_search.h"

namespace bodyspace::plan::event_driven {

using Clock = std::chrono::steady_clock;

// "12.3 mm", for the reasons a reach failed.
std::string Mm(double metres);
// PMP's relaxation leaves a joint path of small steps with kinks of a fraction of a milliradian
// (the closed loop's corrections, the step clamp, the wrist's rest field); timed as it is,
// every kink is a change of direction the arm must brake for, and a 10 cm descent took 9 s.
// Douglas-Peucker in joint space drops the samples within `tolerance` (rad, on every joint) of
// the chord between the ones kept, so the timing sees the path's shape, not its noise; the
// ends are kept exactly (the final one is where the tool sensor said the target is).
std::vector<hw::Joints> SimplifyJointPath(const std::vector<hw::Joints>& path, double tolerance);

// A step of a sub-task as the program builder takes it.
struct Action {
  io::StepType type = io::StepType::kMove;
  std::vector<hw::Joints> path;  // kMove: waypoints after where the arm stands
  Eigen::Vector3d tcp = Eigen::Vector3d::Zero();
};

// A sub-task as planned, before it is placed in time.
struct Cycle {
  std::vector<Action> actions;
  std::vector<double> ends;  // s from the cycle's start, per action
  double duration = 0.0;
  PredictedMotion predicted;
  std::vector<Eigen::Vector3d> anticipated_tcp;
  Eigen::Vector3d grasp_tcp = Eigen::Vector3d::Zero();
  Eigen::Vector3d release_tcp = Eigen::Vector3d::Zero();
  // Where the part's grasp point ends up after the release (world, m), as the tool sensor sees
  // the gripper open.
  Eigen::Vector3d part_grasp_after = Eigen::Vector3d::Zero();
};

struct Part {
  std::string id;
  const io::ObjectKind* kind = nullptr;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // base centre on the tray
  bool on_tray = true;
  bool claimed = false;  // a planned sub-task takes it
  bool placed = false;   // planned into a hole
  int version = 0;       // bumped when the part is moved (reach caches)
  // Available only after this step of this arm (a relocation's release).
  int after_arm = -1;
  int after_step = -1;
  double after_time = 0.0;
  bool relocated = false;
  std::string last_failure;  // the simulator's or the planner's last word on it
};

// What a reach near a part or in a hole needs beyond the planner's own tolerances (0: those).
struct ReachPrecision {
  double tolerance = 0.0;       // m, of the point below
  double axis_tolerance = 0.0;  // rad, the gripper axis from vertical
  double lever = 0.0;           // m down the tool's axis from the TCP: the point that must be on
                                // the target's vertical (0: the TCP itself)
};

struct Hole {
  io::HoleInWorld geometry;
  std::string accepts;
  int stand = -1;
  bool taken = false;          // filled in the scene or claimed by a planned sub-task
  std::vector<double> reward;  // per arm, its reward field at the hole's top
};

struct Stand {
  std::string id;
  std::string accepts;
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  std::vector<int> holes;
  std::vector<double> reward;  // per arm, its reward field at the centre
  int Taken(const std::vector<Hole>& all) const {
    int n = 0;
    for (int h : holes) n += all[h].taken ? 1 : 0;
    return n;
  }
};

// A planned sub-task in time, for the collision checks of later ones.
struct Placed {
  int arm = -1;
  double t_start = 0.0;
  double t_end = 0.0;
  int first_step = 0;
  int last_step = 0;
  const PredictedMotion* predicted = nullptr;
};

struct ReachEntry {
  bool ok = false;
  std::string why;
  double height = 0.0;  // m, of the approach point `above` over the point
  double miss = 0.0;    // m, how far the failing reach stayed from its target
  ReachResult above, at;
};

// The phases of the cycles the sessions of one problem planned (s), by "<arm>:<part>",
// "<arm>:<hole>" and "<arm>:<part>><hole>": what the look-ahead's model takes instead of its
// estimates, since they are the cycles the arms will run.
struct MeasuredPhase {
  double duration = 0.0;
  std::vector<Eigen::Vector3d> motion;  // as CycleModel::Phase::motion
};
struct MeasuredPhases {
  std::map<std::string, MeasuredPhase> to_part, at_part, transit, in_hole, home;
};

class Session {
 public:
  // `reach_cache`: reaches from home by target, shared by the sessions of one problem (the
  // reward field's plan and the look-ahead's ask for the same ones).
  Session(const PlanningSpace& space, const AssemblyPlannerOptions& options,
          const AssemblyProblem& problem, std::map<std::string, ReachEntry>* reach_cache,
          MeasuredPhases* measured);

  PlanResult Run();

  // The look-ahead's model of what is left to do (plan/cycle_schedule.h), estimated from the same
  // reaches the cycles are planned from; Calibrate puts in what was planned since. `part_of` /
  // `hole_of` map the model's slots to the session's.
  CycleModel EstimateCycleModel(std::vector<int>* part_of, std::vector<int>* hole_of);

  // The phases of cycles planned before (by any session of the problem) replace the model's
  // estimates; the other estimates are scaled by the median ratio of planned to estimated over
  // the arm's phases of the same kind. The estimates time straight joint lines and the reaches'
  // raw descents; the planned cycles add via points, straightened descents and turned jaws.
  void Calibrate(CycleModel* m) const;
  void Calibrate(int a, CycleModel* m) const;

  // The arms follow `schedule` (of a model built by BuildCycleModel with these maps) before
  // the reward field's rule decides anything.
  void Follow(const CycleSchedule& schedule, const std::vector<int>& part_of,
              const std::vector<int>& hole_of);

 private:
  const std::string& Name(int a) const { return space_.arm(a).name(); }

  Eigen::Vector3d GraspPoint(const Part& p) const;
  Eigen::Vector3d InsertionPoint(const Hole& h, const Part& p) const;
  // What a grasp or an insertion asks of the reaches down to it, from its verification
  // tolerance (narrowed by the belief's error and the object's pose bound): a share of it for
  // the TCP, the rest for how the part hangs (the gripper's tilt over the lever below, the
  // path between the descent's corrections).
  static constexpr double kReachShare = 0.5;
  ReachPrecision GraspPrecision(const Part& p) const;
  // `tcp_target`: the TCP at the release. The part's axis crosses the hole's opening between
  // its lower end (entering) and the opening's height (released): aiming at the middle of the
  // two halves the offset a tilt makes at either, and the tilt may take the rest of the play
  // there.
  ReachPrecision InsertionPrecision(const Hole& h, const Eigen::Vector3d& tcp_target) const;
  double NarrowedTolerance(const std::map<std::string, double>& tolerances,
                           const std::string& key) const;

  // A reach on the body model, closed by the tool sensor the way that keeps the true path
  // straight, not only its end: the model's bias at the start (predicted minus measured TCP)
  // is added to the target, so the internal simulation's straight line is the true straight
  // line up to how the bias changes along it; what is left at the end is measured and
  // corrected by short further reaches. (PMP's own closed loop corrects the end only: the true
  // path then ends with a detour as large as the model's error, inside a hole.)
  // Moves whose path only has to stay high (`straight` false) use PMP's own closed loop.
  // `precision` narrows the tolerances for a target that needs more (an insertion whose
  // hole's pose bound leaves little of the play) and says which point of the tool's axis must
  // be on the target's vertical.
  std::optional<ReachResult> Reach(int a, const hw::Joints& from, const Eigen::Vector3d& target,
                                   std::string* why, bool straight = false,
                                   const ReachPrecision& precision = {});

  // Down to `point` from where the arm stands above it, through a point kPreEntry above it
  // where a carried part is just above a hole's opening, so that the last centimetres (into
  // the hole, around a fuse) are corrected from a measurement taken right there. The path
  // between is pulled onto the target's vertical afterwards (StraightenVertical).
  std::optional<ReachResult> Descend(int a, const hw::Joints& from, const Eigen::Vector3d& point,
                                     std::string* why, const ReachPrecision& precision = {});
  // m: the pre-entry point's height above the final one: a 51 mm fuse's bottom 20 mm above a
  // 25 mm deep hole's opening, so that the simulator's capsule around the part (it reaches the
  // part's radius below its base) stays clear of the stand's top until the part is over the
  // hole within tolerance.
  static constexpr double kPreEntry = hw::kMinApproachHeight;
  static constexpr double kReleaseLift = 0.0005;  // m
  // rad on every joint a simplified path may leave the relaxation's: about 0.1 mm at the TCP
  // on the vertical moves (into holes, around fuses), about 10 mm on the transits between
  // approach points, which only have to stay high (the simulator checks what they pass).
  static constexpr double kPathTolerance = 1e-4;
  // Into a hole the play left by the pose bounds may be a few tenths of a millimetre: 1e-4 rad
  // on every joint of a long arm adds up to that between the kept samples.
  static constexpr double kHolePathTolerance = 2e-5;
  static constexpr double kTransitTolerance = 1e-2;
  // m a carried part's bottom must keep above the tray level of its grasp point in transit:
  // tops of fuses in holes stand 66 mm above the tray, the 51 mm fuses on it lower.
  static constexpr double kTransitClearance = 0.075;

  // Transits (home to above a part, above a part to above its target) need not be straight in
  // task space, only high enough: a straight line in joint space between the configurations
  // PMP reached at their ends is the fastest way there (no joint turns back). The body model
  // anticipates where the tool goes on it; the line is taken when the anticipated TCP nowhere
  // sinks more than kLineSag below the lower end (a PMP line between the same points keeps
  // that height), otherwise the PMP path is kept. Returns the line's waypoints after `from`.
  std::optional<std::vector<hw::Joints>> JointLine(int a, const std::vector<hw::Joints>& through);
  static constexpr double kLineSag = 0.003;  // m

  // The approach heights to try, highest first.
  std::vector<double> ApproachHeights() const;

  // Whether the arm's space map represents `p` at all (its peripersonal space).
  bool InSpace(int a, const Eigen::Vector3d& p, double* distance = nullptr) const;

  // The arm's anticipation of a vertical approach to `point` from home: above it, then down.
  const ReachEntry& ReachPoint(int a, const Eigen::Vector3d& point,
                               const ReachPrecision& precision = {});

  Eigen::Vector3d Measured(int a, const ReachResult& r);
  // The TCP as a reach with ReachPrecision::lever sees it: the point `lever` down the tool's
  // axis, raised by `lever` (the TCP itself when the axis is vertical).
  Eigen::Vector3d MeasuredAt(int a, const hw::Joints& q, double lever);

  // Plans home -> part -> target -> home. `target` is where the part's grasp point is to be
  // at the release. Fails with `why` (and `part_side` telling whether the part was the
  // problem).
  std::optional<Cycle> PlanCycle(int a, const Part& part, const Eigen::Vector3d& target,
                                 int target_hole, std::string* why, bool* part_side);

  // The jaw direction (yaw, rad) at `p` that keeps the fingers farthest from the other
  // objects as perceived: parts on the tray (but `part`), parts in holes (claimed ones too) and
  // stands (but the one of `hole`, which the fingers stay above), for arm `a`'s fingers as its
  // cell file describes its gripper.
  double BestJawYaw(int a, const Eigen::Vector3d& p, const Part* part, int hole) const;

  // j6 at `q` for the jaws to open along `yaw` (mod pi: the jaws are symmetric), the smallest
  // turn within the working range, measured with the jaw sensor.
  double J6ForJawYaw(int a, const hw::Joints& q, double yaw) const;
  // Sets j6 along a descent and moves joints 1-5 of every point by the one correction that
  // brings the end's TCP back to `tcp` (where it was measured before the turn): a vertical
  // descent keeps its wrist orientation, so the swing is the same along it. Gauss-Newton on the
  // body model's Jacobian, closed by the tool sensor where there is one.
  // `lever`: the point down the tool's axis that is kept (MeasuredAt), for a tool whose axis
  // is off j6's: turning it tilts the axis another way, which moves a carried part's lower end.
  void TurnJ6KeepingTcp(int a, std::vector<hw::Joints>* path, double j6, const Eigen::Vector3d& tcp,
                        double lever = 0.0);
  // Every sample of a vertical move into a hole or down to a part pulled onto the target's
  // vertical, as the belief measures it (MeasuredAt with `lever`), by joints 1-5 through the
  // body model's Jacobian. Between the descent's corrections the path bends as the model's bias
  // changes along it, which a low-precision model makes a fraction of a millimetre inside a
  // hole. Full below the pre-entry point, blended in over the centimetre above it so that the
  // move still starts where the transit ended; no sample goes below the target.
  void StraightenVertical(int a, std::vector<hw::Joints>* path, const Eigen::Vector3d& target,
                          double lever);
  static void SetJ6(std::vector<hw::Joints>* path, double j6);
  // j6 turns evenly along the path, from where it starts to `j6` at the end.
  static void BlendJ6(std::vector<hw::Joints>* path, double j6);

  // Times the cycle exactly as the program builder will and predicts its distal points.
  bool Time(int a, Cycle* c, std::string* why);

  // Holes of the part's kind the arm reaches, in the order of preference; `fallback` gets the
  // holes of new stands that cannot be completed with the parts left.
  std::vector<int> Holes(int a, const Part& p, std::vector<int>* fallback);

  // Whether some arm other than `except` can bring the part into a hole of a stand that the
  // parts left can still complete (not a fallback hole).
  bool SomeArmCompletesWithIt(const Part& p, int except);

  // Whether some arm other than `except` can bring the part to a free hole itself.
  bool SomeArmDoesItDirectly(const Part& p, int except);

  io::Scene CurrentScene(const Part* without) const;

  struct Choice {
    int part = -1;
    int hole = -1;  // -1: relocation
    int for_arm = -1;
    double score = 0.0;
    Cycle cycle;
  };

  // The paper's ranking of a part for an arm: the map's activity from the part's centroid
  // times the reward.
  double Score(int a, const Part& p) const;

  // The arm's next cycle of the look-ahead's schedule that can still be planned; a cycle
  // whose part or hole went elsewhere, or that PMP does not plan, is dropped.
  std::optional<Choice> NextPlanned(int a, Decision* decision);

  // The parts on the tray in the arm's space, best first (`skip_reserved`: but those the
  // look-ahead's schedule holds for an arm).
  std::vector<std::pair<double, int>> Ranked(int a, bool skip_reserved) const;

  std::optional<Choice> Decide(int a, Decision* decision);

  std::optional<Choice> Relocation(int a, int i, double score);
  static constexpr std::size_t kCycleActions = 9;  // PlanCycle's
  // Empty places tried per relocation (each costs a few internal simulations).
  static constexpr int kRelocationTries = 40;
  bool spoiling_allowed_ = false;
  // m above the tray: the map's lower layer, where parts lie (a fuse's grasp point is 41 mm
  // up, its approach points 45-100 mm above that).
  static constexpr double kLowerLayer = 0.15;

  bool DecideAndCommit(int a, PlanResult* result);

  std::string WhyNot(const Part& p);

  const PlanningSpace& space_;
  const AssemblyPlannerOptions& options_;
  const AssemblyProblem& problem_;
  MotionChecker checker_;
  learn::ActivityField activity_;
  hw::ProgramBuilder builder_;
  std::vector<PmpReacher> reachers_;
  std::vector<BodyEvaluator> bodies_;
  std::vector<std::vector<learn::SharedWorkspace>> shared_;
  std::vector<Part> parts_;
  std::vector<Hole> holes_;
  std::vector<Stand> stands_;
  std::map<std::string, ReachEntry>& reach_cache_;
  MeasuredPhases& measured_;
  // The look-ahead's schedule: per arm the (part, hole) cycles still to run, in order, and the
  // parts one of them holds for an arm (the reward field's rule leaves them alone).
  std::vector<std::deque<std::pair<int, int>>> planned_;
  std::vector<char> reserved_;
  std::vector<std::unique_ptr<Cycle>> cycles_;
  std::vector<Placed> placed_;
  int reaches_ = 0;
  double last_miss_ = 0.0;  // m, of the last reach that failed
};

}  // namespace bodyspace::plan::event_driven
