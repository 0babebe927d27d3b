#pragma once

#include <string>
#include <vector>

#include "hw/robot_model.h"
#include "io/program.h"

namespace bodyspace::hw {

// When each step of a program really runs. Two controllers without a common clock execute
// their arm's steps one after the other (facts.md, "Robot programs"): a move takes its
// trajectory's duration, a grasp or release its stated duration, and a wait ends as soon as the
// named step of the other arm has ended (at once when it already has). The times a program
// states are the planner's prediction; the simulator checks the executed timeline.
struct ExecutedStep {
  int index = 0;
  double start = 0.0;  // s
  double end = 0.0;    // s
};

struct ExecutedSchedule {
  // False when a cycle of waits stops the program: then `message` names the cycle and
  // `steps` holds what ran until then.
  bool complete = false;
  std::string message;
  // The waits of the cycle as (arm index, step index), when !complete.
  std::vector<std::pair<int, int>> cycle;
  double deadlock_time = 0.0;                    // s, when the last arm of the cycle got stuck
  std::vector<std::vector<ExecutedStep>> steps;  // per program arm
  double makespan = 0.0;                         // s, latest end

  // Executed start minus planned start of a step (s): how much later than planned it runs.
  double Shift(const io::Program& program, int arm, int step) const;
};

// Runs the timeline of `program` (validated by io's reader). An arm's first step starts at
// its t_start (an arm may start late); afterwards each step starts when the previous one ends
// and every step of another arm its interlocks ("after") name has ended.
// `time_scale` (per program arm, empty: all 1) stretches an arm's moves, grasps and releases:
// 2 is an arm running at half the planned speed (a lower monitor speed on its pendant, a
// slower controller), which a program must survive without relying on the planned timing.
ExecutedSchedule ExecuteSchedule(const io::Program& program,
                                 const std::vector<double>& time_scale = {});

// An arm's motion on the executed timeline: keyframes, linear in joint space between them, held
// before the first and after the last (what the simulator checks and the replay draws).
struct JointTrack {
  std::vector<double> t;
  std::vector<Joints> q;
  std::size_t cursor = 0;

  // A keyframe; one at the same instant as the last (a move starting where the previous ended)
  // is dropped, the first kept.
  void Add(double time, const Joints& joints);
  // Configuration at `time`; calls must come in non-decreasing time (the cursor only advances).
  Joints At(double time);
};

// Grid times closer than this are one time (s).
inline constexpr double kScheduleTimeEpsilon = 1e-9;

// The keyframes of program arm `arm`'s moves at their executed times (a move's trajectory
// stretched by `time_scale`), from its home at 0.
JointTrack ExecutedTrack(const io::Program& program, const ExecutedSchedule& schedule, int arm,
                         double time_scale = 1.0);

// Sorts `times` and keeps one of every run closer than kScheduleTimeEpsilon.
void SortUniqueTimes(std::vector<double>* times);

}  // namespace bodyspace::hw
