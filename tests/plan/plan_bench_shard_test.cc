// `bodyspace bench plan --shard I/N` and `bench merge`: the shards of a bench merged equal the
// whole run to the last digit, and shards that do not make one bench are refused.
#include <gtest/gtest.h>

#include <filesystem>

#include "io/error.h"
#include "io/json_fields.h"
#include "io/manifest.h"
#include "plan/plan_bench.h"
#include "tests/io/test_dir.h"

namespace bodyspace::plan {
namespace {
namespace fs = std::filesystem;

// Small and quick: the engineered planner alone (no models) on the true layouts of two kinds.
PlanBenchOptions Small(const std::string& out) {
  PlanBenchOptions o;
  o.kinds = {datasets::LayoutKind::kStructured, datasets::LayoutKind::kCooperation};
  o.seeds = 3;
  o.first_seed = 7;
  o.run_exact = false;
  o.detected_scenes = false;
  o.figures = false;
  o.out_dir = out;
  o.engineered.planner.cell.kinematics = EngineeredKinematics::kExact;
  return o;
}

nlohmann::json Results(const std::string& dir) {
  return io::ReadJsonFile((fs::path(dir) / "results.json").string());
}

TEST(PlanBenchShards, MergedShardsEqualTheWholeRun) {
  bodyspace::testing::TestDir dir;
  const PlanBenchSummary whole = RunPlanBench(Small(dir / "whole"));
  ASSERT_EQ(whole.status, PlanBenchStatus::kSuccess) << whole.message;
  // 6 layouts in 4 shards: two of two layouts, two of one, each shard with both kinds or one.
  PlanBenchMergeOptions merge;
  std::size_t runs = 0;
  for (int i = 4; i >= 1; --i) {  // any order
    PlanBenchOptions o = Small(dir / ("shard" + std::to_string(i)));
    o.shard_index = i;
    o.shard_count = 4;
    const PlanBenchSummary s = RunPlanBench(o);
    ASSERT_EQ(s.status, PlanBenchStatus::kSuccess) << s.message;
    runs += s.runs.size();
    EXPECT_TRUE(s.aggregates.is_null() || s.aggregates.empty());
    merge.shard_dirs.push_back(o.out_dir);
  }
  EXPECT_EQ(runs, whole.runs.size());
  merge.out_dir = dir / "merged";
  merge.figures = false;
  const PlanBenchSummary merged = MergePlanBench(merge);
  ASSERT_EQ(merged.status, PlanBenchStatus::kSuccess) << merged.message;
  const nlohmann::json a = Results(dir / "whole"), b = Results(dir / "merged");
  const std::vector<std::string> diff = CompareBenchResults(a, b);
  EXPECT_TRUE(diff.empty()) << diff.size() << " differences, first: " << diff.front();
  // The runs in the whole run's order, and the aggregates (timings apart) equal as JSON.
  ASSERT_EQ(b["runs"].size(), a["runs"].size());
  for (std::size_t i = 0; i < a["runs"].size(); ++i) {
    EXPECT_EQ(b["runs"][i]["kind"], a["runs"][i]["kind"]) << i;
    EXPECT_EQ(b["runs"][i]["seed"], a["runs"][i]["seed"]) << i;
    EXPECT_EQ(b["runs"][i]["makespan_s"], a["runs"][i]["makespan_s"]) << i;
  }
  EXPECT_EQ(b["aggregates"]["cooperation"]["engineered"]["makespan_median_s"],
            a["aggregates"]["cooperation"]["engineered"]["makespan_median_s"]);
  // The merged artifact names every shard, in order, so the store's lineage shows each.
  const io::Manifest m = io::ReadAndVerifyArtifact(dir.path() / "merged", "bench-plan");
  ASSERT_EQ(m.inputs.size(), 4u);
  EXPECT_EQ(m.inputs[0].role, "shard-1-of-4");
  EXPECT_EQ(m.inputs[3].role, "shard-4-of-4");

  // The comparison can fail: one digit of one run changed is found.
  nlohmann::json changed = b;
  changed["runs"][2]["makespan_s"] = b["runs"][2]["makespan_s"].get<double>() + 1e-9;
  const std::vector<std::string> found = CompareBenchResults(a, changed);
  ASSERT_EQ(found.size(), 1u);
  EXPECT_NE(found[0].find("runs[2].makespan_s"), std::string::npos) << found[0];
  // Timings are not compared.
  changed = b;
  changed["runs"][2]["planning_time_s"] = 99.0;
  changed["wall_time_s"] = 1.0;
  EXPECT_TRUE(CompareBenchResults(a, changed).empty());

  // Shards that do not make one bench: one missing, one twice, one of another bench.
  PlanBenchMergeOptions bad = merge;
  bad.out_dir = dir / "bad";
  bad.shard_dirs.pop_back();
  EXPECT_EQ(MergePlanBench(bad).status, PlanBenchStatus::kInvalidOptions);
  bad.shard_dirs.push_back(bad.shard_dirs.front());
  const PlanBenchSummary twice = MergePlanBench(bad);
  EXPECT_EQ(twice.status, PlanBenchStatus::kInvalidOptions);
  EXPECT_NE(twice.message.find("both shard"), std::string::npos) << twice.message;
  PlanBenchOptions other = Small(dir / "other");
  other.first_seed = 8;
  other.shard_index = 1;
  other.shard_count = 4;
  ASSERT_EQ(RunPlanBench(other).status, PlanBenchStatus::kSuccess);
  bad.shard_dirs = merge.shard_dirs;
  for (std::string& d : bad.shard_dirs) {
    if (d == dir / "shard1") d = other.out_dir;
  }
  const PlanBenchSummary foreign = MergePlanBench(bad);
  EXPECT_EQ(foreign.status, PlanBenchStatus::kInvalidOptions);
  EXPECT_NE(foreign.message.find("first_seed"), std::string::npos) << foreign.message;
  // A whole bench is not a shard.
  bad.shard_dirs = {dir / "whole"};
  EXPECT_THROW(MergePlanBench(bad), Error);
}

TEST(PlanBenchShards, RejectsAShardOutsideItsCount) {
  PlanBenchOptions o = Small("/nonexistent/bench");
  o.shard_index = 5;
  o.shard_count = 4;
  EXPECT_EQ(RunPlanBench(o).status, PlanBenchStatus::kInvalidOptions);
  o.shard_index = 1;
  o.shard_count = 0;
  EXPECT_EQ(RunPlanBench(o).status, PlanBenchStatus::kInvalidOptions);
}

}  // namespace
}  // namespace bodyspace::plan
