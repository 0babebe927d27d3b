#include "learn/space_training.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "io/error.h"
#include "learn/space_synthetic.h"

namespace bodyspace::learn {
namespace {

using ::testing::HasSubstr;

SpaceTrainingOptions Quiet() {
  SpaceTrainingOptions o;
  o.show_progress = false;
  return o;
}

Points3 Babble(int n, unsigned seed = 1) {
  SyntheticBabbleOptions b;
  b.num_points = n;
  b.seed = seed;
  return SyntheticBabble(b);
}

TEST(SpaceTrainingTest, LearnsAMapOfTheLayer) {
  Points3 points = Babble(6000);
  // A stretch above the layer, which the height cut must drop.
  points.block(0, 2, 500, 1).array() += 0.3;
  SpaceTrainingOptions o = Quiet();
  std::vector<GrowthSnapshot> growth;
  SpaceMap map;
  const SpaceTrainingSummary s = RunSpaceTraining(o, points, &map, &growth);
  ASSERT_TRUE(s.IsUsable()) << s.message;
  EXPECT_EQ(s.input_points, 6000);
  EXPECT_EQ(s.layer_points, 5500);
  EXPECT_EQ(s.training_points + s.holdout_points, s.layer_points);
  EXPECT_NEAR(static_cast<double>(s.holdout_points) / s.layer_points, 0.1, 0.02);
  // Interpolated signals along the movements.
  EXPECT_GT(s.signals_per_epoch, s.training_points);
  EXPECT_GE(s.signals, o.min_signals);
  EXPECT_EQ(map.num_neurons(), s.training_metrics.neurons);
  EXPECT_LE(map.Bounds().max().z(), o.max_height);
  // Snapshots at the requested signal counts, growing.
  ASSERT_EQ(growth.size(), o.snapshot_signals.size());
  for (size_t k = 0; k < growth.size(); ++k) {
    EXPECT_EQ(growth[k].signals, o.snapshot_signals[k]);
    if (k > 0) {
      EXPECT_GE(growth[k].map.num_neurons(), growth[k - 1].map.num_neurons());
    }
  }
  // The manifest metrics carry the format tag and the headline numbers.
  const nlohmann::json m = s.MetricsJson();
  EXPECT_EQ(m["format"], "bodyspace.space-map/1");
  EXPECT_EQ(m["neurons"], map.num_neurons());
  EXPECT_GT(m["coverage_p95_m"].get<double>(), 0.0);
  EXPECT_THAT(s.BriefReport(), HasSubstr("neurons"));
  EXPECT_THAT(s.FullReport(), HasSubstr("held-out points"));
}

TEST(SpaceTrainingTest, DeterministicForASeed) {
  const Points3 points = Babble(3000, 2);
  SpaceTrainingOptions o = Quiet();
  o.gng.seed = 11;
  SpaceMap a, b;
  RunSpaceTraining(o, points, &a);
  RunSpaceTraining(o, points, &b);
  EXPECT_EQ(a.weights(), b.weights());
  ASSERT_EQ(a.num_edges(), b.num_edges());
  for (int k = 0; k < a.num_edges(); ++k) {
    EXPECT_EQ(a.edges()[k].a, b.edges()[k].a);
    EXPECT_EQ(a.edges()[k].b, b.edges()[k].b);
  }
}

TEST(SpaceTrainingTest, FritzkeStrategyReachesItsSize) {
  const Points3 points = Babble(4000, 3);
  SpaceTrainingOptions o = Quiet();
  o.gng.strategy = GngStrategy::kFritzke;
  o.gng.fritzke.max_neurons = 120;
  SpaceMap map;
  const SpaceTrainingSummary s = RunSpaceTraining(o, points, &map);
  ASSERT_TRUE(s.IsUsable()) << s.message;
  EXPECT_EQ(s.order, SignalOrder::kShuffled);
  EXPECT_EQ(map.num_neurons(), 120);
  EXPECT_GE(s.signals, static_cast<std::int64_t>(1.2 * 100 * 120));
}

TEST(SpaceTrainingTest, BrokenInputsFailWithAClearMessage) {
  SpaceMap map;
  // No points at all.
  SpaceTrainingSummary s = RunSpaceTraining(Quiet(), Points3(0, 3), &map);
  EXPECT_EQ(s.status, SpaceTrainingStatus::kNoData);
  EXPECT_THAT(s.message, HasSubstr("0 of 0 points"));
  // Everything above the layer.
  Points3 high = Babble(100);
  high.col(2).array() += 1.0;
  s = RunSpaceTraining(Quiet(), high, &map);
  EXPECT_EQ(s.status, SpaceTrainingStatus::kNoData);
  EXPECT_THAT(s.BriefReport(), HasSubstr("0.150 m above the tray"));
  // A NaN point is bad data: an Error naming it.
  Points3 nan = Babble(100);
  nan(42, 1) = std::nan("");
  try {
    RunSpaceTraining(Quiet(), nan, &map);
    FAIL() << "expected an Error";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("point 42 is NaN"));
  }
  // Invalid options come back in the summary, naming the field.
  SpaceTrainingOptions o = Quiet();
  o.holdout_fraction = 0.9;
  s = RunSpaceTraining(o, Babble(100), &map);
  EXPECT_EQ(s.status, SpaceTrainingStatus::kInvalidOptions);
  EXPECT_THAT(s.message, HasSubstr("holdout_fraction = 0.9"));
  o = Quiet();
  o.gng.paper.e_w = 2.0;
  s = RunSpaceTraining(o, Babble(100), &map);
  EXPECT_THAT(s.message, HasSubstr("paper.e_w"));
}

}  // namespace
}  // namespace bodyspace::learn
