#pragma once

#include <Eigen/Core>
#include <array>
#include <limits>
#include <string>
#include <vector>

namespace bodyspace::plan {

// The look-ahead's view of a layout: every cycle an arm can run (home, a part, a hole, home),
// timed from the arm's internal simulation, and which cycles of different arms may not run at
// the same time. It is built by the event-driven planner from its own reaches (PMP on the
// learnt body model, timed as the program builder times them), so a schedule of the model is a
// schedule of the planner's own cycles.
//
// A cycle runs in five phases, as the planner's steps do: to above the part; down, grasp, up;
// across to above the hole; down, release, up; home. Each phase has a footprint: the distal
// points (flange and wrist, as the motion checker compares them) that the body model
// anticipates at the phase's configurations (above and at the part; half-way across; above and
// in the hole). Two phases of different arms conflict when their footprints come closer than the
// motion checker's threshold; a phase that would overlap a conflicting one in time waits for its
// end, as the planner waits on the end of the other arm's step. The footprints stand for the
// motion between them, so the model is coarser than the planner's time-aligned check: it may see
// a conflict the planner does not and, between two transits far from both ends, miss one.
struct CycleModel {
  static constexpr double kNever = std::numeric_limits<double>::infinity();
  static constexpr int kPhases = 5;

  struct PartSlot {
    std::string id;
    int kind = 0;
  };
  struct HoleSlot {
    std::string name;
    int kind = 0;  // the part kind it accepts
    int stand = -1;
  };
  struct StandSlot {
    int holes = 0;   // all of them
    int filled = 0;  // already holding a part before the plan
  };
  using Footprint = std::vector<Eigen::Vector3d>;
  struct Phase {
    double duration = kNever;  // s; kNever where it cannot be run
    Footprint footprint;
    // The distal points along the phase as planned, every time_step s (flange, wrist, flange,
    // ...); empty when the phase has only been estimated. Two planned phases are compared
    // point by point in time, as the planner compares motions.
    std::vector<Eigen::Vector3d> motion;
    // A sphere around every point of the phase (Bound; radius < 0: not computed), so that two
    // phases far apart are told apart without comparing their points.
    Eigen::Vector3d centre = Eigen::Vector3d::Zero();
    double radius = -1.0;
  };

  int num_arms = 0;
  std::vector<PartSlot> parts;
  std::vector<HoleSlot> holes;  // the free ones only
  std::vector<StandSlot> stands;
  // Indexed by PickIndex / TransitIndex / PlaceIndex.
  std::vector<std::array<Phase, 2>> pick;   // to above the part; down, grasp, up
  std::vector<Phase> transit;               // across to above the hole
  std::vector<std::array<Phase, 2>> place;  // down, release, up; home
  double threshold = 0.30;                  // m, the motion checker's
  double time_step = 0.05;                  // s between the samples of a phase's motion
  bool serialise_all = false;               // every pair of phases of different arms conflicts

  // Sizes the tables for the slots already filled in, every phase kNever.
  void Allocate();
  // Computes every phase's bounding sphere, once its footprint and motion are final.
  void Bound();
  int PickIndex(int arm, int part) const { return arm * static_cast<int>(parts.size()) + part; }
  int PlaceIndex(int arm, int hole) const { return arm * static_cast<int>(holes.size()) + hole; }
  int TransitIndex(int arm, int part, int hole) const {
    return PickIndex(arm, part) * static_cast<int>(holes.size()) + hole;
  }
  // Phase k (0..kPhases-1) of arm `arm`'s cycle (part, hole).
  const Phase& PhaseOf(int arm, int part, int hole, int k) const;
  // s, the whole cycle; kNever when it cannot be run (kinds differ, or a phase is not reached).
  double Duration(int arm, int part, int hole) const;
  bool Feasible(int arm, int part, int hole) const { return Duration(arm, part, hole) < kNever; }
  // Whether phase x of arm a's cycle (p, h), started at x_start, and phase y of arm b's cycle
  // (q, k), started at y_start, come too close while they overlap in time: by their motions
  // where both were planned, else by the motion of one against the other's footprint, else by
  // the footprints.
  bool Conflict(int a, int p, int h, int x, double x_start, int b, int q, int k, int y,
                double y_start) const;
};

struct PlannedCycle {
  int part = -1;
  int hole = -1;
  bool operator==(const PlannedCycle&) const = default;
};

// Which arm does which part into which hole, in what order: one list per arm. Arms take their
// next cycle in the order they become free (the planner's dispatch rule).
struct CycleSchedule {
  std::vector<std::vector<PlannedCycle>> arms;
  int size() const;
};

struct TimedCycle {
  int arm = -1;
  PlannedCycle cycle;
  double start = 0.0;                              // s, after any wait
  std::array<double, CycleModel::kPhases> ends{};  // s, of each phase
  double end = 0.0;                                // s, back home
  double waited = 0.0;                             // s
};

struct ScheduleOutcome {
  bool valid = false;
  std::string why;  // when not valid
  int insertions = 0;
  int completed = 0;  // stands with every hole filled at the end
  double makespan = 0.0;
  double wait = 0.0;              // s, summed
  std::vector<TimedCycle> timed;  // in dispatch order
};

// Arms taking cycles one after the other on the model: when each is free and the cycle it ran
// last, which is the only one of an arm a later cycle of another can overlap (the arm free
// first always goes next).
class Dispatch {
 public:
  explicit Dispatch(const CycleModel& model);
  // When arm `arm` would run `cycle` next: from when it is free, after every phase of the other
  // arms' last cycles that conflicts with a phase of this one it would overlap.
  TimedCycle Time(int arm, const PlannedCycle& cycle) const;
  void Commit(const TimedCycle& timed);
  double free(int arm) const { return free_[arm]; }
  const TimedCycle* last(int arm) const { return has_last_[arm] ? &last_[arm] : nullptr; }
  double makespan() const { return makespan_; }

 private:
  const CycleModel* model_;
  std::vector<double> free_;
  std::vector<TimedCycle> last_;
  std::vector<char> has_last_;
  double makespan_ = 0.0;
};

// Plays the schedule out on the model. Not valid when a part or a hole is used twice, a kind
// does not match or a cycle cannot be run.
ScheduleOutcome Evaluate(const CycleModel& model, const CycleSchedule& schedule);

// Most insertions, then most completed stands, then the shortest makespan (1e-9 s apart).
bool Better(const ScheduleOutcome& x, const ScheduleOutcome& y);

}  // namespace bodyspace::plan
