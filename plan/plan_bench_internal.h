#pragma once

// What the files of `bodyspace bench plan` share: plan_bench.cc (options, the run of a shard),
// plan_bench_layout.cc (one layout through every planner and the judge) and
// plan_bench_report.cc (aggregates, results.json / results.md / figures, the merge of shards).
// Not an interface of the library.

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "hw/cell.h"
#include "io/manifest.h"
#include "io/progress.h"
#include "perception/perceive.h"
#include "plan/arm_models.h"
#include "plan/plan_bench.h"

namespace bodyspace::plan::bench {

// Every strategy a bench may run, in the tables' order; "learnt" only with learnt_reward.
inline constexpr const char* kStrategies[] = {"neural", "field", "learnt", "engineered", "exact"};

// What every layout of a bench shares: the cell, the learnt models, the planners' options.
struct BenchContext {
  const PlanBenchOptions* options = nullptr;
  const hw::Cell* cell = nullptr;
  const PlanningSpace* space = nullptr;         // null: no models, no neural rows
  const PlanningSpace* learnt_space = nullptr;  // null: no learnt rows
  perception::Perceiver* perceiver = nullptr;   // null: planned on the true layouts
  VerifiedPlanningOptions neural_options;
  VerifiedPlanningOptions field_options;
  EngineeredVerifiedOptions engineered_options;
};

// Counted over layouts (summed over shards by the merge).
struct LayoutCounts {
  int perception_failures = 0;
  int unseen = 0;
  int phantoms = 0;
};

// One layout of `kind` and `seed` through every strategy: one run per strategy, in
// kStrategies' order.
std::vector<PlanBenchRun> BenchLayout(const BenchContext& context, datasets::LayoutKind kind,
                                      unsigned seed, LayoutCounts* counts);

// Planning time against layout size (options.scaling_fuses), on the true scene.
nlohmann::json ScalingRows(const BenchContext& context, io::Progress* progress, int done);

// Everything results.json holds besides the aggregates, which follow from the runs.
struct BenchRecord {
  // The setup every shard of a bench shares: seeds, first seed, scenes, limits (results.json's
  // top-level fields, without the runs, the aggregates and the timing).
  nlohmann::json setup = nlohmann::json::object();
  std::vector<std::string> kinds;
  LayoutCounts counts;
  std::vector<PlanBenchRun> runs;
  nlohmann::json scaling = nlohmann::json::array();
  double wall_time = 0.0;
};

// The aggregates per kind and strategy from the runs, then results.json (the record and its
// aggregates), results.md and, with `figures`, the box plots into the writer's staging
// directory; the summary gets the runs, aggregates and scaling.
void WriteResults(const BenchRecord& record, bool figures, io::ArtifactWriter* writer,
                  PlanBenchSummary* summary);

// A shard's results.json read back (its artifact verified first), with the shard's index and
// count (1-based); Error naming the file and the problem.
struct ShardRecord {
  BenchRecord record;
  int index = 0;
  int count = 1;
};
ShardRecord ReadShard(const std::filesystem::path& dir);

std::string Fixed(double x, int digits = 2);

}  // namespace bodyspace::plan::bench
