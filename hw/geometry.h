#pragma once

#include <Eigen/Core>

#include "hw/robot_model.h"

namespace bodyspace::hw {

// Closest distance between segments p1-q1 and p2-q2 (Ericson, Real-Time Collision Detection
// 5.1.9).
double SegmentSegmentDistance(const Eigen::Vector3d& p1, const Eigen::Vector3d& q1,
                              const Eigen::Vector3d& p2, const Eigen::Vector3d& q2);
// Surface distance of two capsules; negative when they overlap.
double CapsuleDistance(const Capsule& a, const Capsule& b);

// An axis-aligned box in the world.
struct Box {
  Eigen::Vector3d min = Eigen::Vector3d::Zero();
  Eigen::Vector3d max = Eigen::Vector3d::Zero();
};
// Distance from a segment to a box (0 when they intersect), exact for the segment's closest
// point by a convex 1-D minimisation.
double SegmentBoxDistance(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Box& box);
// Surface distance from a capsule to a box; negative (by up to the radius) when they overlap.
double CapsuleBoxDistance(const Capsule& c, const Box& box);

}  // namespace bodyspace::hw
