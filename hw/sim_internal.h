#pragma once

// The cell simulator's phases, in the order hw/sim.cc's Simulate runs them: the joint motion
// of every arm on its own (sim_limits.cc), the time grid all arms are evaluated on and the walk
// over it in the tracked world (sim_walk.cc). Only the simulator's files include this.

#include <Eigen/Core>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "hw/cell.h"
#include "hw/geometry.h"
#include "hw/sim.h"
#include "hw/sim_schedule.h"
#include "hw/world.h"
#include "io/program.h"
#include "io/sim_report.h"

namespace bodyspace::hw::sim_internal {

// Numbers in the report's messages.
std::string Fixed(double v, int decimals);
inline std::string Mm(double metres) { return Fixed(metres * 1000.0, 1) + " mm"; }
inline std::string Secs(double s) { return Fixed(s, 3) + " s"; }
inline std::string At(double t) { return "t = " + Secs(t); }
// "4.2 mm apart" / "overlapping by 3.0 mm"
inline std::string Apart(double d) {
  return d >= 0 ? Mm(d) + " apart" : "overlapping by " + Mm(-d);
}

// One arm's motion over the whole program, with the cell arm and the program arm it is.
struct Track : JointTrack {
  const Arm* arm = nullptr;
  int program_arm = -1;  // index into program.arms, -1 when the cell arm has no program
};

// A world event: a grasp or a release at the start of its step.
struct Event {
  double time = 0.0;
  int track = 0;
  int step = 0;
};

// Joint limits, speeds and accelerations of every arm, each from its own samples (nothing here
// depends on the other arms). Appends violations and warnings to `report`.
void CheckJointMotion(const std::vector<Track>& tracks, const io::Program& program,
                      const ExecutedSchedule& schedule, const std::vector<double>& time_scale,
                      const SimOptions& options, io::SimReport* report);

// Every arm's samples and every step boundary, refined where an arm moves more than
// `max_joint_step` between grid points.
std::vector<double> TimeGrid(const std::vector<Track>& tracks, const ExecutedSchedule& schedule,
                             double max_joint_step);

// Geometric violations are episodes: the same kind and pair too close over consecutive samples.
class EpisodeRecorder {
 public:
  explicit EpisodeRecorder(std::vector<io::SimViolation>* out) : out_(out) {}

  // A violation candidate at time t, keyed by what is involved (not by which capsules: the
  // closest pair may change during one contact).
  void Offend(const std::string& key, double t, double distance, io::SimViolation proto);
  // After every evaluated sample: episodes not seen at it have ended.
  void EndSample();
  // Nothing moved up to t: every open episode lasts until then.
  void Extend(double t);

 private:
  std::vector<io::SimViolation>* out_;
  std::map<std::string, std::size_t> open_;
  std::set<std::string> seen_;
};

// A capsule of an arm placed in the world, with what it belongs to.
struct PlacedCapsule {
  Capsule capsule;
  Eigen::Vector3d centre;  // bounding sphere
  double bound = 0.0;      // its radius
  const std::string* name = nullptr;
  bool part = false;  // the held part, not a link
};

// The walk over the time grid: at each grid time the world's events (grasps, releases), every
// arm's true links and held part placed, and their clearances to each other, the table and the
// static objects. Fills the summary's report (violations, clearances, samples), traces and
// distance queries; what the report's records need afterwards stays readable here.
class GridWalk {
 public:
  GridWalk(const Cell& cell, const io::Program& program, const ExecutedSchedule& schedule,
           const std::vector<Track>& tracks, const SimOptions& options, World* world,
           SimulationSummary* summary);

  void Run(const std::vector<double>& grid, const std::vector<Event>& events);

  double path_length(int arm) const { return path_length_[arm]; }
  bool StepFailed(int program_arm, int step) const {
    return failed_steps_.count({program_arm, step}) != 0;
  }
  // Per world object: "fuse3 -> stand1/h2" for every part inserted into one of its holes.
  const std::vector<std::string>& inserted_into(int object) const {
    return stand_inserted_[object];
  }
  int parts_inserted() const;

 private:
  // A grasp or a release, with the gripper's time and the stated TCP checked.
  void Apply(const Event& event);
  // The arm's true links and held part at q.
  void Place(int a, const Joints& q, double t);
  void CheckArmPairs(double t);
  void CheckTableAndObjects(double t);
  void NoteObjectClearance(double d, int a, const std::string& link, const std::string& what,
                           double t);
  // The step of arm a running at time t (monotone in t).
  std::optional<int> StepAt(int a, double t);
  const std::string& ArmName(int a) const { return cell_.arms()[a].name(); }

  const Cell& cell_;
  const io::Program& program_;
  const ExecutedSchedule& schedule_;
  const SimOptions& options_;
  World& world_;
  SimulationSummary& summary_;
  io::SimReport& report_;
  const int num_arms_;
  const Box table_;
  std::vector<Track> tracks_;  // own cursors
  EpisodeRecorder episodes_;

  std::vector<std::vector<PlacedCapsule>> placed_;
  std::vector<std::string> part_names_;
  std::vector<Joints> last_q_;
  std::vector<bool> evaluated_once_;
  std::vector<std::size_t> step_cursor_;
  std::vector<double> path_length_;
  std::vector<Eigen::Vector3d> last_tcp_;
  std::vector<bool> have_tcp_;
  std::vector<std::vector<std::string>> stand_inserted_;
  std::set<std::pair<int, int>> failed_steps_;  // (program arm, step)
  int queries_ = 0;
  RobotModel::Frames frames_;
};

}  // namespace bodyspace::hw::sim_internal
