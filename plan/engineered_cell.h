#pragma once

#include <Eigen/Core>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "hw/cell.h"
#include "hw/trajectory_timing.h"
#include "io/program.h"
#include "io/scene.h"
#include "plan/kdl_kinematics.h"

namespace bodyspace::plan {

// The cell as an integrator configures it for the engineered baseline and the exact
// reference scheduler: inverse kinematics from the true robot descriptions (KDL), static zones,
// one fixed hand-over spot, and the motion cycles every sub-task is made of. Nothing here is
// learnt. Both the engineered planner and the exact scheduler build their sub-tasks from the
// same EngineeredCell, so they share the motion-time model and the interlock rules:
//  - Zones: the tray is split between the arms by the perpendicular bisector of their stations
//    (the home TCPs; with more arms, their Voronoi cells). With z the signed distance from the
//    bisector (m, negative on the arm's own side), an arm grasps and releases only where
//    z <= 0.02 (its own half; the hand-over spot lies on the boundary), and no capsule of its
//    links or gripper may reach within 15 mm of the far edge of the band. The strip
//    |z| <= shared_band_width is the shared band.
//  - Interlock: the band is one mutex zone. A sub-task acquires it before its first motion that
//    brings the surface of any capsule of the arm (links, gripper) into the band, waiting where
//    it stands, and releases it at the end of its last such motion; grants are first come,
//    first served in dispatch order. An arm outside the band is then at least 15 mm from the
//    holder (the simulator's margin is 10 mm); the cell simulator has the last word, and the
//    verifier falls back to holding the mutex for whole cycles.
//  - Relocation: a part whose arm reaches no usable hole of its kind is put down at the fixed
//    hand-over spot (on the zone boundary, reached by both arms) and taken from there by an arm
//    that reaches a hole.
// Which kinematics the baseline's KDL solves on: the description (what an integrator has before
// calibrating), a calibrated description (`bodyspace calibrate`'s URDF per arm), or the arm as
// built (the simulated cell's truth, rigid: KDL has no joint compliance; a reference, not a
// program source for a real cell).
enum class EngineeredKinematics { kNominal, kCalibrated, kExact };
const char* ToString(EngineeredKinematics k);
EngineeredKinematics EngineeredKinematicsFromString(const std::string& name);  // throws Error

// ARM=DIR arguments (a calibration artifact, or a calibrated URDF file) as arm -> URDF path;
// throws Error naming a malformed one.
std::map<std::string, std::string> CalibratedUrdfsFromArguments(
    const std::vector<std::string>& args);

struct EngineeredCellOptions {
  KdlIkOptions ik;
  EngineeredKinematics kinematics = EngineeredKinematics::kNominal;
  // kCalibrated: arm name -> calibrated URDF (a calibration artifact's calibrated.urdf).
  std::map<std::string, std::string> calibrated_urdfs;
  hw::TrajectoryTimingOptions timing;  // speed override 30 % as the neural planner's
  double approach_height = 0.10;       // m above grasp and insertion points (vertical lines)
  // Where the point 0.10 m above is out of reach (the edge of an arm's reach), the approach is
  // lowered in 10 mm steps down to this (m); the simulator judges the transit.
  double min_approach_height = 0.02;
  double line_step = 0.01;          // m between IK solutions along a vertical line
  double release_lift = 0.0005;     // m above the floor (hole or tray) at a release
  double gripper_time = 0.5;        // s per grasp and release
  double shared_band_width = 0.13;  // m from the boundary, see above
  // The hand-over spot's clearance from every object's footprint on the tray (m).
  double handover_clearance = 0.04;
  // A fixed hand-over spot (world xy, m); empty: the free tray point reached by both arms that
  // is nearest to the middle of the band, chosen when the cell is set up for a scene.
  std::optional<Eigen::Vector2d> handover_xy;
  // Every sub-task holds the mutex from its first motion to its last (the verifier's fallback).
  bool mutex_whole_cycle = false;

  bool IsValid(std::string* error) const;
};

// A sub-task's motions as one arm executes them from home back to home.
struct CycleStep {
  io::StepType type = io::StepType::kMove;
  std::vector<hw::Joints> path;  // kMove: waypoints after where the arm stands (rad)
  Eigen::Vector3d tcp = Eigen::Vector3d::Zero();  // grasp / release: the TCP (world, m)
  bool in_band = false;                           // kMove: the TCP passes through the band
  double duration = 0.0;                          // s
};

struct MotionCycle {
  int arm = -1;
  std::vector<CycleStep> steps;
  double duration = 0.0;  // s
  // The mutex window: steps [enter, leave] (-1: the cycle never enters the band), and times
  // relative to the cycle's start (no waits): the start of `enter`, the end of `leave`.
  int enter = -1, leave = -1;
  double enter_time = 0.0, leave_time = 0.0;
  int release_step = -1;  // index of the release step
  double release_end = 0.0;
  Eigen::Vector3d grasp_tcp = Eigen::Vector3d::Zero();
  Eigen::Vector3d release_tcp = Eigen::Vector3d::Zero();
  bool uses_mutex() const { return enter >= 0; }
};

// What a planner wants to do next: bring `part` to `hole` (direct), or to the hand-over spot and
// from there to `hole` with `pickup_arm` (relocation).
struct CellTask {
  int arm = -1;
  int part = -1;        // index into EngineeredCell::parts()
  int hole = -1;        // index into EngineeredCell::holes()
  int pickup_arm = -1;  // >= 0: a relocation through the hand-over spot
};

// Time bookkeeping of the interlock rules, shared by the engineered planner (which then writes
// the program) and the exact scheduler (which only needs the times).
struct CellClock {
  std::vector<double> arm_free;  // s, per arm
  double mutex_free = 0.0;       // s, when the last granted holder leaves the band
  int mutex_arm = -1;            // that holder
  int mutex_cycle = -1;          // its dispatch index (see Dispatched)
};

// One dispatched cycle in time.
struct Dispatched {
  const MotionCycle* cycle = nullptr;
  double start = 0.0;        // s, when the arm is free and starts (before any wait)
  double home_wait = 0.0;    // s waited at home before the first step (part not yet there)
  int home_wait_for = -1;    // dispatch index of the cycle waited for (its release)
  double mutex_wait = 0.0;   // s waited before entering the band
  int mutex_wait_for = -1;   // dispatch index of the holder waited for (its leave)
  double end = 0.0;          // s, back home
  double release_end = 0.0;  // s, end of the release step
  double leave_end = 0.0;    // s, end of the mutex window
};

class EngineeredCell {
 public:
  struct Part {
    std::string id;
    const io::ObjectKind* kind = nullptr;
    Eigen::Vector3d grasp = Eigen::Vector3d::Zero();  // TCP at the grasp (world, m)
    double jaw_yaw = 0.0;                             // rad about world z
    int owner = -1;                                   // zone owner among the reaching arms
    std::vector<int> reaching;                        // arms whose IK reaches the grasp
  };
  struct Hole {
    io::HoleInWorld geometry;
    std::string accepts;
    int stand = -1;                                    // index into stands()
    std::map<std::string, Eigen::Vector3d> insertion;  // per part kind: TCP at the release
    double jaw_yaw = 0.0;                              // across the stand
    bool filled = false;                               // in the scene already
  };
  struct Stand {
    std::string id;
    std::string accepts;
    std::vector<int> holes;
  };

  // Throws Error for invalid options or an unreadable robot description. The cell must outlive
  // this object.
  EngineeredCell(const hw::Cell& cell, const io::Scene& scene,
                 const EngineeredCellOptions& options);
  ~EngineeredCell();

  const hw::Cell& cell() const { return cell_; }
  // The arms as the baseline knows them (EngineeredCellOptions::kinematics).
  const std::vector<hw::Arm>& arms() const { return arms_; }
  const EngineeredCellOptions& options() const { return options_; }
  int num_arms() const { return static_cast<int>(kdl_.size()); }
  const std::vector<Part>& parts() const { return parts_; }
  const std::vector<Hole>& holes() const { return holes_; }
  const std::vector<Stand>& stands() const { return stands_; }
  const std::string& ArmName(int a) const { return cell_.arms()[a].name(); }
  KdlArm& kdl(int a) { return *kdl_[a]; }
  const KdlArm& kdl(int a) const { return *kdl_[a]; }

  // Zones (see above), for a point on or above the tray (world).
  int ZoneOwner(const Eigen::Vector3d& p, const std::vector<int>& reaching) const;
  bool InBand(const Eigen::Vector3d& p) const;
  // z of `p` for arm `a` (m): negative in its half; -infinity in a one-arm cell.
  double ZoneCoordinate(int a, const Eigen::Vector3d& p) const;
  // Where arm `a` is at `q`: 0 every capsule in its exclusive zone, 1 some capsule in the band,
  // 2 a capsule within 15 mm of the band's far edge (not allowed).
  int ZoneState(int a, const hw::Joints& q) const;
  // Why arm `a` cannot grasp part `part` (empty when it can).
  std::string ReachWhy(int a, int part);
  // Whether arm `a` may grasp or release at `p`: `p` lies in its half (or on the boundary).
  bool Usable(int a, const Eigen::Vector3d& p) const;
  bool UsableHole(int a, int hole, const io::ObjectKind& part_kind);
  bool UsablePart(int a, int part) const;

  // The fixed hand-over spot: the grasp TCP of a part of `kind` standing there; nullopt when the
  // cell has none (no free tray point both arms reach).
  std::optional<Eigen::Vector3d> HandoverGrasp(const io::ObjectKind& kind) const;
  bool HandoverReached(int a) const;
  const std::string& handover_message() const { return handover_message_; }

  // The motions of one cycle (cached): home -> above the grasp, down, grasp, up, above the
  // target, down, release, up, home. nullptr with `why` when an IK solve fails.
  const MotionCycle* Cycle(const CellTask& task, bool pickup_leg, std::string* why);
  // The cycles of a task: one (direct) or two (drop, pickup).
  bool TaskCycles(const CellTask& task, std::vector<const MotionCycle*>* cycles, std::string* why);

  // Places `cycle` in time under the interlock rules: it starts when its arm is free (and, for a
  // pickup, waits at home until `part_ready` of cycle `part_ready_from`), waits for the mutex
  // before entering the band. Updates `clock`.
  static Dispatched Dispatch(const MotionCycle& cycle, int index, double part_ready,
                             int part_ready_from, CellClock* clock);

 private:
  struct LinePath {
    bool ok = false;
    std::string why;
    hw::Joints above = hw::Joints::Zero();
    std::vector<hw::Joints> down;  // from above (excluded) to the point (included)
  };
  const LinePath& Line(int a, const Eigen::Vector3d& point, double jaw_yaw);
  double J6ForJawYaw(int a, const hw::Joints& q, double yaw) const;
  double TimeMove(int a, const hw::Joints& from, const std::vector<hw::Joints>& path,
                  hw::Joints* to) const;
  void ChooseHandover(const io::Scene& scene);
  double BestJawYaw(const Eigen::Vector3d& p, const io::Scene& scene,
                    const std::string& skip) const;

  const hw::Cell& cell_;
  std::vector<hw::Arm> arms_;  // before kdl_: the KdlArms refer to them
  EngineeredCellOptions options_;
  std::vector<std::unique_ptr<KdlArm>> kdl_;
  std::vector<Part> parts_;
  std::vector<Hole> holes_;
  std::vector<Stand> stands_;
  std::optional<Eigen::Vector2d> handover_;
  std::vector<char> handover_reached_;
  std::string handover_message_;
  std::map<std::string, LinePath> lines_;
  std::map<std::string, std::unique_ptr<MotionCycle>> cycles_;
  std::map<std::string, std::string> cycle_failures_;
};

}  // namespace bodyspace::plan
