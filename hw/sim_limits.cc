#include <algorithm>
#include <vector>

#include "hw/sim_internal.h"
#include "hw/trajectory_timing.h"

namespace bodyspace::hw::sim_internal {

using io::SimViolation;
using io::StepType;
using io::ViolationKind;

void CheckJointMotion(const std::vector<Track>& tracks, const io::Program& program,
                      const ExecutedSchedule& schedule, const std::vector<double>& time_scale,
                      const SimOptions& options, io::SimReport* report) {
  std::vector<SimViolation>& violations = report->violations;
  for (const Track& tr : tracks) {
    if (tr.program_arm < 0) continue;
    const io::ArmProgram& ap = program.arms[tr.program_arm];
    const RobotModel& model = tr.arm->model;
    const auto& executed = schedule.steps[tr.program_arm];
    bool left_range = false;
    // A run of consecutive moves: speeds and accelerations are finite differences across it.
    std::vector<double> run_t;
    std::vector<Joints> run_q;
    std::vector<int> run_step;
    auto flush_run = [&] {
      if (run_t.size() >= 2) {
        const LimitExcess e =
            FindLimitExcess(run_t, run_q, model.max_velocity(), model.max_acceleration(),
                            options.speed_limit_fraction, options.check_acceleration);
        if (e.found) {
          SimViolation v;
          v.kind = e.acceleration ? ViolationKind::kJointAcceleration : ViolationKind::kJointSpeed;
          v.time = v.end_time = v.worst_time = e.time;
          v.arms = {ap.name};
          v.links = {model.joint_names()[e.joint]};
          v.step = run_step[std::min<std::size_t>(e.sample, run_step.size() - 1)];
          v.distance = e.value;
          v.limit = e.limit;
          v.where = tr.arm->TcpInWorld(run_q[e.sample]);
          v.message = At(e.time) + ": " + ap.name + " step " + std::to_string(*v.step) + ": " +
                      model.joint_names()[e.joint] + " " +
                      (e.acceleration ? "accelerates at " + Fixed(e.value, 2) + " rad/s^2, limit " +
                                            Fixed(e.limit, 2) + " rad/s^2"
                                      : "moves at " + Fixed(e.value, 3) + " rad/s, limit " +
                                            Fixed(e.limit, 3) + " rad/s") +
                      " (" + Fixed(options.speed_limit_fraction * 100.0, 0) + " % of rated)";
          violations.push_back(v);
        }
      }
      run_t.clear();
      run_q.clear();
      run_step.clear();
    };
    for (std::size_t k = 0; k < executed.size(); ++k) {
      const io::ProgramStep& s = ap.steps[k];
      if (s.type != StepType::kMove) {
        flush_run();  // the arm is at rest during any other step
        continue;
      }
      const double scale = time_scale[tr.program_arm];
      bool limit_reported = false;  // one limit violation per step says what is wrong
      for (std::size_t i = 0; i < s.trajectory.t.size(); ++i) {
        const Joints& q = s.trajectory.q[i];
        const double t = executed[k].start + scale * (s.trajectory.t[i] - s.t_start);
        if (!(i == 0 && !run_t.empty())) {  // consecutive moves share their boundary sample
          run_t.push_back(t);
          run_q.push_back(q);
          run_step.push_back(static_cast<int>(k));
        }
        for (int j = 0; j < RobotModel::kNumJoints && !limit_reported; ++j) {
          const bool low = q[j] < model.lower()[j] - 1e-9;
          const bool high = q[j] > model.upper()[j] + 1e-9;
          if (low || high) {
            SimViolation v;
            v.kind = ViolationKind::kJointLimit;
            v.time = v.end_time = v.worst_time = t;
            v.arms = {ap.name};
            v.links = {model.joint_names()[j]};
            v.step = static_cast<int>(k);
            v.distance = low ? model.lower()[j] - q[j] : q[j] - model.upper()[j];
            v.limit = low ? model.lower()[j] : model.upper()[j];
            v.where = tr.arm->TcpInWorld(q);
            v.message = At(t) + ": " + ap.name + " step " + std::to_string(k) + ": " +
                        model.joint_names()[j] + " = " + Fixed(q[j], 4) + " rad is beyond its " +
                        (low ? "lower" : "upper") + " limit " + Fixed(*v.limit, 4) + " rad";
            violations.push_back(v);
            limit_reported = true;
          }
        }
        if (!left_range && !tr.arm->WithinWorkingRange(q, 1e-6)) {
          left_range = true;
          report->warnings.push_back(ap.name + " leaves its working joint range (the learnt " +
                                     "models' domain) at " + Secs(t) + " in step " +
                                     std::to_string(k));
        }
      }
    }
    flush_run();
  }
}

}  // namespace bodyspace::hw::sim_internal
