#pragma once

#include <Eigen/Core>
#include <vector>

namespace bodyspace::plan {

// What the fingers must clear around a grasp or release point, seen from above: discs (fuses
// standing on the tray or in holes) and boxes turned by their yaw about world z (stands).
struct JawObstacles {
  struct Disc {
    Eigen::Vector2d centre = Eigen::Vector2d::Zero();  // world xy, m
    double radius = 0.0;                               // m
  };
  struct Box {
    Eigen::Vector2d centre = Eigen::Vector2d::Zero();  // world xy, m
    double yaw = 0.0;                                  // rad
    double length = 0.0, width = 0.0;                  // m, along the box's x and y
  };
  std::vector<Disc> discs;
  std::vector<Box> boxes;
};

// The jaw direction (yaw about world z, rad, in [0, pi): the jaws are symmetric) at `p`, in
// 15 deg steps, that keeps the fingers farthest from every obstacle; the neural and the
// engineered planner turn j6 to it. The fingers, seen from above, are centred `finger_offset`
// (m, io::GripperDescription) from `p` on either side along the jaw direction. 0 when there
// are no obstacles.
double BestJawYaw(const Eigen::Vector2d& p, const JawObstacles& obstacles, double finger_offset);

}  // namespace bodyspace::plan
