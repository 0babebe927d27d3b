#pragma once

#include <cmath>
#include <limits>

#include "hw/cell.h"

namespace bodyspace::plan {

// Which way the gripper's jaws open at a configuration: the yaw (about world z, rad) of the
// jaw travel. The learnt body model predicts points on the tool axis only (TCP, flange), so it
// cannot know the turn of the last joint; on a real cell the controller reports its tool frame
// (VAL3 here()) or the camera sees the fingers. Offline the planner reads it from the believed
// kinematics (plan/arm_belief.h, KinematicJawSensor). The planner uses it only to turn j6 so that
// the fingers clear the neighbours of a part or hole, never to reason about reach.
class JawSensor {
 public:
  virtual ~JawSensor() = default;
  virtual double JawYaw(const hw::Joints& q) const = 0;
};

// j6 at `q` for the jaws to open along `yaw` (mod pi: the jaws are symmetric), the smallest turn
// within the arm's working range; `jaw_yaw(q)` reads the jaw direction at a configuration (a
// JawSensor, or the planner's own kinematics). Which way j6 turns the jaws is measured, not
// assumed (it depends on the mounting).
template <class JawYawOf>
double J6ForJawYaw(const hw::Arm& arm, const hw::Joints& q, double yaw, const JawYawOf& jaw_yaw) {
  const double now = jaw_yaw(q);
  hw::Joints probe = q;
  probe[5] += 0.1;
  const double sign = std::remainder(jaw_yaw(probe) - now, 2 * M_PI) > 0 ? 1.0 : -1.0;
  const double turn = std::remainder(sign * (yaw - now), M_PI);
  double best = q[5], best_turn = std::numeric_limits<double>::infinity();
  for (int k = -4; k <= 4; ++k) {
    const double j6 = q[5] + turn + k * M_PI;
    if (j6 < arm.work_lower()[5] || j6 > arm.work_upper()[5]) continue;
    if (std::abs(j6 - q[5]) < best_turn) best_turn = std::abs(j6 - q[5]), best = j6;
  }
  return best;
}

}  // namespace bodyspace::plan
