#pragma once

#include <cmath>
#include <map>
#include <string>
#include <vector>

#include "hw/cell.h"
#include "hw/sim.h"
#include "io/program.h"
#include "io/scene.h"

namespace bodyspace::hw {

// Interlocks for every anticipated arm-arm conflict. Two controllers share no clock:
// a program whose arms pass through the same space at different times is safe only while both
// run at the planned speed. Here every pair of steps of different arms is compared by what the
// arms occupy during them, whatever the timing: the capsules of the links, the gripper and a
// held part at every configuration of the step (a move's samples, at most max_joint_step
// apart; the configuration held during a grasp, release or wait). Two steps whose volumes
// come closer than `margin` must not overlap in time, so the program must order them: when its
// steps, waits and interlocks already do, nothing is added; otherwise the step that starts
// later in the plan gets an interlock on the other (io::ProgramStep::after: it starts when that
// step has ended). An arm also stands between two of its steps (waiting for an interlock) at
// the pose they share, so the other arm's step is ordered against the whole run of consecutive
// steps that conflict with it, before the first or after the last, never in between. An
// interlock is added only between steps the program leaves unordered, so the order stays
// acyclic: no deadlock. Executed in any timing, two steps that run at once then never
// conflict, nor does a step with a pose an arm stands at meanwhile: the program stays safe when
// an arm runs slower (or faster) than planned.
//
// An interlock that the planned times do not already satisfy (two conflicting steps the plan
// overlapped in time, safe only by their timing) delays the later step; the program is then
// retimed to its executed schedule, so its stated times stay the simulator's.
//
// Kinematics: cell.true_arms() (the simulator's: the belief during verification, see
// plan/verified_planning.h); the held parts' sizes from the scene and the cell's catalogue.
struct InterlockOptions {
  // m between the swept volumes of two steps below which they conflict: the simulator's
  // arm-arm margin (SimOptions::arm_arm_margin) or more.
  double margin = 0.010;
  // rad: a move's configurations are checked at least this finely (the simulator's step).
  double max_joint_step = M_PI / 180.0;

  bool IsValid(std::string* error) const;
};

struct InterlockSummary {
  int step_pairs = 0;            // pairs of steps of different arms compared
  int conflicts = 0;             // pairs whose volumes come within the margin
  int ordered = 0;               // conflicts the program already ordered (steps, waits, interlocks)
  int added = 0;                 // interlocks added
  int delayed = 0;               // added interlocks that move a step later than planned
  double makespan_before = 0.0;  // s, planned
  double makespan_after = 0.0;   // s, after retiming
  std::string BriefReport() const;
};

// The program with interlocks added (and retimed when one delays a step). Throws Error for
// options that fail IsValid, a program arm the cell lacks, a program that does not run to its
// end (a deadlock in its own waits), or one whose waits put a step of one arm between two
// conflicting steps of another (no interlock can fix that: re-plan).
io::Program AddInterlocks(const Cell& cell, const io::Scene& scene, const io::Program& program,
                          const InterlockOptions& options = {},
                          InterlockSummary* summary = nullptr);

// True when no pair of steps of different arms whose volumes conflict can run at once: every
// such step is ordered before or after the other arm's whole run of conflicting steps by the
// program's steps, waits and interlocks. `unordered` (optional)
// gets "<arm> step <i> / <arm> step <j>" for each pair that is not.
bool FullyInterlocked(const Cell& cell, const io::Scene& scene, const io::Program& program,
                      const InterlockOptions& options = {},
                      std::vector<std::string>* unordered = nullptr);

// The simulator's check of a program at other speeds: each arm in turn runs `factor` times
// slower than planned (the others at the planned speed), and then every arm but it does.
struct SlowedArmsResult {
  int runs = 0;                       // simulations
  int arm_arm_violations = 0;         // over all runs
  int other_violations = 0;           // anything else the simulator found (grasps, objects, limits)
  std::vector<std::string> messages;  // the first violation of each failing run
  bool ok() const { return arm_arm_violations == 0; }
};
SlowedArmsResult SimulateSlowedArms(const Cell& cell, const io::Scene& scene,
                                    const io::Program& program, double factor,
                                    const SimOptions& options = {});

}  // namespace bodyspace::hw
