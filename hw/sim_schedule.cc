#include "hw/sim_schedule.h"

#include <algorithm>
#include <sstream>

namespace bodyspace::hw {
namespace {

// The step of another arm that holds step `k` of arm `a` (an interlock not yet satisfied, else
// the wait), as (arm index, step index).
std::pair<int, int> Holder(const io::Program& program, const ExecutedSchedule& s, int a, int k) {
  const io::ProgramStep& step = program.arms[a].steps[k];
  for (const io::ProgramStep::Guard& g : step.after) {
    const int other = program.ArmIndex(g.arm);
    if (static_cast<int>(s.steps[other].size()) <= g.step) return {other, g.step};
  }
  return {program.ArmIndex(step.wait_arm), step.wait_step};
}
int BlockedOn(const io::Program& program, const ExecutedSchedule& s, int a, int k) {
  return Holder(program, s, a, k).first;
}
int AwaitedStep(const io::Program& program, const ExecutedSchedule& s, int a, int k) {
  return Holder(program, s, a, k).second;
}

}  // namespace

double ExecutedSchedule::Shift(const io::Program& program, int arm, int step) const {
  return steps[arm][step].start - program.arms[arm].steps[step].t_start;
}

ExecutedSchedule ExecuteSchedule(const io::Program& program,
                                 const std::vector<double>& time_scale) {
  const int n = static_cast<int>(program.arms.size());
  auto scale = [&](int a) { return a < static_cast<int>(time_scale.size()) ? time_scale[a] : 1.0; };
  ExecutedSchedule s;
  s.steps.resize(n);
  std::vector<double> clock(n, 0.0);
  for (int a = 0; a < n; ++a) {
    if (!program.arms[a].steps.empty()) clock[a] = program.arms[a].steps.front().t_start;
  }
  // Each pass runs every step that can run; a pass without progress while steps remain is a
  // deadlock. At most (total steps) passes.
  while (true) {
    bool progress = false, remaining = false;
    for (int a = 0; a < n; ++a) {
      const auto& steps = program.arms[a].steps;
      auto& done = s.steps[a];
      while (done.size() < steps.size()) {
        const io::ProgramStep& step = steps[done.size()];
        ExecutedStep e;
        e.index = step.index;
        e.start = clock[a];
        bool guarded = false;
        for (const io::ProgramStep::Guard& g : step.after) {
          const auto& theirs = s.steps[program.ArmIndex(g.arm)];
          if (static_cast<int>(theirs.size()) <= g.step) {
            guarded = true;  // not ended yet
            break;
          }
          e.start = std::max(e.start, theirs[g.step].end);
        }
        if (guarded) break;
        if (step.type == io::StepType::kWait) {
          const int other = program.ArmIndex(step.wait_arm);
          const auto& theirs = s.steps[other];
          if (static_cast<int>(theirs.size()) <= step.wait_step) break;  // not ended yet
          e.end = std::max(e.start, theirs[step.wait_step].end);
        } else {
          e.end = e.start + scale(a) * step.Duration();
        }
        clock[a] = e.end;
        done.push_back(e);
        progress = true;
      }
      remaining = remaining || done.size() < steps.size();
    }
    if (!remaining) {
      s.complete = true;
      break;
    }
    if (!progress) break;
  }
  for (int a = 0; a < n; ++a) {
    if (!s.steps[a].empty()) s.makespan = std::max(s.makespan, s.steps[a].back().end);
  }
  if (s.complete) return s;

  // Every stuck arm waits for a step of another stuck arm (a finished arm has run all its
  // steps), so following the waits from any stuck arm must come back to an arm seen before.
  int a = 0;
  while (s.steps[a].size() == program.arms[a].steps.size()) ++a;
  std::vector<int> seen_at(n, -1);
  std::vector<std::pair<int, int>> chain;
  while (seen_at[a] < 0) {
    seen_at[a] = static_cast<int>(chain.size());
    const int k = static_cast<int>(s.steps[a].size());
    chain.emplace_back(a, k);
    a = BlockedOn(program, s, a, k);
  }
  s.cycle.assign(chain.begin() + seen_at[a], chain.end());
  std::ostringstream m;
  m << "deadlock: ";
  for (std::size_t i = 0; i < s.cycle.size(); ++i) {
    const auto [arm, step] = s.cycle[i];
    const int other = BlockedOn(program, s, arm, step);
    const int awaited = AwaitedStep(program, s, arm, step);
    const int other_at = static_cast<int>(s.steps[other].size());
    m << (i ? "; " : "") << program.arms[arm].name << " step " << step << " waits for "
      << program.arms[other].name << " step " << awaited << ", but " << program.arms[other].name
      << " is held at its step " << other_at;
    const double stuck =
        s.steps[arm].empty() ? program.arms[arm].steps.front().t_start : s.steps[arm].back().end;
    s.deadlock_time = std::max(s.deadlock_time, stuck);
  }
  m << " (a cycle of waits)";
  s.message = m.str();
  return s;
}

void JointTrack::Add(double time, const Joints& joints) {
  if (!t.empty() && time <= t.back() + kScheduleTimeEpsilon) return;
  t.push_back(time);
  q.push_back(joints);
}

Joints JointTrack::At(double time) {
  if (time <= t.front()) return q.front();
  if (time >= t.back()) return q.back();
  while (cursor + 1 < t.size() && t[cursor + 1] < time) ++cursor;
  const double span = t[cursor + 1] - t[cursor];
  const double f = span > 0 ? (time - t[cursor]) / span : 1.0;
  return q[cursor] + f * (q[cursor + 1] - q[cursor]);
}

JointTrack ExecutedTrack(const io::Program& program, const ExecutedSchedule& schedule, int arm,
                         double time_scale) {
  JointTrack track;
  const io::ArmProgram& ap = program.arms[arm];
  track.Add(0.0, ap.home);
  const std::vector<ExecutedStep>& executed = schedule.steps[arm];
  for (std::size_t k = 0; k < executed.size(); ++k) {
    const io::ProgramStep& s = ap.steps[k];
    if (s.type != io::StepType::kMove) continue;
    for (std::size_t i = 0; i < s.trajectory.t.size(); ++i) {
      track.Add(executed[k].start + time_scale * (s.trajectory.t[i] - s.t_start),
                s.trajectory.q[i]);
    }
  }
  return track;
}

void SortUniqueTimes(std::vector<double>* times) {
  std::sort(times->begin(), times->end());
  std::vector<double> unique;
  unique.reserve(times->size());
  for (double t : *times) {
    if (unique.empty() || t > unique.back() + kScheduleTimeEpsilon) unique.push_back(t);
  }
  times->swap(unique);
}

}  // namespace bodyspace::hw
