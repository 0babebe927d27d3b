#include "plan/learn_reward_stage.h"

#include <gtest/gtest.h>

#include <fstream>

#include "io/error.h"
#include "io/manifest.h"
#include "io/reward_field_format.h"
#include "plan/plan_stage.h"
#include "tests/io/test_dir.h"
#include "tests/plan/plan_fixture.h"

namespace bodyspace::plan {
namespace {

LearnRewardStageOptions SmallRun(const std::filesystem::path& models) {
  LearnRewardStageOptions o;
  o.models_dir = models.string();
  o.learning.episodes = 2;
  o.learning.show_progress = false;
  o.curve_window = 1;
  return o;
}

TEST(LearnRewardStage, WritesAFieldPerArmThatThePlannerLoads) {
  const auto& f = testing::Reference();
  bodyspace::testing::TestDir dir;
  testing::WriteModelsDir(dir.path() / "models", f.models);
  const RewardLearningResult r = RunLearnRewardStage(SmallRun(dir.path() / "models"));
  ASSERT_EQ(r.episodes.size(), 2u);
  for (const ArmModels& m : f.models) {
    const std::filesystem::path artifact = dir.path() / "models" / m.arm / "reward";
    io::Manifest manifest;
    const Eigen::VectorXd values = io::ReadRewardFieldArtifact(artifact, &manifest);
    EXPECT_EQ(values.size(), m.map.num_neurons());
    EXPECT_NEAR(values.sum(), 1.0, 1e-12);
    EXPECT_EQ(manifest.metrics["neurons"], m.map.num_neurons());
    EXPECT_EQ(manifest.metrics["space_map_manifest_sha256"],
              io::ArtifactManifestSha256(dir.path() / "models" / m.arm / "space"));
    EXPECT_EQ(manifest.metrics["episodes"], 2);
    EXPECT_TRUE(std::filesystem::exists(artifact / "figures" / "learning_curve.png"));
    EXPECT_TRUE(std::filesystem::exists(artifact / "figures" / "fields.png"));
    std::ifstream in(artifact / "learning.json");
    const nlohmann::json log = nlohmann::json::parse(in);
    EXPECT_EQ(log["episodes"].size(), 2u);
    EXPECT_EQ(log["arm"], m.arm);
  }
  // What was written is what the planner now plans with.
  const std::vector<ArmModels> learnt =
      LoadArmModels(f.cell, dir.path() / "models", {}, RewardSource::kLearnt);
  for (std::size_t a = 0; a < learnt.size(); ++a)
    EXPECT_EQ(learnt[a].reward.values(), r.fields[a].values());
}

TEST(LearnRewardStage, AnExistingFieldIsKeptWithoutOverwrite) {
  const auto& f = testing::Reference();
  bodyspace::testing::TestDir dir;
  testing::WriteModelsDir(dir.path() / "models", f.models);
  LearnRewardStageOptions o = SmallRun(dir.path() / "models");
  o.learning.episodes = 1;
  o.figures = false;
  RunLearnRewardStage(o);
  const std::filesystem::path csv =
      dir.path() / "models" / f.models[0].arm / "reward" / io::kRewardFieldFile;
  const auto written = std::filesystem::last_write_time(csv);
  EXPECT_THROW(RunLearnRewardStage(o), Error);
  EXPECT_EQ(std::filesystem::last_write_time(csv), written);
  o.overwrite = true;
  o.learning.learning.seed = 9;
  EXPECT_NO_THROW(RunLearnRewardStage(o));
}

TEST(LearnRewardStage, BadOptionsAndMissingModelsAreErrors) {
  LearnRewardStageOptions o;
  std::string error;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("models_dir"), std::string::npos);
  bodyspace::testing::TestDir dir;
  o.models_dir = (dir.path() / "nothing").string();
  try {
    RunLearnRewardStage(o);
    FAIL() << "no models, no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("body model"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace bodyspace::plan
