// `bodyspace bench plan` on one scene: results.json, results.md and the box plots.
#include "plan/plan_bench.h"

#include <gtest/gtest.h>

#include <fstream>

#include "io/manifest.h"
#include "plan/learn_reward_stage.h"
#include "tests/io/test_dir.h"
#include "tests/plan/plan_fixture.h"

namespace bodyspace::plan {
namespace {

TEST(PlanBench, WritesResultsForEveryPlannerThatRan) {
  bodyspace::testing::TestDir dir;
  PlanBenchOptions o;
  o.kinds = {datasets::LayoutKind::kStructured};
  o.seeds = 1;
  o.first_seed = 101;
  o.out_dir = dir / "bench";
  o.exact.time_limit = 3.0;
  // The reference rows solve on the simulated arms as built, as `bench plan` does by default.
  o.engineered.planner.cell.kinematics = EngineeredKinematics::kExact;
  o.exact.cell.kinematics = EngineeredKinematics::kExact;
  const PlanBenchSummary s = RunPlanBench(o);
  ASSERT_EQ(s.status, PlanBenchStatus::kSuccess) << s.message;
  // neural and field (not run: no models), engineered, exact
  ASSERT_EQ(s.runs.size(), 4u);
  EXPECT_FALSE(s.runs[0].ran);
  EXPECT_EQ(s.runs[1].strategy, "field");
  EXPECT_FALSE(s.runs[1].ran);
  EXPECT_TRUE(s.runs[2].ran);
  EXPECT_TRUE(s.runs[2].verified) << s.runs[2].verdict;
  EXPECT_TRUE(s.runs[3].ran) << s.runs[3].note;
  EXPECT_TRUE(s.runs[3].verified) << s.runs[3].verdict;
  // The exact reference is never slower than the baseline that is one point of its space.
  if (s.runs[3].proven && s.runs[2].completed == s.runs[3].completed) {
    EXPECT_GE(s.runs[2].ratio, 1.0 - 1e-6);
  }
  const std::filesystem::path out = o.out_dir;
  io::ReadAndVerifyArtifact(out, "bench-plan");
  std::ifstream in(out / "results.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  EXPECT_EQ(j["format"], "bodyspace.bench-plan/1");
  // Planned on what the camera saw, judged on the true layout.
  EXPECT_EQ(j["scenes"], "detected");
  EXPECT_EQ(j["perception_failures"], 0);
  EXPECT_NE(s.runs[2].note.find("detected"), std::string::npos) << s.runs[2].note;
  EXPECT_EQ(j["runs"].size(), 4u);
  EXPECT_TRUE(j["aggregates"]["structured"].contains("engineered"));
  // The detected-scene columns: frames fused, perception time, unsafe programs, refusals.
  EXPECT_EQ(j["frames"], 5);
  const nlohmann::json& e = j["aggregates"]["structured"]["engineered"];
  EXPECT_EQ(e["frames_max"], 5);
  EXPECT_GT(e["perception_cpu_ms_per_frame_median"].get<double>(), 0.0);
  EXPECT_TRUE(e.contains("unsafe"));
  EXPECT_TRUE(e.contains("refused_parts"));
  EXPECT_TRUE(e.contains("refused_holes"));
  EXPECT_EQ(j["runs"][2]["frames"], 5);
  EXPECT_TRUE(std::filesystem::exists(out / "results.md"));
  EXPECT_TRUE(std::filesystem::exists(out / "figures" / "makespan_structured.png"));
  EXPECT_TRUE(std::filesystem::exists(out / "figures" / "ratio.png"));
}

// Layouts whose exact optimum, as searched first, closes the fingers beside a packed
// neighbour (structured 2 and scattered 1 with gcc's arithmetic; which ones depends on the
// compiler's): the reference leaves such a sub-task out and searches again, and what it
// reports passes the judge on every layout.
TEST(PlanBench, TheExactReferencePassesTheJudge) {
  bodyspace::testing::TestDir dir;
  PlanBenchOptions o;
  o.kinds = {datasets::LayoutKind::kStructured, datasets::LayoutKind::kScattered};
  o.seeds = 2;
  o.first_seed = 1;
  o.out_dir = dir / "bench";
  o.figures = false;
  o.exact.time_limit = 3.0;
  o.engineered.planner.cell.kinematics = EngineeredKinematics::kExact;
  o.exact.cell.kinematics = EngineeredKinematics::kExact;
  const PlanBenchSummary s = RunPlanBench(o);
  ASSERT_EQ(s.status, PlanBenchStatus::kSuccess) << s.message;
  int exact_runs = 0;
  for (const PlanBenchRun& r : s.runs) {
    if (r.strategy != "exact") continue;
    ++exact_runs;
    ASSERT_TRUE(r.ran) << r.note;
    EXPECT_TRUE(r.verified) << r.kind << " " << r.seed << ": " << r.verdict << " (" << r.note
                            << ")";
    EXPECT_EQ(r.ratio, 1.0) << r.note;
  }
  EXPECT_EQ(exact_runs, 4);
}

// The learnt reward field against the default one on the same scenes, and the
// warning when the bench's layouts are ones the field was learnt on.
TEST(PlanBench, ComparesTheLearntRewardFieldWithTheDefault) {
  const auto& f = testing::Reference();
  bodyspace::testing::TestDir dir;
  testing::WriteModelsDir(dir.path() / "models", f.models);
  LearnRewardStageOptions lo;
  lo.models_dir = (dir.path() / "models").string();
  lo.learning.episodes = 1;
  lo.learning.first_seed = 5;
  lo.learning.kinds = {datasets::LayoutKind::kScattered};
  lo.learning.show_progress = false;
  lo.figures = false;
  RunLearnRewardStage(lo);
  PlanBenchOptions o;
  o.kinds = {datasets::LayoutKind::kScattered};
  o.seeds = 2;
  o.first_seed = 4;  // 4 and 5: the field has seen seed 5
  o.models_dir = lo.models_dir;
  o.learnt_reward = true;
  o.run_exact = false;
  o.detected_scenes = false;
  o.figures = false;
  o.out_dir = dir / "bench";
  o.scaling_fuses = {6};
  o.scaling_seeds = 1;
  const PlanBenchSummary s = RunPlanBench(o);
  ASSERT_EQ(s.status, PlanBenchStatus::kSuccess) << s.message;
  // The look-ahead beside the reward field's rule: never fewer stands, its model's optimum.
  for (const PlanBenchRun& n : s.runs) {
    if (n.strategy != "neural") continue;
    EXPECT_TRUE(n.verified) << n.verdict;
    EXPECT_GT(n.own_optimum, 0.0);
    for (const PlanBenchRun& f : s.runs) {
      if (f.strategy == "field" && f.seed == n.seed && f.verified) {
        EXPECT_GE(n.completed, f.completed) << "seed " << n.seed;
        EXPECT_GE(n.inserted, f.inserted) << "seed " << n.seed;
      }
    }
  }
  EXPECT_TRUE(s.aggregates["scattered"]["neural"].contains("own_ratio_median"));
  EXPECT_TRUE(s.aggregates["scattered"]["floors"].contains("lookahead_completes_as_many_as_field"));
  ASSERT_EQ(s.scaling.size(), 1u);
  EXPECT_EQ(s.scaling[0]["fuses"], 6);
  EXPECT_EQ(s.scaling[0]["layouts"], 1);
  EXPECT_GT(s.scaling[0]["planning_time_median_s"].get<double>(), 0.0);
  int learnt = 0;
  for (const PlanBenchRun& r : s.runs) {
    if (r.strategy != "learnt") continue;
    ++learnt;
    EXPECT_TRUE(r.verified) << r.verdict;
  }
  EXPECT_EQ(learnt, 2);
  const nlohmann::json& a = s.aggregates["scattered"];
  ASSERT_TRUE(a.contains("learnt"));
  EXPECT_TRUE(a["learnt"].contains("makespan_over_default_median"));
  EXPECT_TRUE(a["floors"].contains("learnt_completes_as_many_as_default"));
  EXPECT_TRUE(a["floors"].contains("learnt_median_makespan_5pct_below_default"));
  std::ifstream in(std::filesystem::path(o.out_dir) / "results.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  EXPECT_NE(j["learnt_reward_seen_layouts"].get<std::string>().find("overlap"), std::string::npos);
  o.learnt_reward = true;
  o.models_dir.clear();
  std::string error;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("learnt_reward"), std::string::npos);
}

TEST(PlanBench, OptionsAreValidated) {
  PlanBenchOptions o;
  std::string error;
  EXPECT_FALSE(o.IsValid(&error));  // no output directory
  o.out_dir = "x";
  o.seeds = 0;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("seeds"), std::string::npos);
  o.seeds = 1;
  o.detection_margin = -0.001;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("detection_margin"), std::string::npos);
  o.detection_margin = 0.003;
  o.frames = 0;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("frames"), std::string::npos);
  o.frames = 5;
  o.scaling_fuses = {6, 0};
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("scaling_fuses"), std::string::npos);
}

}  // namespace
}  // namespace bodyspace::plan
