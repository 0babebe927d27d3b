#pragma once

#include <Eigen/Core>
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
// A cycle has two halves: the pick (home, down to the part, grasp, up) and the place (across to
// the hole, down, release, up, home). Each half has a footprint: the distal points (flange and
// wrist, as the motion checker compares them) that the body model anticipates at its
// configurations: above and at the part for the pick; half-way across, above and in the hole for
// the place. Two halves of different arms conflict when their footprints come closer than the
// motion checker's threshold; a half that would overlap a conflicting one waits for its end, as
// the planner's wait on the other arm's step does. The footprints stand for the motion between
// them, so the model is coarser than the planner's time-aligned check: it may see a conflict the
// planner does not and, between two transits far from both ends, miss one the planner sees.
struct CycleModel {
  static constexpr double kNever = std::numeric_limits<double>::infinity();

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

  int num_arms = 0;
  std::vector<PartSlot> parts;
  std::vector<HoleSlot> holes;  // the free ones only
  std::vector<StandSlot> stands;
  // s; kNever where the arm does not take the part (or cannot reach the hole). Indexed by
  // PickIndex / PlaceIndex / TransitIndex.
  std::vector<double> pick;     // home -> part -> lifted
  std::vector<double> place;    // above the hole -> released -> home
  std::vector<double> transit;  // lifted over the part -> above the hole
  std::vector<Footprint> pick_footprint;
  std::vector<Footprint> place_footprint;     // the hole's part (above it, in it)
  std::vector<Footprint> transit_footprint;   // half-way across
  double threshold = 0.30;                    // m, the motion checker's
  bool serialise_all = false;                 // every pair of cycles of different arms conflicts

  // Sizes the tables for the slots already filled in, every time kNever.
  void Allocate();
  int PickIndex(int arm, int part) const { return arm * static_cast<int>(parts.size()) + part; }
  int PlaceIndex(int arm, int hole) const { return arm * static_cast<int>(holes.size()) + hole; }
  int TransitIndex(int arm, int part, int hole) const {
    return PickIndex(arm, part) * static_cast<int>(holes.size()) + hole;
  }
  // s, the whole cycle; kNever when it cannot be run (kinds differ, or a half is not reached).
  double Duration(int arm, int part, int hole) const;
  double PickDuration(int arm, int part) const { return pick[PickIndex(arm, part)]; }
  bool Feasible(int arm, int part, int hole) const { return Duration(arm, part, hole) < kNever; }

  // Whether the half `x_half` (0 pick, 1 place) of arm a's cycle (p, h) and the half `y_half`
  // of arm b's cycle (q, k) must not overlap in time.
  bool Conflict(int a, int p, int h, int x_half, int b, int q, int k, int y_half) const;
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
  double start = 0.0;     // s, after any wait
  double pick_end = 0.0;  // s
  double end = 0.0;       // s, back home
  double waited = 0.0;    // s
};

struct ScheduleOutcome {
  bool valid = false;
  std::string why;  // when not valid
  int insertions = 0;
  int completed = 0;  // stands with every hole filled at the end
  double makespan = 0.0;
  double wait = 0.0;  // s, summed
  std::vector<TimedCycle> timed;  // in dispatch order
};

// Arms taking cycles one after the other on the model: when each is free and the cycle it ran
// last, which is the only one of an arm a later cycle of another can overlap (the arm free
// first always goes next).
class Dispatch {
 public:
  explicit Dispatch(const CycleModel& model);
  // When arm `arm` would run `cycle` next: from when it is free, after every half of the other
  // arms' last cycles that conflicts with the half of this one it would overlap.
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
