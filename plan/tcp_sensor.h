#pragma once

#include <Eigen/Core>

#include "hw/robot_model.h"

namespace bodyspace::plan {

// What the arm's own sensors say about where its tool is at a configuration: on a real cell the
// controller's reading or the camera tracking the tool; offline, the believed arm
// (plan/arm_belief.h, BeliefTcpSensor). PMP uses it only to close the loop after an internal
// simulation, as the paper's robots did; the internal simulation itself runs on the learnt model
// alone.
class TcpSensor {
 public:
  virtual ~TcpSensor() = default;
  struct Reading {
    Eigen::Vector3d tcp = Eigen::Vector3d::Zero();     // world, m
    Eigen::Vector3d flange = Eigen::Vector3d::Zero();  // world, m
    // The gripper's approach axis (the TCP frame's z, down a held part), world, unit; zero when
    // the sensor cannot tell. A tool mounted tilted turns it off the flange-to-TCP line, and a
    // held part hangs along it, not along that line.
    Eigen::Vector3d tool_axis = Eigen::Vector3d::Zero();

    Eigen::Vector3d Approach() const {
      return tool_axis.squaredNorm() > 0.0 ? tool_axis.normalized()
                                           : Eigen::Vector3d((tcp - flange).normalized());
    }
  };
  virtual Reading Measure(const hw::Joints& q) const = 0;
};

}  // namespace bodyspace::plan
