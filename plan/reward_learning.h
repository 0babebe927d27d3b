#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "datasets/scene_generator.h"
#include "learn/reward_learning.h"
#include "plan/arm_models.h"
#include "plan/verified_planning.h"

namespace bodyspace::plan {

// Learnt reward fields: every arm's field learnt from simulated assembly episodes by
// learn::RewardLearner. An episode is a layout of `bodyspace scene` (kinds in turn, seeds from
// first_seed on, so layouts never repeat and stay apart from the benchmark's seeds 1, 2, ...),
// planned by PlanAndVerify and executed by the cell simulator four times: with the default
// field (the reference of the learning curve), the field learnt so far (the curve), and the
// learner's two probes (the update). Only plan/ may plan and simulate, so the episodes live
// here and the learning rule in learn/.
struct RewardLearningOptions {
  std::vector<datasets::LayoutKind> kinds = {datasets::LayoutKind::kScattered,
                                             datasets::LayoutKind::kRedundant};
  int episodes = 300;
  // Layout seeds first_seed, first_seed + 1, ... (kinds in turn); `bodyspace bench plan` uses
  // seeds from 1, so a learnt field is judged on layouts it never saw.
  unsigned first_seed = 1000001;
  // Distinct layouts, visited in turn (0: a new layout every episode).
  int layouts = 0;
  learn::RewardLearningOptions learning;
  // The default field the learning curve compares with.
  learn::RewardOptions default_field;
  // The field is what the paper's assignment ranks parts by: the look-ahead, which plans on
  // cycle times instead, would hide what the field does.
  VerifiedPlanningOptions planning = [] {
    VerifiedPlanningOptions o;
    o.planner.assignment = AssemblyPlannerOptions::Assignment::kRewardField;
    return o;
  }();
  // What an episode costs (s): its makespan, plus these prices. An assembly lost must never pay
  // for time saved, so it costs more than any makespan; a plan that fails verification costs
  // the most.
  double assembly_price = 120.0;
  double insertion_price = 30.0;
  double failure_price = 1000.0;
  bool show_progress = true;

  bool IsValid(std::string* error) const;
};

// One episode: the layout and what each field did on it.
struct RewardEpisode {
  int index = 0;
  std::string kind;
  unsigned seed = 0;
  // The default field and the field learnt before this episode, on its layout.
  double default_makespan = 0.0;  // s (0 when the plan failed)
  double learnt_makespan = 0.0;
  int default_assemblies = 0;
  int learnt_assemblies = 0;
  double default_cost = 0.0;  // s, see the prices
  double learnt_cost = 0.0;
  double plus_cost = 0.0;  // the probes
  double minus_cost = 0.0;
  double advantage = 0.0;  // (minus - plus) / the learnt field's makespan, clipped to [-1, 1]
  nlohmann::json ToJson() const;
};

enum class RewardLearningStatus { kNotRun, kSuccess, kInvalidOptions };

struct RewardLearningResult {
  RewardLearningStatus status = RewardLearningStatus::kNotRun;
  std::string message;
  std::vector<learn::RewardField> fields;    // learnt, in the cell's arm order
  std::vector<learn::RewardField> start;     // the fields learning started from
  std::vector<learn::RewardField> defaults;  // the default fields the curve compares with
  std::vector<RewardEpisode> episodes;
  double wall_time = 0.0;  // s

  // Over the last `window` episodes: median of learnt / default makespan on the same layouts,
  // and assemblies lost against the default.
  double RecentMakespanRatio(int window) const;
  std::string BriefReport() const;
  std::string FullReport() const;
};

// Learns every arm's field, starting from the `reward` of its `models` (the cell's order;
// LoadArmModels gives the default field). Deterministic for options.learning.seed. Throws Error
// only for a cell whose layouts cannot be generated at all.
RewardLearningResult LearnRewardFields(const hw::Cell& cell, const std::vector<ArmModels>& models,
                                       const RewardLearningOptions& options);

// An episode's cost (s) from its verified plan, with `options`' prices.
double EpisodeCost(const VerifiedPlan& plan, const RewardLearningOptions& options);

}  // namespace bodyspace::plan
