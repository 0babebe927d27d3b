#pragma once

#include "hw/cell.h"
#include "plan/tcp_sensor.h"

namespace bodyspace::plan::testing {

// A perfect measurement of an arm's tool: tests and benchmarks hand it an arm as built to measure
// PMP against the truth. The planner never has one (plan/arm_belief.h has its sensor).
class MeasuredTcpSensor : public TcpSensor {
 public:
  explicit MeasuredTcpSensor(const hw::Arm& arm) : arm_(arm) {}
  Reading Measure(const hw::Joints& q) const override {
    const hw::RobotModel::EndPoints e = arm_.EndPointsInWorld(q);
    return {e.tcp, e.flange, e.tool_axis};
  }

 private:
  const hw::Arm& arm_;
};

}  // namespace bodyspace::plan::testing
