#include "plan/reward_learning.h"

#include <gtest/gtest.h>

#include "tests/plan/layout.h"
#include "tests/plan/plan_fixture.h"

namespace bodyspace::plan {
namespace {

using testing::Reference;

// Each arm's default field turned over: it prefers the far side of the cell, and sends both
// arms into each other's way.
std::vector<ArmModels> FarSideFirst(const std::vector<ArmModels>& models) {
  std::vector<ArmModels> out = models;
  for (ArmModels& m : out) {
    const Eigen::VectorXd r = m.reward.values();
    m.reward = learn::RewardField((r.maxCoeff() + r.minCoeff() - r.array()).matrix());
  }
  return out;
}

double Makespan(const std::vector<ArmModels>& models, const io::Scene& scene) {
  const PlanningSpace space(Reference().cell, models);
  const VerifiedPlan v = PlanAndVerify(space, scene, RewardLearningOptions{}.planning);
  EXPECT_TRUE(v.verified) << v.BriefReport();
  return v.verified ? v.verification.report.makespan : 0.0;
}

TEST(RewardLearning, OptionsAreChecked) {
  RewardLearningOptions o;
  std::string error;
  EXPECT_TRUE(o.IsValid(&error)) << error;
  o.episodes = 0;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("episodes"), std::string::npos);
  o = {};
  o.kinds = {datasets::LayoutKind::kRandom};
  EXPECT_FALSE(o.IsValid(&error));
  o = {};
  o.learning.exploration = -1.0;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_EQ(error.rfind("learning.exploration", 0), 0u) << error;
  const RewardLearningResult r = LearnRewardFields(Reference().cell, Reference().models, o);
  EXPECT_EQ(r.status, RewardLearningStatus::kInvalidOptions);
}

// The fixed episode: one scattered layout, learnt from again and again, starting from a field
// that makes the cell slow on it.
TEST(RewardLearning, LearningOnOneLayoutShortensItsMakespan) {
  const auto& f = Reference();
  const std::vector<ArmModels> start = FarSideFirst(f.models);
  RewardLearningOptions o;
  o.kinds = {datasets::LayoutKind::kScattered};
  o.layouts = 1;
  o.first_seed = 2;
  o.episodes = 24;
  o.learning.exploration = 1.0;
  o.learning.learning_rate = 1.0;
  o.show_progress = false;
  const RewardLearningResult r = LearnRewardFields(f.cell, start, o);
  ASSERT_EQ(r.status, RewardLearningStatus::kSuccess) << r.message;
  ASSERT_EQ(r.fields.size(), f.models.size());
  ASSERT_EQ(r.episodes.size(), 24u);
  const io::Scene scene =
      testing::Layout(f.cell, datasets::LayoutKind::kScattered, r.episodes[0].seed);
  std::vector<ArmModels> learnt = start;
  for (std::size_t a = 0; a < learnt.size(); ++a) learnt[a].reward = r.fields[a];
  const double before = Makespan(start, scene), after = Makespan(learnt, scene);
  std::cerr << "makespan with the start field " << before << " s, learnt " << after
            << " s, default " << r.episodes[0].default_makespan << " s\n";
  EXPECT_DOUBLE_EQ(r.episodes[0].learnt_makespan, before);  // the curve starts at the start
  EXPECT_LT(after, 0.97 * before);
  for (const RewardEpisode& e : r.episodes) EXPECT_EQ(e.seed, r.episodes[0].seed);
}

TEST(RewardLearning, DeterministicForASeed) {
  const auto& f = Reference();
  RewardLearningOptions o;
  o.episodes = 2;
  o.show_progress = false;
  const RewardLearningResult a = LearnRewardFields(f.cell, f.models, o);
  const RewardLearningResult b = LearnRewardFields(f.cell, f.models, o);
  ASSERT_EQ(a.status, RewardLearningStatus::kSuccess) << a.message;
  for (std::size_t k = 0; k < a.fields.size(); ++k)
    EXPECT_EQ(a.fields[k].values(), b.fields[k].values());
  for (std::size_t e = 0; e < a.episodes.size(); ++e)
    EXPECT_EQ(a.episodes[e].ToJson(), b.episodes[e].ToJson());
  // Kinds in turn, seeds from first_seed.
  EXPECT_EQ(a.episodes[0].kind, "scattered");
  EXPECT_EQ(a.episodes[1].kind, "redundant");
  EXPECT_EQ(a.episodes[0].seed, o.first_seed);
}

TEST(RewardLearning, AnAssemblyCostsMoreThanAnyTimeSaved) {
  RewardLearningOptions o;
  VerifiedPlan fast, slow, failed;
  fast.verified = slow.verified = true;
  fast.verification.report.makespan = 20.0;
  fast.verification.report.assemblies_completed = 1;
  fast.verification.report.parts_inserted = 3;
  slow.verification.report.makespan = 60.0;
  slow.verification.report.assemblies_completed = 2;
  slow.verification.report.parts_inserted = 6;
  EXPECT_LT(EpisodeCost(slow, o), EpisodeCost(fast, o));
  EXPECT_GT(EpisodeCost(failed, o), EpisodeCost(fast, o));
}

}  // namespace
}  // namespace bodyspace::plan
