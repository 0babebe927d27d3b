#pragma once

#include <Eigen/Core>

#include "hw/cell.h"

namespace bodyspace::plan {

// What the arm's own sensors say about where its tool is at a configuration: on a real cell the
// controller's reading or the camera tracking the tool; in simulation the true kinematics stand
// in for them. PMP uses it only to close the loop after an internal simulation, as the paper's
// robots did; the internal simulation itself runs on the learnt model alone.
class TcpSensor {
 public:
  virtual ~TcpSensor() = default;
  struct Reading {
    Eigen::Vector3d tcp = Eigen::Vector3d::Zero();     // world, m
    Eigen::Vector3d flange = Eigen::Vector3d::Zero();  // world, m
  };
  virtual Reading Measure(const hw::Joints& q) const = 0;
};

// A perfect measurement of an arm's kinematics: tests and benchmarks hand it an arm as built to
// measure PMP against the truth. The planner never does (plan/arm_belief.h has its sensor).
class SimulatedTcpSensor : public TcpSensor {
 public:
  explicit SimulatedTcpSensor(const hw::Arm& arm) : arm_(arm) {}
  Reading Measure(const hw::Joints& q) const override {
    return {arm_.TcpInWorld(q), arm_.FlangeInWorld(q)};
  }

 private:
  const hw::Arm& arm_;
};

}  // namespace bodyspace::plan
