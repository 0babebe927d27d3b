#pragma once

#include <cmath>

#include "hw/cell.h"

namespace bodyspace::plan {

// Which way the gripper's jaws open at a configuration: the yaw (about world z, rad) of the
// jaw travel. The learnt body model predicts points on the tool axis only (TCP, flange), so it
// cannot know the turn of the last joint; on a real cell the controller reports its tool frame
// (VAL3 here()) or the camera sees the fingers. In simulation hw's kinematics stand in for them,
// as for the TCP sensor (plan/tcp_sensor.h). The planner uses it only to turn j6 so that the
// fingers clear the neighbours of a part or hole, never to reason about reach.
class JawSensor {
 public:
  virtual ~JawSensor() = default;
  virtual double JawYaw(const hw::Joints& q) const = 0;
};

class SimulatedJawSensor : public JawSensor {
 public:
  explicit SimulatedJawSensor(const hw::Arm& arm) : arm_(arm) {}
  double JawYaw(const hw::Joints& q) const override {
    const Eigen::Vector3d x = (arm_.world_from_base * arm_.model.BaseFromTcp(q)).linear().col(0);
    return std::atan2(x.y(), x.x());
  }

 private:
  const hw::Arm& arm_;
};

}  // namespace bodyspace::plan
