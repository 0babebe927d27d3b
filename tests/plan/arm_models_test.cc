#include "plan/arm_models.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>

#include "io/error.h"
#include "io/manifest.h"
#include "io/reward_field_format.h"
#include "tests/io/test_dir.h"
#include "tests/plan/plan_fixture.h"

namespace bodyspace::plan {
namespace {

using ::testing::HasSubstr;

using testing::WriteRewardArtifact;

// A field unlike the default one: it rises with the neuron index, so no arm's side wins.
Eigen::VectorXd RisingField(int neurons) {
  Eigen::VectorXd r = Eigen::VectorXd::LinSpaced(neurons, 1.0, 3.0);
  return r / r.sum();
}

std::string LoadError(const std::filesystem::path& models, RewardSource source) {
  try {
    LoadArmModels(testing::Reference().cell, models, {}, source);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

class LearntRewardTest : public ::testing::Test {
 protected:
  void SetUp() override { testing::WriteModelsDir(models(), testing::Reference().models); }
  std::filesystem::path models() const { return dir_.path() / "models"; }
  std::filesystem::path arm_dir(const std::string& arm) const { return models() / arm; }
  // Every arm's field learnt on its current map.
  void WriteRisingFields() const {
    for (const ArmModels& m : testing::Reference().models) {
      WriteRewardArtifact(arm_dir(m.arm), RisingField(m.map.num_neurons()),
                          io::ArtifactManifestSha256(arm_dir(m.arm) / "space"));
    }
  }

  bodyspace::testing::TestDir dir_;
};

TEST_F(LearntRewardTest, LoadArmModelsReadsTheLearntFieldBitExact) {
  WriteRisingFields();
  const std::vector<ArmModels> learnt =
      LoadArmModels(testing::Reference().cell, models(), {}, RewardSource::kLearnt);
  const std::vector<ArmModels> by_default = LoadArmModels(testing::Reference().cell, models());
  ASSERT_EQ(learnt.size(), testing::Reference().models.size());
  for (std::size_t a = 0; a < learnt.size(); ++a) {
    const ArmModels& m = testing::Reference().models[a];
    const Eigen::VectorXd expected = RisingField(m.map.num_neurons());
    ASSERT_EQ(learnt[a].reward.size(), m.map.num_neurons()) << m.arm;
    EXPECT_TRUE(learnt[a].reward.values() == expected) << m.arm;
    EXPECT_EQ(learnt[a].reward.BestNeuron(), m.map.num_neurons() - 1) << m.arm;
    // The default source ignores MODELS_DIR/<arm>/reward: the paper's formula as before (on
    // the map as read back, which a freshly trained fixture map matches to 1e-9 m only).
    const double robot_y = testing::Reference().cell.arms()[a].world_from_base.translation().y();
    EXPECT_TRUE(by_default[a].reward.values() ==
                learn::RewardField::Default(by_default[a].map, robot_y).values())
        << m.arm;
    EXPECT_FALSE(by_default[a].reward.values() == expected) << m.arm;
  }
}

TEST_F(LearntRewardTest, MissingFieldNamesTheArmAndTheStage) {
  const std::string e = LoadError(models(), RewardSource::kLearnt);
  EXPECT_THAT(e, HasSubstr("arm rx130b: no learnt reward field at"));
  EXPECT_THAT(e, HasSubstr((arm_dir("rx130b") / "reward").string()));
  EXPECT_THAT(e, HasSubstr("bodyspace learn-reward"));
  // Without a learnt field the default source still loads.
  EXPECT_EQ(LoadError(models(), RewardSource::kDefault), "");
}

TEST_F(LearntRewardTest, FieldWithAnotherNeuronCountIsOfAnotherMap) {
  WriteRisingFields();
  const ArmModels& tx = testing::Reference().models[1];
  ASSERT_EQ(tx.arm, "tx90l");
  const int n = tx.map.num_neurons();
  WriteRewardArtifact(arm_dir("tx90l"), RisingField(n + 1),
                      io::ArtifactManifestSha256(arm_dir("tx90l") / "space"));
  const std::string e = LoadError(models(), RewardSource::kLearnt);
  EXPECT_THAT(e, HasSubstr("arm tx90l: reward field " + (arm_dir("tx90l") / "reward").string()));
  EXPECT_THAT(e, HasSubstr("has " + std::to_string(n + 1) + " neurons but the space map " +
                           (arm_dir("tx90l") / "space").string() + " has " + std::to_string(n)));
  EXPECT_THAT(e, HasSubstr("another map"));
  EXPECT_THAT(e, HasSubstr("bodyspace learn-reward"));
}

TEST_F(LearntRewardTest, FieldOfARetrainedMapIsOfAnotherMap) {
  WriteRisingFields();
  // The map is trained again after the field was learnt: same neurons here, another artifact.
  const ArmModels& rx = testing::Reference().models[0];
  ASSERT_EQ(rx.arm, "rx130b");
  const std::string learnt_on = io::ArtifactManifestSha256(arm_dir("rx130b") / "space");
  io::ArtifactWriter writer(arm_dir("rx130b") / "space", io::kSpaceMapKind, true);
  io::WriteSpaceMapFiles(writer.PathFor(io::kSpaceMapNodesFile).parent_path(), rx.map.ToFiles());
  writer.manifest().metrics = {{"format", io::kSpaceMapFormat}, {"arm", "rx130b"}, {"seed", 2}};
  writer.Commit();
  ASSERT_NE(io::ArtifactManifestSha256(arm_dir("rx130b") / "space"), learnt_on);
  const std::string e = LoadError(models(), RewardSource::kLearnt);
  EXPECT_THAT(e, HasSubstr("arm rx130b: reward field"));
  EXPECT_THAT(e, HasSubstr("was learnt on another map"));
  EXPECT_THAT(e, HasSubstr(learnt_on));
  EXPECT_THAT(e, HasSubstr("bodyspace learn-reward"));
}

TEST_F(LearntRewardTest, FieldThatDoesNotSayWhichMapIsRefused) {
  WriteRisingFields();
  const ArmModels& rx = testing::Reference().models[0];
  io::ArtifactWriter writer(arm_dir("rx130b") / "reward", io::kRewardFieldKind, true);
  io::WriteRewardFieldFiles(writer.PathFor(io::kRewardFieldFile).parent_path(),
                            RisingField(rx.map.num_neurons()));
  writer.manifest().metrics = {{"format", io::kRewardFieldFormat}};
  writer.Commit();
  EXPECT_THAT(LoadError(models(), RewardSource::kLearnt),
              HasSubstr("arm rx130b: reward field " + (arm_dir("rx130b") / "reward").string() +
                        ": metrics.space_map_manifest_sha256 missing"));
}

TEST(RewardSource, NamesRoundTripAndUnknownOnesAreListed) {
  for (const RewardSource s : {RewardSource::kDefault, RewardSource::kLearnt}) {
    EXPECT_EQ(RewardSourceFromString(ToString(s)), s);
  }
  try {
    RewardSourceFromString("learned");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("'learned'"));
    EXPECT_THAT(e.what(), HasSubstr("known: default, learnt"));
  }
}

}  // namespace
}  // namespace bodyspace::plan
