#pragma once

#include <Eigen/Core>
#include <cmath>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "io/controller_io.h"
#include "io/program.h"

namespace bodyspace::io {

// Stäubli VAL3 applications (controller software s7) from a bodyspace.program/1: one
// application per arm, a folder <App>/ with <App>.pjx (the project), start.pgx, stop.pgx,
// setStep.pgx, readPeer.pgx, waitPeer.pgx, fail.pgx (programs, code in CDATA) and <App>.dtx
// (data: jointRx in degrees, pointRx in mm and degrees, the motion descriptors, the tool, the
// digital I/O). VAL3 is the one place that is not SI:
// joints in degrees, lengths in millimetres (facts.md, "Robot programs").
//
// Synchronisation: two controllers share nothing, so every arm publishes a monotonic
// counter, "steps ended", on `counter_bits` digital outputs, after waitEndMove() (an output
// write is not synchronised with queued motion). The counter is Gray coded: one output changes
// per step, so a peer reading the wires one by one sees the old or the new count, never a torn
// mix (binary 7 -> 8 changes four wires); the reader also decodes until two passes agree.
// stop.pgx clears the counter from the highest wire down, so that the count only falls on the
// way, and the reader takes the wires from the lowest up, so that a read overlapping a reset
// sees one of the reset's own intermediate counts. start.pgx clears the counter, reads it back
// and checks that every peer's count is one its plan can have. A program wait "until step k of arm
// B has ended", and an interlock of a step on B's step k (io::ProgramStep::after), become `call
// waitPeer(<B>, k + 1)`, which polls B's counter wired to this controller's inputs. Monotonic
// counters cannot miss an edge, and the planner's waits and interlocks form no cycle, so the
// handshake cannot deadlock.
//
// Motion: joint transits are the plan's samples as movej with joint blending (mBlend), the last
// without (mStop); a straight TCP line (an approach, descent or insertion, found by
// hw::Val3ArmFor on the arm's description) is one movel to a pointRx (mLine) an integrator can
// touch up at the pendant. Grasp and release are close() / open() of the tool (its valve is the
// gripper output), each followed by the part-present check; the program stops with a message
// when it fails. Start-up checks before the first move: emergency stop, arm power, the arm at
// its home (within home_tolerance), the gripper empty, the handshake as above.

// A pose in VAL3's convention: position (m) and Stäubli angles rx, ry, rz (rad) with
// R = Rx(rx) Ry(ry) Rz(rz). The writer converts to mm and degrees.
struct Val3Pose {
  Eigen::Vector3d xyz = Eigen::Vector3d::Zero();
  Eigen::Vector3d rxyz = Eigen::Vector3d::Zero();
};

// What the writer needs to know about one arm besides its program.
struct Val3Arm {
  Val3Pose tool;                   // flange -> TCP, from the arm's description (hw::Val3ArmFor)
  std::optional<ControllerIo> io;  // absent: DefaultControllerIo over the program's arms
  // Move steps (by index) that are straight TCP lines: their end pose in the robot's base frame
  // (VAL3 world), written as pointRx and reached by movel.
  std::map<int, Val3Pose> linear_moves;
};

struct Val3Options {
  int counter_bits = 16;  // outputs per counter: up to 65535 steps
  // Per program arm; every arm written needs an entry (the tool is the description's, never a
  // guess).
  std::map<std::string, Val3Arm> arms;
  // mdesc vel / accel / decel in % of the nominal joint speeds and accelerations: the plan's
  // speed override, so that the controller keeps to the limits the plan was timed with (run
  // at a monitor speed of 100 %).
  double speed_percent = 30.0;
  double home_tolerance = M_PI / 180.0;  // rad per joint: the start-up position check
  bool IsValid(std::string* error) const;
};

// The Stäubli angles of a rotation (see Val3Pose).
Eigen::Vector3d Val3Angles(const Eigen::Matrix3d& rotation);

// A valid VAL3 identifier: [A-Za-z][A-Za-z0-9_]*, at most `max_length` characters; application
// names are stricter ([A-Za-z][A-Za-z0-9]*).
bool IsValidVal3Name(const std::string& name, int max_length = 15);
bool IsValidVal3ApplicationName(const std::string& name);
// "rx130b" -> "bsRx130b": letters and digits only, starting with a letter.
std::string Val3ApplicationName(const std::string& arm);

// The files of one arm's application: file name -> content.
std::map<std::string, std::string> Val3Application(const Program& program, const std::string& arm,
                                                   const Val3Options& options = {});
// Writes every arm's application into `dir`/<App>/ (each file atomically). Returns the folders.
// One application per program arm in `only` (every program arm when empty).
std::vector<std::filesystem::path> WriteVal3Applications(const std::filesystem::path& dir,
                                                         const Program& program,
                                                         const Val3Options& options = {},
                                                         const std::vector<std::string>& only = {});

}  // namespace bodyspace::io
