#include "plan/jaw_clearance.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace bodyspace::plan {

double BestJawYaw(const Eigen::Vector2d& p, const JawObstacles& obstacles, double finger_offset) {
  double best_yaw = 0.0, best = -std::numeric_limits<double>::infinity();
  for (int k = 0; k < 12; ++k) {
    const double yaw = k * M_PI / 12;
    const Eigen::Vector2d d(std::cos(yaw), std::sin(yaw));
    // Distance from the finger centres to the nearest obstacle (the finger radius is the same
    // for every yaw, so it does not change which yaw wins).
    double worst = std::numeric_limits<double>::infinity();
    for (double side : {-1.0, 1.0}) {
      const Eigen::Vector2d f = p + side * finger_offset * d;
      for (const JawObstacles::Disc& disc : obstacles.discs) {
        worst = std::min(worst, (f - disc.centre).norm() - disc.radius);
      }
      for (const JawObstacles::Box& box : obstacles.boxes) {
        const Eigen::Vector2d rel = f - box.centre;
        const double c = std::cos(box.yaw), s = std::sin(box.yaw);
        const Eigen::Vector2d local(c * rel.x() + s * rel.y(), -s * rel.x() + c * rel.y());
        const Eigen::Vector2d out(std::max(0.0, std::abs(local.x()) - 0.5 * box.length),
                                  std::max(0.0, std::abs(local.y()) - 0.5 * box.width));
        worst = std::min(worst, out.norm());
      }
    }
    if (worst > best + 1e-9) best = worst, best_yaw = yaw;
  }
  return best_yaw;
}

}  // namespace bodyspace::plan
