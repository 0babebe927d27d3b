#pragma once

#include <string>
#include <vector>

#include "io/catalogue.h"
#include "io/scene.h"

namespace bodyspace::hw {

// A program planned on a detected scene names objects by the detector's ids; to run it on the
// scene as it really is (a simulation's ground truth), each true object takes the id of the
// detection it was seen as. Objects are matched one-to-one within a kind by the distance of
// their base centres on the tray (greedy, nearest pair first, within `max_distance`); a stand's
// filled holes follow its new id. True objects nobody detected keep their ids (suffixed
// "_unseen" when a detection already uses the id); detections of nothing stay unmatched, so a
// program that handles one fails in the simulator as it would on the cell.
struct SceneMatch {
  io::Scene truth_as_planned;         // the true scene under the planned-on ids
  std::vector<std::string> unseen;    // true objects no detection matched (true ids)
  std::vector<std::string> phantoms;  // detections that match no true object
  std::vector<double> distances;      // m, of every matched pair
};

SceneMatch MatchToPlannedScene(const io::Scene& truth, const io::Scene& planned,
                               const io::Catalogue& catalogue, double max_distance = 0.02);

}  // namespace bodyspace::hw
