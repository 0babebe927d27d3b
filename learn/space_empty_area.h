#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "learn/space_activity.h"
#include "learn/space_map.h"
#include "learn/space_objects.h"
#include "learn/space_shared.h"

namespace bodyspace::learn {

// Where to put a part down (Bhat & Mohan 2018, "Localization of an Empty Area"): among the
// candidate neurons (the shared workspace, so the other arm can pick the part up), the one
// whose summed activity from the objects within T of it is least,
//   x_i = min sum_{j: |s_i - S_j| <= T} G(|s_i - S_j|, sigma_s),
// here constrained to keep `clearance` from every object's footprint, so the gripper can
// open and descend there.
struct EmptyAreaOptions {
  // The activity kernel; planar by default: the place is a spot on the tray.
  ActivityOptions activity = [] {
    ActivityOptions a;
    a.planar = true;
    return a;
  }();
  // T, m: objects farther than this from a neuron do not count (paper: the gripper's width;
  // the PG70 opens to 69 mm).
  double gripper_width = 0.069;
  // m, horizontal gap the chosen place keeps to every footprint's edge: half the PG70's palm
  // width (82 mm), so the open gripper descending there touches nothing.
  double clearance = 0.041;

  bool IsValid(std::string* error) const;
};

enum class EmptyAreaStatus { kNotRun, kFound, kNoCandidate, kInvalidOptions };
const char* ToString(EmptyAreaStatus status);

struct EmptyArea {
  EmptyAreaStatus status = EmptyAreaStatus::kNotRun;
  std::string message;
  int neuron = -1;                                     // in the map
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // the neuron's weight, m
  double activity = 0.0;        // summed over the objects within T (the paper's criterion)
  double total_activity = 0.0;  // summed over all objects (breaks ties between empty places)
  double gap = 0.0;             // m to the nearest footprint edge (infinity without objects)
  int candidates = 0;           // neurons considered
  int admissible = 0;           // of those, clear of every footprint by `clearance`

  bool found() const { return status == EmptyAreaStatus::kFound; }
  std::string BriefReport() const;
};

// Among `candidates` (neuron indices of `map`). Ties in the paper's activity (e.g. every
// admissible neuron has no object within T) go to the least total activity, then the largest
// gap, then the lowest index, so the answer is deterministic and lies as far from the clutter
// as the region allows.
EmptyArea FindEmptyArea(const SpaceMap& map, const std::vector<int>& candidates,
                        const std::vector<ObjectFootprint>& objects,
                        const EmptyAreaOptions& options = {});
EmptyArea FindEmptyArea(const SpaceMap& map, const SharedWorkspace& shared,
                        const std::vector<ObjectFootprint>& objects,
                        const EmptyAreaOptions& options = {});

}  // namespace bodyspace::learn
