#pragma once

#include <string>

#include "io/plot.h"
#include "plan/reward_learning.h"

namespace bodyspace::plan {

// `bodyspace learn-reward`: learns every arm's reward field from simulated assembly episodes
// (plan/reward_learning.h) on the arm's models in MODELS_DIR and writes one "reward-field"
// artifact per arm, OUT/<arm>/reward: rewards.csv (io/reward_field_format.h), learning.json
// (every episode), figures/learning_curve.png (makespan per window of episodes, default and
// learnt field on the same layouts) and figures/fields.png (default and learnt field side by
// side, the paper's Fig. 4). The manifest records the space map the field belongs to, so a
// field of another map is refused when it is loaded (`bodyspace plan --reward learnt`).
struct LearnRewardStageOptions {
  std::string cell_path;   // empty: the built-in reference cell
  std::string models_dir;  // <arm>/body and <arm>/space
  std::string out_dir;     // receives <arm>/reward; empty: models_dir
  bool overwrite = false;  // replace existing <arm>/reward artifacts
  bool figures = true;
  int curve_window = 0;  // episodes per point of the learning curve; 0: a twentieth of them
  RewardLearningOptions learning;

  bool IsValid(std::string* error) const;
};

// Throws Error for unreadable models, an existing artifact without `overwrite` (before any
// episode runs) or a failed write; every arm's artifact is committed only when all are written.
RewardLearningResult RunLearnRewardStage(const LearnRewardStageOptions& options);

// Mean makespan per window of `window` episodes for the default and the learnt field (only
// episodes where both plans passed), and their median ratio.
io::Figure LearningCurve(const RewardLearningResult& result, int window);

}  // namespace bodyspace::plan
