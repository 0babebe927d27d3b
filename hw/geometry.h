#pragma once

#include <Eigen/Core>

#include "hw/robot_model.h"

namespace bodyspace::hw {

// Closest distance between segments p1-q1 and p2-q2 (Ericson, Real-Time Collision Detection
// 5.1.9); either segment may be degenerate (a point).
double SegmentSegmentDistance(const Eigen::Vector3d& p1, const Eigen::Vector3d& q1,
                              const Eigen::Vector3d& p2, const Eigen::Vector3d& q2);
// The same, with the closest points (c1 on p1-q1, c2 on p2-q2).
double SegmentSegmentClosestPoints(const Eigen::Vector3d& p1, const Eigen::Vector3d& q1,
                                   const Eigen::Vector3d& p2, const Eigen::Vector3d& q2,
                                   Eigen::Vector3d* c1, Eigen::Vector3d* c2);
// Surface distance of two capsules; negative when they overlap (by up to the sum of radii).
double CapsuleDistance(const Capsule& a, const Capsule& b);

// An axis-aligned box in the world; min <= max on every axis.
struct Box {
  Eigen::Vector3d min = Eigen::Vector3d::Zero();
  Eigen::Vector3d max = Eigen::Vector3d::Zero();
};
// Distance from a point to a box (0 inside).
double PointBoxDistance(const Eigen::Vector3d& p, const Box& box);
// Distance from a segment to a box (0 when they intersect). Exact: the squared distance along
// the segment is convex and piecewise quadratic between the face-plane crossings, and each
// piece is minimised in closed form.
double SegmentBoxDistance(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Box& box);
// Surface distance from a capsule to a box; negative (by up to the radius) when they overlap.
double CapsuleBoxDistance(const Capsule& c, const Box& box);

}  // namespace bodyspace::hw
