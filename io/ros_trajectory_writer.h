#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "io/program.h"

namespace bodyspace::io {

// ROS trajectory_msgs/JointTrajectory messages from a bodyspace.program/1, as YAML (the form
// `rostopic pub -f` and `ros2 topic pub` read), written and read with yaml-cpp.
// SI units as in the program: rad, rad/s, s.
//
// Header stamp 0: a joint trajectory controller starts a trajectory stamped 0 at once (a stamp
// in the past, such as a program time, makes it drop the points already due). time_from_start
// counts from the message's own start: a step's start for a step, the program's for the
// combined message. ROS 1 writes times {secs, nsecs} and a header seq; ROS 2 {sec, nanosec}.
// Publishing one (ROS 2, a joint_trajectory_controller on /<controller>/joint_trajectory):
//   ros2 topic pub --once /rx130b_controller/joint_trajectory
//       trajectory_msgs/msg/JointTrajectory "$(grep -v '^#' rx130b/step_3.yaml)"
// (one command line) and ROS 1: rostopic pub -1 -f rx130b/step_3.ros1.yaml
// /rx130b_controller/command trajectory_msgs/JointTrajectory.
enum class RosVersion { kRos1, kRos2 };
const char* RosVersionName(RosVersion version);  // "ros1", "ros2"

struct RosJointTrajectory {
  std::string frame_id = "world";
  std::vector<std::string> joint_names;
  struct Point {
    std::vector<double> positions;
    std::vector<double> velocities;
    double time_from_start = 0.0;  // s from the message's start
  };
  std::vector<Point> points;
  // s from the program's start at which the message begins (a step's t_start, 0 for the
  // combined one): in the file's comment only, never in the header.
  double program_time = 0.0;
};

// The combined cell's joint names: "<arm>_<joint>", the prefix the cell URDF gives every link
// and joint of an arm (hw/cell_urdf.h), e.g. "rx130b_j1".
std::string CombinedJointName(const std::string& arm, const std::string& joint);

// One message per move step of `arm`, with the program's joint names (the arm's URDF's);
// velocities are the program's finite differences (the mean of the neighbouring segments, 0 at
// both ends: every move starts and ends at rest).
std::vector<RosJointTrajectory> RosMoves(const Program& program, const std::string& arm);
// All arms on one time base from the program's start, joint names CombinedJointName, every
// arm's samples merged (each arm linearly interpolated in between, holding still while it
// grasps, releases or waits).
RosJointTrajectory RosCombined(const Program& program);

std::string RosTrajectoryToYaml(const RosJointTrajectory& trajectory, RosVersion version,
                                const std::string& comment);
// Reads either version (told apart by its time fields); checks the layout, finite numbers,
// sizes (positions and velocities per point as many as joint_names) and increasing
// time_from_start. Throws Error naming `source` and the field.
RosJointTrajectory RosTrajectoryFromYaml(const std::string& text, const std::string& source,
                                         RosVersion* version = nullptr);

// An arm's step events (what a ROS side needs to drive the gripper and follow the handshake):
// {events: [{step, type, t_start, t_end, object?, hole?, wait_for?, after?}]}, s from the
// program's start.
std::string RosEventsToYaml(const Program& program, const std::string& arm);

// Writes, atomically, per arm <dir>/<arm>/step_<k>.yaml (ROS 2) and step_<k>.ros1.yaml for
// every move and <dir>/<arm>/events.yaml; <dir>/combined.yaml and combined.ros1.yaml.
// Returns the files written.
std::vector<std::filesystem::path> WriteRosTrajectories(const std::filesystem::path& dir,
                                                        const Program& program);

}  // namespace bodyspace::io
