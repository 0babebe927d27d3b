#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "learn/reward_field.h"
#include "learn/space_map.h"
#include "learn/space_shared.h"
#include "learn/space_training.h"
#include "learn/value_field.h"

namespace bodyspace::learn {

// Figures of the space model (PNG through io/plot.h, written atomically). Top views are in
// the world frame, x right, y up, equal scale on both axes. Each throws Error naming the path
// when it cannot write.

// Neurons (coloured by height) and lateral connections (paper Fig. 3b).
void SaveSpaceMapPng(const SpaceMap& map, const std::string& title, const std::string& path);

// Panels of the growing map at the snapshots' signal counts (paper Fig. 3c), the final map
// last when given (final_map not empty).
void SaveGrowthPng(const std::vector<GrowthSnapshot>& snapshots, const SpaceMap& final_map,
                   const std::string& title, const std::string& path);

// Two arms' maps over each other with the neurons of each that the other also covers (paper
// Fig. 3d). `a_in_b` / `b_in_a` as FindSharedWorkspace(a, b) / (b, a).
void SaveSharedWorkspacePng(const SpaceMap& a, const std::string& a_name, const SpaceMap& b,
                            const std::string& b_name, const SharedWorkspace& a_in_b,
                            const SharedWorkspace& b_in_a, const std::string& path);

// Reward over y for several arms (paper Fig. 4).
struct RewardCurve {
  std::string label;
  const SpaceMap* map = nullptr;
  RewardField reward;
  double robot_y = 0.0;  // m, marked on the plot when inside its range
};
void SaveRewardPng(const std::vector<RewardCurve>& curves, const std::string& path);

// Reward fields over one map side by side in top view (the paper's Fig. 4 for fields that are
// not a function of y alone, e.g. the default and a learnt one): neurons coloured on one scale
// shared by the panels, reward relative to the largest of all panels.
struct RewardPanel {
  std::string label;
  RewardField reward;
};
void SaveRewardFieldsPng(const SpaceMap& map, const std::vector<RewardPanel>& panels,
                         const std::string& title, const std::string& path);

// A value field in top view: neurons coloured by value (log scale), occupied ones black,
// and a via-point path when given (may be null).
void SaveValueFieldPng(const ValueField& field, const Eigen::VectorXd& values,
                       const ViaPointPath* path, const std::string& title, const std::string& file);

}  // namespace bodyspace::learn
