#pragma once

// Synthetic two-arm maps shared by the space-model tests: each arm's map learnt from a
// synthetic babbling run over its original map's extent (cell.md), once per test binary.

#include "learn/space_map.h"
#include "learn/space_synthetic.h"
#include "learn/space_training.h"

namespace bodyspace::learn::testing {

inline constexpr double kTxRobotY = 0.673;   // m, TX90L base y (cell.md)
inline constexpr double kRxRobotY = -0.912;  // m, RX130B base y

inline SpaceMap LearnSyntheticMap(const Eigen::AlignedBox3d& box, unsigned seed) {
  SyntheticBabbleOptions babble;
  babble.box = box;
  babble.num_points = 6000;
  babble.seed = seed;
  SpaceTrainingOptions o;
  o.show_progress = false;
  o.gng.seed = seed;
  SpaceMap map;
  RunSpaceTraining(o, SyntheticBabble(babble), &map);
  return map;
}

inline const SpaceMap& TxMap() {
  static const SpaceMap map = LearnSyntheticMap(OriginalTxMapBox(), 1);
  return map;
}

inline const SpaceMap& RxMap() {
  static const SpaceMap map = LearnSyntheticMap(OriginalRxMapBox(), 2);
  return map;
}

}  // namespace bodyspace::learn::testing
