#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "io/program.h"

namespace bodyspace::io {

// ROS trajectory_msgs/JointTrajectory messages from a bodyspace.program/1, as YAML (the form
// `rostopic pub -f` and `ros2 topic pub` read). SI units as in the program: rad, rad/s, s.
struct RosJointTrajectory {
  std::string frame_id = "world";
  double stamp = 0.0;  // s from the program's start: when the trajectory begins
  std::vector<std::string> joint_names;
  struct Point {
    std::vector<double> positions;
    std::vector<double> velocities;
    double time_from_start = 0.0;  // s, relative to stamp
  };
  std::vector<Point> points;
};

// One message per move step of `arm`; velocities are the program's finite differences (the
// mean of the neighbouring segments, 0 at both ends: every move starts and ends at rest).
std::vector<RosJointTrajectory> RosMoves(const Program& program, const std::string& arm);
// All arms on one common time base from the program's start: joint names "<arm>/<joint>",
// every arm's samples merged (each arm linearly interpolated in between, holding still while it
// grasps, releases or waits).
RosJointTrajectory RosCombined(const Program& program);

std::string RosTrajectoryToYaml(const RosJointTrajectory& trajectory, const std::string& comment);
// Reads what RosTrajectoryToYaml writes (a strict subset of YAML); throws Error naming `source`
// and the line on anything else.
RosJointTrajectory RosTrajectoryFromYaml(const std::string& text, const std::string& source);

// Writes <dir>/<arm>/step_<k>.yaml for every move and <dir>/combined.yaml (atomically).
// Returns the files written.
std::vector<std::filesystem::path> WriteRosTrajectories(const std::filesystem::path& dir,
                                                        const Program& program);

}  // namespace bodyspace::io
