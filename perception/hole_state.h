#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "io/catalogue.h"
#include "io/point_cloud.h"
#include "perception/pose_refinement.h"

namespace bodyspace::perception {

struct HoleStateOptions {
  double probe_inset = 0.0015;  // m; the probe disc stays this far inside the hole's wall
  int min_points = 4;           // points of a part's top needed to call a hole filled
  // m; a part must stand out of its hole by at least this for the height test; below it the
  // depth inside the hole decides (median of the probe's points against the midpoint between
  // the hole's floor and the part's top).
  double min_protrusion = 0.006;

  bool IsValid(std::string* error) const;
};

// What the camera saw inside one hole of a detected stand.
struct HoleObservation {
  std::string name;                               // "stand1/h2"
  Eigen::Vector3d top = Eigen::Vector3d::Zero();  // centre of the opening, tray frame (m)
  double diameter = 0.0;                          // m
  int probe_points = 0;                           // points inside the probe disc
  int high_points = 0;                            // of them, at a part's top
  bool filled = false;
};

// Holes of a stand of `kind` at `pose` and whether each holds a part of kind `part` (the kind
// the stand accepts), from the stand's cluster points (tray frame): a part standing on a hole's
// floor shows its top above the stand's (26 mm for fuse-14x51 in stand-3x14), an empty hole
// shows its floor or nothing.
std::vector<HoleObservation> ObserveHoles(const HoleStateOptions& options,
                                          const io::ObjectKind& kind, const io::ObjectKind& part,
                                          const std::string& stand_id, const PlanarPose& pose,
                                          const io::Points3& points_in_tray,
                                          const std::vector<int>& indices);

}  // namespace bodyspace::perception
