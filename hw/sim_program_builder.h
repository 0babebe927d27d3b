#pragma once

#include <optional>
#include <string>
#include <vector>

#include "hw/cell.h"
#include "hw/reachability.h"
#include "hw/trajectory_timing.h"
#include "io/program.h"
#include "io/scene.h"

namespace bodyspace::hw {

// Assembles a bodyspace.program/1 for a cell step by step. Moves are timed with the arms' rated
// limits by TimeJointPath (hw/trajectory_timing.h), steps follow each other without gaps and
// every move starts where the arm stands, so the format's rules hold by construction. Meant for
// hand-written programs (tests, demos, scripted baselines) and for planners that produce joint
// paths; it does not check safety: that is the simulator's job (hw/sim.h).
//
// Every arm of the cell takes part, starting at time 0 at its home configuration.
class ProgramBuilder {
 public:
  // `scene` is the scene the program is for (its digest goes into the program).
  ProgramBuilder(const Cell& cell, const io::Scene& scene,
                 const TrajectoryTimingOptions& timing = {});

  // A straight joint-space move to `target` (rad). Returns the step's index, or -1 when the arm
  // is already there (no step is added). Throws Error for an unknown arm or invalid timing.
  int MoveTo(const std::string& arm, const Joints& target);
  // A move through `path` (rad), from where the arm stands; same return as MoveTo.
  int MoveAlong(const std::string& arm, const std::vector<Joints>& path);
  // Top-down moves with the inverse kinematics of the arm AS BUILT (hw::SolveTopDownIk on
  // Cell::true_arms(), gripper vertical, j6 kept, seeded where the arm stands): scripted
  // programs for the simulator's tests and benchmarks, which may know what only the judge
  // knows; planners hand joint paths to MoveAlong instead. A joint-space move to the solution
  // for `tcp` (world, m), and a move along the straight TCP line to `tcp` through solutions every
  // `line_step` (m), for approaching and leaving parts and holes. Throw Error when a point is not
  // reachable. With `jaw_yaw` (rad about world z), j6 turns the gripper so that its jaws open along
  // that direction (mod pi: the jaws are symmetric), e.g. across a stand so that the fingers clear
  // the parts in the neighbouring holes.
  int MoveToTcp(const std::string& arm, const Eigen::Vector3d& tcp,
                std::optional<double> jaw_yaw = std::nullopt);
  int MoveLineTo(const std::string& arm, const Eigen::Vector3d& tcp, double line_step = 0.01);
  void set_ik_options(const TopDownIkOptions& ik) { ik_ = ik; }

  // Closes the gripper on `object` with the TCP at `tcp` (world, m) for `duration` (s).
  int Grasp(const std::string& arm, const std::string& object, const Eigen::Vector3d& tcp,
            double duration = 0.5);
  // Opens the gripper: into `hole`, or onto the tray when it is empty.
  int Release(const std::string& arm, const std::string& object,
              const std::optional<std::string>& hole, const Eigen::Vector3d& tcp,
              double duration = 0.5);
  // Waits until step `step` of `other_arm` has ended; that step must exist already (its end
  // time is the wait's end). Throws Error otherwise.
  int WaitFor(const std::string& arm, const std::string& other_arm, int step);

  double Now(const std::string& arm) const;           // s, when the arm's next step starts
  const Joints& Where(const std::string& arm) const;  // rad, where it stands then
  const io::ArmProgram& ArmSteps(const std::string& arm) const;

  // The program (validated by io::ValidateProgram; throws Error if a rule is broken).
  io::Program Build() const;

 private:
  struct ArmState {
    double now = 0.0;
    Joints q = Joints::Zero();
  };
  int Index(const std::string& arm) const;  // throws Error for an unknown arm
  int Append(int a, io::ProgramStep step);

  Joints SolveIk(int a, const Eigen::Vector3d& tcp, const Joints& start) const;

  const Cell& cell_;
  TrajectoryTimingOptions timing_;
  TopDownIkOptions ik_;
  io::Program program_;
  std::vector<ArmState> state_;
};

}  // namespace bodyspace::hw
