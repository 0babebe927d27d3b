#pragma once

#include <Eigen/Core>
#include <cmath>
#include <istream>
#include <nlohmann/json.hpp>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "io/scene.h"

namespace bodyspace::io {

// A robot program for every arm of a cell, one JSON file:
//
//   {"format": "bodyspace.program/1", "cell": "<cell name>", "scene_sha256": "<hex>",
//    "arms": [{"name": "rx130b", "joint_names": ["j1", ..., "j6"], "home": [6 rad],
//      "steps": [
//        {"index": 0, "type": "move", "t_start": 0.0, "t_end": 1.84,
//         "trajectory": {"t": [...], "q": [[6 rad], ...]}},
//        {"index": 1, "type": "grasp", "t_start": 1.84, "t_end": 2.34, "object": "fuse3",
//         "tcp": [x, y, z]},
//        {"index": 2, "type": "release", ..., "object": "fuse3", "hole": "stand1/h2", "tcp":
//        [...]},
//        {"index": 3, "type": "wait", ..., "for": {"arm": "tx90l", "step": 7}},
//        {"index": 4, "type": "move", ..., "after": [{"arm": "tx90l", "step": 9}], ...}]}]}
//
// "after" (optional on any step) is an interlock: the step starts only once the named step of
// the other arm has ended. A wait says where the arm idles; an interlock says what a step
// must not overlap, whatever the arms' speeds (hw/interlock.h adds one for every pair of steps
// of different arms whose swept volumes come too close, so that no arm-arm clearance rests on
// timing alone).
//
// SI units: seconds from the program's start, radians, metres in the world frame. Between two
// trajectory samples the arm moves linearly in joint space (the simulator's and the
// controllers' interpolation), which is why samples must be close (kMaxJointStep).
inline constexpr const char* kProgramFormat = "bodyspace.program/1";
inline constexpr int kProgramJointCount = 6;
using ProgramJoints = Eigen::Matrix<double, 6, 1>;

// No joint may move more than this between two trajectory samples (rad): the collision
// checker's resolution (capsule models are checked at <= 1 deg joint steps, see facts.md).
inline constexpr double kMaxJointStep = M_PI / 180.0;
// Steps are contiguous when one starts where the previous ended within this (s); trajectory
// ends must meet their step's times within it too.
inline constexpr double kProgramTimeTolerance = 1e-6;
// A move must start where the arm stands (home, or the previous move's last sample) within
// this (rad): the arm is still during grasp, release and wait.
inline constexpr double kProgramJointTolerance = 1e-6;

enum class StepType { kMove, kGrasp, kRelease, kWait };
const char* StepTypeName(StepType type);  // "move", "grasp", "release", "wait"

// Joint samples of a move: q[k] at absolute program time t[k] (s, strictly increasing).
struct JointTrajectory {
  std::vector<double> t;
  std::vector<ProgramJoints> q;
};

struct ProgramStep {
  int index = 0;  // position in the arm's step list
  StepType type = StepType::kMove;
  double t_start = 0.0;  // s from the program's start
  double t_end = 0.0;    // s
  // kMove: the motion; the first sample is at t_start, the last at t_end.
  JointTrajectory trajectory;
  // kGrasp, kRelease: the part's id in the scene.
  std::string object;
  // kRelease: the hole the part goes into ("stand1/h2"); empty (JSON null) when the part is
  // put down on the tray (relocation).
  std::optional<std::string> hole;
  // kGrasp, kRelease: where the planner puts the TCP (world, m); for a put-down on the tray it
  // is where the part is put. The simulator judges with the true kinematics, this is the
  // planner's claim (compared in the report).
  Eigen::Vector3d tcp = Eigen::Vector3d::Zero();
  // kWait: the wait ends when step `wait_step` of arm `wait_arm` has ended.
  std::string wait_arm;
  int wait_step = 0;
  // Interlocks (any type): the step starts when every named step of another arm has ended.
  struct Guard {
    std::string arm;
    int step = 0;
    bool operator==(const Guard&) const = default;
  };
  std::vector<Guard> after;

  double Duration() const { return t_end - t_start; }
};

struct ArmProgram {
  std::string name;                            // an arm of the cell
  std::vector<std::string> joint_names;        // the arm's six joints, in order
  ProgramJoints home = ProgramJoints::Zero();  // where the arm stands at time 0 (rad)
  std::vector<ProgramStep> steps;

  // Last step's end (s), 0 for an arm without steps.
  double EndTime() const { return steps.empty() ? 0.0 : steps.back().t_end; }
  // The configuration the arm holds after step `index` (home for index < 0).
  ProgramJoints ConfigurationAfter(int index) const;
};

struct Program {
  std::string cell;          // the cell's name (CellDescription::name)
  std::string scene_sha256;  // SceneDigest of the scene the program was planned for
  std::vector<ArmProgram> arms;

  const ArmProgram* Find(const std::string& arm) const;  // nullptr if absent
  int ArmIndex(const std::string& arm) const;            // -1 if absent
  double Makespan() const;                               // latest step end (s)
};

// The digest a program names its scene by: lower-case hex SHA-256 of the scene's canonical
// JSON, SceneToJson(scene).dump() (compact, keys sorted). Numbers print in the shortest form
// that reads back to the same double, so a scene read from its file has the digest of the scene
// it was written from, however the file was formatted.
std::string SceneDigest(const Scene& scene);

// Validated conversion. The reader checks the format tag, the cell name, the digest (64 hex
// digits), arms (non-empty, unique names), joint names (six, unique), finite numbers, and per
// arm: step indices 0, 1, ... in order, known types with exactly their fields, times
// 0 <= t_start <= t_end, steps contiguous (each starts where the previous ended; a step with
// interlocks may start later, the arm standing still until then), moves with
// t_end > t_start and at least two samples from t_start to t_end in strictly increasing time,
// no joint moving more than kMaxJointStep between two samples, every move starting where the
// arm stands (home or the previous move's end: the arm is still during grasp, release and
// wait), grasp/release naming an object and a TCP, a release's hole either null (tray) or a
// hole name "<stand>/h<k>", waits and interlocks ("after") naming another arm of the program
// and one of its steps (at most one interlock per other arm).
// Errors name `source` and the field, e.g.
// "program.json: arms[1].steps[4].trajectory.q[17]: joint j2 moves 1.4 deg since the
// previous sample (at most 1 deg)".
// Whether the program fits a cell and a scene, and whether it is safe and correct, is the
// simulator's question (hw/sim.h), not the reader's.
Program ProgramFromJson(const nlohmann::json& j, const std::string& source);
nlohmann::json ProgramToJson(const Program& program);
// Applies the reader's rules to a program built in memory; throws Error naming `source`.
void ValidateProgram(const Program& program, const std::string& source);

Program ReadProgram(const std::string& path);
Program ReadProgram(std::istream& in, const std::string& source);
// Writers validate first (a broken program is never written), then write atomically. The text
// puts one trajectory sample per line.
void WriteProgram(const std::string& path, const Program& program);
void WriteProgram(std::ostream& out, const Program& program);

}  // namespace bodyspace::io
