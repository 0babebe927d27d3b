#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "datasets/scene_generator.h"
#include "plan/exact_scheduler.h"
#include "plan/planner_strategy.h"
#include "plan/verified_planning.h"

namespace bodyspace::plan {

// `bodyspace bench plan`: for every layout kind and seed, the neural framework, the
// engineered baseline and the exact reference on the same scene and cell. By default that scene
// is the one the cell's camera shows: the layout is rendered (simulated Kinect depth, seeded by
// the layout's seed) and perceived, every planner plans on the detected scene (verifying with
// the simulator's margins widened by detection_margin, as `bodyspace plan` does), and every
// program is then judged on the TRUE layout, its objects renamed after their detections
// (hw::MatchToPlannedScene). The numbers reported are that final simulation's. Writes a
// "bench-plan" artifact: results.json (every run and the per-kind aggregates), results.md (a table
// per kind and the floors) and box plots (figures/makespan_<kind>.png, figures/ratio.png).
// The exact reference is searched again without each sub-task the judge rejects in its
// schedule (fingers beside a packed neighbour), so that its optimum is of a program that
// passes; it is then optimal over the sub-tasks left, which the run's note names, and may insert
// fewer parts than a planner that orders around the neighbour (ratios compare equal counts).
struct PlanBenchOptions {
  std::string cell_path;   // empty: the built-in reference cell
  std::string models_dir;  // <arm>/body and <arm>/space; empty: the neural planner is not run
  std::vector<datasets::LayoutKind> kinds = {
      datasets::LayoutKind::kStructured, datasets::LayoutKind::kScattered,
      datasets::LayoutKind::kRedundant, datasets::LayoutKind::kCooperation,
      datasets::LayoutKind::kTwoTypes};
  int seeds = 20;           // seeds per kind
  unsigned first_seed = 1;  // seeds first_seed .. first_seed + seeds - 1
  std::string out_dir;
  bool overwrite = false;
  bool figures = true;
  bool run_exact = true;
  // Also the neural planner with the learnt reward fields of models_dir/<arm>/reward (
  // strategy "learnt"), against the default field ("neural") on the same scenes.
  bool learnt_reward = false;
  // Plan on the perceived scene (see above); false: on the true layout.
  bool detected_scenes = true;
  // m, as `bodyspace plan --detection-margin`: the margin of detected objects without their own
  // pose bound (perception states one for every object, so this is a fallback).
  double detection_margin = 0.003;
  // Detected scenes: depth frames rendered per layout (independent noise) and fused before
  // perception (perception::FuseDepthFrames).
  int frames = 5;
  // Detected scenes: the neural planner also plans on the true layout, the reference its
  // insertions on the detected scene are counted against.
  bool plan_true_too = true;
  // Also the neural planner with the paper's assignment by reward field alone ("field"), against
  // the look-ahead ("neural") on the same scenes; and the look-ahead's model optimum (the cell's
  // own optimum, plan/own_optimum.h) on every layout.
  bool field_too = true;
  bool own_optimum = true;
  // Planning time against layout size: random layouts of this many fuses (and a third as many
  // three-hole stands) on the true scene, `scaling_seeds` each; empty: none.
  std::vector<int> scaling_fuses;
  int scaling_seeds = 5;
  // One shard of the layouts, for running a bench on many machines: layout i of the kinds x
  // seeds order (kind by kind, seed by seed) belongs to shard i mod shard_count + 1, so every
  // shard gets every kind. shard_index is 1-based; 0 (the default) runs every layout and writes
  // the whole bench. A shard writes its runs and no aggregates; MergePlanBench combines the
  // shards into what the whole run writes. The scaling rows go with shard 1.
  int shard_index = 0;
  int shard_count = 1;
  VerifiedPlanningOptions neural;
  EngineeredVerifiedOptions engineered;
  ExactSchedulerOptions exact = [] {
    ExactSchedulerOptions o;
    o.time_limit = 10.0;
    return o;
  }();

  bool IsValid(std::string* error) const;
};

// One planner on one scene.
struct PlanBenchRun {
  std::string kind;
  unsigned seed = 0;
  std::string strategy;   // "neural", "field", "learnt", "engineered", "exact"
  bool ran = false;       // false: not applicable (see note)
  bool verified = false;  // the cell simulator accepted the program
  // Detected scenes: a program was emitted (verified on the detected scene) and failed on the
  // true layout.
  bool emitted = false;
  bool unsafe = false;
  // Grasps and releases the judge on the true layout and the arms as built saw fail, over the
  // whole program (the simulator goes on after a failure, with the part where it is).
  int failed_grasps = 0;
  int failed_releases = 0;
  int refused_parts = 0;        // not planned: pose too uncertain to grasp
  int refused_holes = 0;        // not planned into: pose too uncertain to insert
  int inserted_true = -1;       // neural on detected scenes: parts inserted planning on the truth
  int frames = 0;               // depth frames perceived (0: planned on the truth)
  double perception_cpu = 0.0;  // s, fusion and perception of the layout, one thread
  // Detected scenes: objects (and free holes) whose stated 99 % bound held the true pose, of
  // those with a bound; the same for every strategy of a layout.
  int bounded = 0, within_bound = 0, holes_bounded = 0, holes_within_bound = 0;
  std::string verdict;  // the simulator's brief report, or why nothing ran
  std::string note;
  int parts = 0;
  int inserted = 0;   // parts in holes at the end (simulator)
  int completed = 0;  // stands completed (simulator)
  int waits = 0;
  int relocations = 0;
  double makespan = 0.0;           // s as executed
  double ratio = 0.0;              // makespan / proven optimal (0 when there is none)
  double planning_time = 0.0;      // s, planning and verifying (exact: search)
  double min_clearance = 0.0;      // m between arms (simulator; 0 when not measured)
  std::vector<double> busy_share;  // per arm, busy / makespan
  bool proven = false;             // exact: optimality proven
  // Neural: the look-ahead's model optimum of the accepted plan (0: none) and the simulated
  // makespan over it, when the plan inserted as many parts.
  double own_optimum = 0.0;
  bool own_proven = false;
  double own_ratio = 0.0;
  bool lookahead_kept = false;    // the look-ahead's plan was better than the field's
  double planned_makespan = 0.0;  // s, the planner's own, before the verification's interlocks
  double planner_time = 0.0;      // s, the accepted plan's planning alone (no verification)
  // Arm-arm violations with either arm 2x slower than planned (hw::SimulateSlowedArms on the
  // true layout), summed; -1 when the program was not accepted.
  int slowed_arm_arm = -1;
  nlohmann::json ToJson() const;
};

enum class PlanBenchStatus { kNotRun, kSuccess, kInvalidOptions };

struct PlanBenchSummary {
  PlanBenchStatus status = PlanBenchStatus::kNotRun;
  std::string message;
  std::vector<PlanBenchRun> runs;
  nlohmann::json aggregates;  // per kind and strategy
  nlohmann::json scaling;     // planning time against layout size
  double wall_time = 0.0;
  std::string BriefReport() const;
  std::string FullReport() const;  // the markdown tables of results.md
};

// Throws Error when the cell or the models cannot be read or the output cannot be written.
PlanBenchSummary RunPlanBench(const PlanBenchOptions& options);

// `bodyspace bench merge`: the shards of one bench (every index 1..N once, the same setup,
// code version and inputs) into the artifact the whole run writes: the same runs in the same
// order, hence the same aggregates, tables and figures. The merged manifest names every shard
// as an input ("shard-I-of-N"), so the store's lineage shows each.
struct PlanBenchMergeOptions {
  std::vector<std::string> shard_dirs;
  std::string out_dir;
  bool overwrite = false;
  bool figures = true;
  bool IsValid(std::string* error) const;
};

// Invalid options and shards that do not make one bench are kInvalidOptions with the reason;
// an unreadable shard or a failed write throws Error.
PlanBenchSummary MergePlanBench(const PlanBenchMergeOptions& options);

// Where two benches' results.json differ, as "key: a vs b" lines, with every timing left out
// (wall time, planning, planner and perception time and what is computed from them, the search
// and simulation times inside the exact reference's notes and the simulator's verdicts), which
// no two runs share. Everything else is compared as written, digit for digit; empty: the same.
std::vector<std::string> CompareBenchResults(const nlohmann::json& a, const nlohmann::json& b);

}  // namespace bodyspace::plan
