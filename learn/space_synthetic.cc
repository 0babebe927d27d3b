#include "learn/space_synthetic.h"

#include <cassert>
#include <random>
#include <sstream>

namespace bodyspace::learn {

bool SyntheticBabbleOptions::IsValid(std::string* error) const {
  std::ostringstream s;
  if (box.isEmpty() || !(box.sizes().array() > 0.0).all()) {
    s << "box: must have a positive extent along every axis";
  } else if (num_points < 1) {
    s << "num_points = " << num_points << ": must be >= 1";
  } else if (!(min_step > 0.0)) {
    s << "min_step = " << min_step << ": must be > 0 m";
  } else if (!(max_step >= min_step)) {
    s << "max_step = " << max_step << ": must be >= min_step (" << min_step << " m)";
  } else {
    return true;
  }
  if (error != nullptr) *error = s.str();
  return false;
}

Eigen::AlignedBox3d OriginalTxMapBox() {
  return {Eigen::Vector3d(-0.17, 0.03, 0.014), Eigen::Vector3d(0.40, 0.49, 0.141)};
}

Eigen::AlignedBox3d OriginalRxMapBox() {
  return {Eigen::Vector3d(-0.16, -0.26, 0.016), Eigen::Vector3d(0.40, 0.24, 0.133)};
}

Points3 SyntheticBabble(const SyntheticBabbleOptions& options) {
  assert(options.IsValid(nullptr));
  std::mt19937_64 rng(options.seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const Eigen::Vector3d lo = options.box.min(), size = options.box.sizes();
  auto random_point = [&] {
    return Eigen::Vector3d(lo.x() + unit(rng) * size.x(), lo.y() + unit(rng) * size.y(),
                           lo.z() + unit(rng) * size.z());
  };
  Points3 points(options.num_points, 3);
  Eigen::Vector3d p = random_point();
  Eigen::Vector3d goal = random_point();
  for (int i = 0; i < options.num_points; ++i) {
    points.row(i) = p.transpose();
    const double step = options.min_step + unit(rng) * (options.max_step - options.min_step);
    double remaining = step;
    // A step that overshoots the goal carries on towards the next one: the arm does not stop.
    while (remaining > 0.0) {
      const Eigen::Vector3d to_goal = goal - p;
      const double d = to_goal.norm();
      if (d > remaining) {
        p += remaining * to_goal / d;
        remaining = 0.0;
      } else {
        p = goal;
        remaining -= d;
        goal = random_point();
      }
    }
  }
  return points;
}

}  // namespace bodyspace::learn
