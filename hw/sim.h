#pragma once

#include <Eigen/Core>
#include <cmath>
#include <map>
#include <string>
#include <vector>

#include "hw/cell.h"
#include "hw/world.h"
#include "io/program.h"
#include "io/scene.h"
#include "io/sim_report.h"

namespace bodyspace::hw {

// The cell simulator: the ground truth a program is judged by before it goes to the robots.
// It executes every arm's steps on the TRUE kinematics (hw::RobotModel from the URDFs, never a
// learnt model) in a tracked world (hw::World) and checks
//  - joint limits (URDF), speeds and accelerations (finite differences, hw/trajectory_timing.h);
//  - the executed timeline: a wait ends when the named step of the other arm has ended; a
//    cycle of waits is a deadlock (hw/sim_schedule.h);
//  - clearance between different arms: capsules of every link, the gripper and a held part,
//    against a margin (TrajOpt / cuRobo use 10-25 mm; facts.md). An arm's own links are not
//    checked against each other: one posture per arm keeps them apart, and adjacent links
//    overlap by construction;
//  - arms against the table and static objects, held parts against objects (a part entering
//    a free hole with its axis within tolerance is not touching the stand) and the table;
//  - the world: grasps and releases within the catalogue's tolerances (hw::WorldOptions).
// Motion is linear in joint space between trajectory samples; all arms are evaluated on one
// time grid holding every arm's samples and every step boundary, refined until no joint moves
// more than max_joint_step between grid points. Still phases (both arms waiting, grasping) are
// evaluated once.
struct SimOptions {
  double arm_arm_margin = 0.010;  // m between capsules of different arms (held parts included)
  // m between an arm's capsules and static objects. The gripper's fingers must pass 6 mm from
  // a fuse they close on (finger capsules at +-25 mm, radius 12 mm, around a 14 mm fuse), so
  // this margin is smaller than the arm-arm one.
  double arm_object_margin = 0.002;
  double arm_table_margin = 0.005;  // m between an arm's capsules and the table under the tray
  // m between a held part and static objects; a part in contact with the tray or a hole's
  // floor is judged with world.contact_tolerance instead.
  double part_object_margin = 0.001;
  // m added to both object margins for single static objects (by id): a detected object's own
  // pose bound, so that a program judged on the detected scene still clears the object where
  // it really is.
  std::map<std::string, double> object_margins;
  // Fraction of the rated joint speeds and accelerations a program may use, (0, 1]: 1 checks the
  // arms' physical limits; a cell that runs at a fixed override can demand it here.
  double speed_limit_fraction = 1.0;
  bool check_acceleration = true;
  double max_joint_step = M_PI / 180.0;  // rad between evaluated configurations of an arm
  // Check that the program's scene_sha256 is io::SceneDigest(scene): a program planned for
  // another scene must not run.
  bool check_scene_digest = true;
  // A grasp or release whose stated TCP is farther than this from the true TCP gets a warning
  // (m): the planner's own model disagrees with the arm.
  double stated_tcp_tolerance = 0.002;
  // A step that runs more than this earlier or later than the program says gets a warning (s).
  double timing_tolerance = 1e-3;
  // Minimum duration of a grasp and of a release (s): the PG70's jaws (83 mm/s) need about
  // 0.2 s to close on a fuse from an opening that clears it.
  double min_gripper_time = 0.2;
  bool record_traces = true;  // keep TCP traces for the figures
  // Arm name -> factor on its moves', grasps' and releases' durations, in [0.1, 10] (absent:
  // 1): 2 runs the arm at half the planned speed. The program must stay safe: its interlocks,
  // not its timing, keep the arms apart (hw/interlock.h). Speed limits are checked on the
  // stretched motion; waits and interlocks still end when their step has.
  std::map<std::string, double> arm_time_scale;
  WorldOptions world;

  bool IsValid(std::string* error) const;
  nlohmann::json ToJson() const;
};

enum class SimStatus {
  kOk,              // safe and correct
  kUnsafe,          // a collision, a limit or a speed
  kIncorrect,       // a grasp or release fails
  kDeadlock,        // a cycle of waits
  kMismatch,        // the program does not fit the cell or the scene
  kInvalidOptions,  // see SimOptions::IsValid
};
const char* SimStatusName(SimStatus status);

struct SimulationSummary {
  SimStatus status = SimStatus::kInvalidOptions;
  std::string message;  // the first violation (or why nothing ran), one line
  // Everything report.json holds: verdict, violations, clearances, times per arm, stands.
  io::SimReport report;
  // Per cell arm: TCP positions (world, m) at the evaluated times (when record_traces).
  std::vector<std::string> trace_arms;
  std::vector<std::vector<double>> trace_times;
  std::vector<std::vector<Eigen::Vector3d>> tcp_traces;
  io::Scene final_scene;  // the world after the program (World::AsScene)
  int distance_queries = 0;
  double wall_time = 0.0;  // s

  bool ok() const { return status == SimStatus::kOk; }
  const io::SimViolation* FirstViolation() const;
  std::string BriefReport() const;
  std::string FullReport() const;
};

// The judge's gripper rules from the cell file's grippers (io::GripperDescription): the capture
// range of the narrowest, centring only when every arm's fingers centre, the shortest grasp of
// the slowest jaws. The world's rules are the cell's, not each arm's: with the one gripper kind
// of the reference cell they are the same.
void ApplyCellGrippers(const Cell& cell, SimOptions* options);

// Simulates `program` in `cell` on `scene`. Never throws for a bad program (the summary says
// what is wrong); the program must have passed io's reader rules (io::ValidateProgram).
// Thread-safe: the inputs are only read.
SimulationSummary Simulate(const Cell& cell, const io::Scene& scene, const io::Program& program,
                           const SimOptions& options = {});

}  // namespace bodyspace::hw
