#pragma once

#include <string>
#include <vector>

#include "io/catalogue.h"
#include "io/scene.h"

namespace bodyspace::perception {

// How a detected scene compares with the ground truth: detections are matched one-to-one to
// true objects by the distance of their base centres on the tray (greedy, nearest first, within
// `match_distance`), as detection benchmarks match by centroid distance.
struct ObjectMatch {
  int truth = -1;         // index into truth.objects
  int detected = -1;      // index into detected.objects; -1: missed
  double distance = 0.0;  // m, in (x, y)
  bool kind_correct = false;
  double yaw_error = 0.0;  // rad; boxes only, modulo a half turn (stands are symmetric)
};

struct SceneComparison {
  std::vector<ObjectMatch> matches;  // one per true object
  int truth_objects = 0;
  int detected_objects = 0;
  int matched = 0;
  int false_positives = 0;  // detections matched to nothing
  int kind_correct = 0;     // matched with the right kind
  // Errors of matched objects of the right kind (m, rad).
  std::vector<double> part_errors;
  std::vector<double> stand_errors;
  std::vector<double> stand_yaw_errors;
  // Holes of matched stands, each paired with the nearest detected hole.
  std::vector<double> hole_errors;  // m, of the opening's centre
  int holes = 0;
  int hole_state_correct = 0;  // filled / empty as in the truth
};

SceneComparison CompareScenes(const io::Scene& truth, const io::Scene& detected,
                              const io::Catalogue& catalogue, double match_distance = 0.010);

}  // namespace bodyspace::perception
