#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

namespace bodyspace::hw {

// A capsule that contains a point set: the segment a-b and the radius (m), with what it cost in
// volume. Robot links are long and round, so one capsule per collision mesh keeps every body
// query a segment distance while over-approximating a link by a factor the report states.
struct CapsuleFit {
  Eigen::Vector3d a = Eigen::Vector3d::Zero();
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  double radius = 0.0;
  double volume = 0.0;  // m^3 of the capsule

  double length() const { return (b - a).norm(); }
};

// The capsule of least volume found that contains every point: candidate axes are the point
// set's principal axes and the frame's own axes, each refined by a shrinking local search over
// directions. For a given axis the fit is exact: the radius is the largest distance from the
// axis line, and each end of the segment is pulled in as far as the end cap still holds every
// point. Throws Error (naming `what`) on an empty or non-finite point set.
CapsuleFit FitCapsule(const std::vector<Eigen::Vector3d>& points, const std::string& what);

// The exact fit about one axis through the points (unit `axis`).
CapsuleFit FitCapsuleAlong(const std::vector<Eigen::Vector3d>& points, const Eigen::Vector3d& axis);

}  // namespace bodyspace::hw
