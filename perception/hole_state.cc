#include "perception/hole_state.h"

#include <algorithm>
#include <cmath>

#include "io/scene.h"

namespace bodyspace::perception {

bool HoleStateOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& m) {
    if (error != nullptr) *error = m;
    return false;
  };
  if (!(probe_inset >= 0.0))
    return fail("probe_inset = " + std::to_string(probe_inset) + ": must be >= 0 m");
  if (min_points < 1) return fail("min_points = " + std::to_string(min_points) + ": must be >= 1");
  if (!(min_protrusion > 0.0)) {
    return fail("min_protrusion = " + std::to_string(min_protrusion) + ": must be positive");
  }
  return true;
}

std::vector<HoleObservation> ObserveHoles(const HoleStateOptions& options,
                                          const io::ObjectKind& kind, const io::ObjectKind& part,
                                          const std::string& stand_id, const PlanarPose& pose,
                                          const io::Points3& points,
                                          const std::vector<int>& indices) {
  io::SceneObject stand;
  stand.id = stand_id;
  stand.kind = kind.name;
  stand.position = Eigen::Vector3d(pose.xy.x(), pose.xy.y(), 0.0);
  stand.yaw = pose.yaw;
  std::vector<HoleObservation> out;
  for (const io::HoleInWorld& hole : io::HolesOf(stand, kind)) {
    HoleObservation obs;
    obs.name = hole.name;
    obs.top = hole.top;
    obs.diameter = hole.diameter;
    const double probe = std::max(0.5 * hole.diameter - options.probe_inset, 0.25 * hole.diameter);
    const double floor_z = hole.top.z() - hole.depth;
    const double part_top = floor_z + part.height;
    const double protrusion = part_top - hole.top.z();
    std::vector<double> z;
    for (const int i : indices) {
      const double dx = points(i, 0) - hole.top.x(), dy = points(i, 1) - hole.top.y();
      if (dx * dx + dy * dy <= probe * probe) z.push_back(points(i, 2));
    }
    obs.probe_points = static_cast<int>(z.size());
    if (protrusion >= options.min_protrusion) {
      // A part's top stands out; an empty hole has nothing there (its rim is outside the probe).
      const double threshold = hole.top.z() + 0.5 * protrusion;
      obs.high_points = static_cast<int>(std::count_if(z.begin(), z.end(), [&](double zi) {
        return zi > threshold && zi < part_top + 0.5 * protrusion;
      }));
      obs.filled = obs.high_points >= options.min_points;
    } else if (!z.empty()) {
      const double threshold = 0.5 * (floor_z + part_top);
      obs.high_points = static_cast<int>(
          std::count_if(z.begin(), z.end(), [&](double zi) { return zi > threshold; }));
      obs.filled = 2 * obs.high_points > obs.probe_points && obs.high_points >= options.min_points;
    }
    out.push_back(obs);
  }
  return out;
}

}  // namespace bodyspace::perception
