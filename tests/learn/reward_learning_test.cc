#include "learn/reward_learning.h"

#include <gtest/gtest.h>

#include <cmath>

#include "io/error.h"
#include "space_test_maps.h"

namespace bodyspace::learn {
namespace {

const SpaceMap& Map() { return testing::TxMap(); }
RewardField Start() { return RewardField::Default(Map(), testing::kTxRobotY); }

TEST(RewardLearningTest, OptionsAreChecked) {
  RewardLearningOptions o;
  std::string error;
  EXPECT_TRUE(o.IsValid(&error)) << error;
  o.exploration = 0.0;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("exploration"), std::string::npos);
  o = {};
  o.floor = 1.0;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("floor"), std::string::npos);
  EXPECT_THROW(RewardLearner(Map(), Start(), o), Error);
}

TEST(RewardLearningTest, RefusesAFieldOfAnotherSize) {
  const RewardField wrong(Eigen::VectorXd::Ones(Map().num_neurons() + 3));
  try {
    RewardLearner learner(Map(), wrong, {});
    FAIL() << "a field of another map was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("neurons"), std::string::npos) << e.what();
  }
}

TEST(RewardLearningTest, ProbesAreAntitheticSmoothAndNormalised) {
  RewardLearner learner(Map(), Start(), {});
  const auto [plus, minus] = learner.Explore();
  EXPECT_NEAR(plus.Sum(), 1.0, 1e-12);
  EXPECT_NEAR(minus.Sum(), 1.0, 1e-12);
  // log(plus / start) = -log(minus / start) up to the normalisation constants.
  const Eigen::ArrayXd up = (plus.values().array() / Start().values().array()).log();
  const Eigen::ArrayXd down = (minus.values().array() / Start().values().array()).log();
  const Eigen::ArrayXd sum = up + down;
  EXPECT_LT(sum.maxCoeff() - sum.minCoeff(), 1e-9);
  // Smooth along the connections: neighbours differ by much less than the spread of the field.
  double edge_diff = 0.0;
  for (const SpaceEdge& e : Map().edges()) edge_diff += std::abs(up[e.a] - up[e.b]);
  edge_diff /= static_cast<double>(Map().edges().size());
  const double spread = std::sqrt((up - up.mean()).square().mean());
  EXPECT_LT(edge_diff, 0.5 * spread);
}

TEST(RewardLearningTest, DeterministicForASeed) {
  RewardLearningOptions o;
  o.seed = 42;
  RewardLearner a(Map(), Start(), o), b(Map(), Start(), o);
  const Eigen::VectorXd all = Eigen::VectorXd::Ones(Map().num_neurons());
  for (int k = 0; k < 3; ++k) {
    a.Explore();
    b.Explore();
    a.Learn(0.3, all);
    b.Learn(0.3, all);
  }
  EXPECT_EQ(a.field().values(), b.field().values());
  o.seed = 43;
  RewardLearner c(Map(), Start(), o);
  c.Explore();
  c.Learn(0.3, all);
  EXPECT_NE(a.field().values(), c.field().values());
}

TEST(RewardLearningTest, MovesTowardsTheBetterProbeOnlyWhereInvolved) {
  RewardLearner learner(Map(), Start(), {});
  const auto [plus, minus] = learner.Explore();
  // Only the first half of the neurons took part.
  Eigen::VectorXd w = Eigen::VectorXd::Zero(Map().num_neurons());
  w.head(Map().num_neurons() / 2).setOnes();
  learner.Learn(0.5, w);  // the + probe did better
  const Eigen::ArrayXd moved = (learner.field().values().array() / Start().values().array()).log();
  const Eigen::ArrayXd towards = (plus.values().array() / Start().values().array()).log();
  // Where involved the field moved the way of the + probe (up to a common normalisation).
  const Eigen::Index half = Map().num_neurons() / 2;
  const Eigen::ArrayXd a = moved.head(half) - moved.head(half).mean();
  const Eigen::ArrayXd b = towards.head(half) - towards.head(half).mean();
  EXPECT_GT((a * b).sum(), 0.5 * std::sqrt((a * a).sum() * (b * b).sum()));
  // Elsewhere only by the normalisation: a constant.
  const Eigen::ArrayXd rest = moved.tail(Map().num_neurons() - half);
  EXPECT_LT(rest.maxCoeff() - rest.minCoeff(), 1e-9);
  EXPECT_EQ(learner.updates(), 1);
  EXPECT_THROW(learner.Learn(0.5, w), Error);  // no probe pending
}

TEST(RewardLearningTest, StaysWithinItsBoundAndFloor) {
  RewardLearningOptions o;
  o.max_log_change = 0.5;
  o.floor = 0.2;
  o.learning_rate = 10.0;
  RewardLearner learner(Map(), Start(), o);
  const Eigen::VectorXd all = Eigen::VectorXd::Ones(Map().num_neurons());
  for (int k = 0; k < 20; ++k) {
    learner.Explore();
    learner.Learn(1.0, all);
  }
  const Eigen::ArrayXd r = learner.field().values().array();
  EXPECT_NEAR(r.sum(), 1.0, 1e-12);
  EXPECT_GE(r.minCoeff(), 0.2 / static_cast<double>(r.size()) / 1.5);
  // Ratios between neurons change by at most e^(2 x bound) (before the floor lifts some).
  const Eigen::ArrayXd ratio = r / Start().values().array();
  EXPECT_LE(ratio.maxCoeff() / ratio.minCoeff(), std::exp(2 * 0.5) * 1.0001);
}

TEST(RewardLearningTest, InvolvementPeaksAtThePlaces) {
  const ActivityField activity;
  Points3 places(2, 3);
  places.row(0) = Map().weight(0).transpose();
  places.row(1) = Map().weight(Map().num_neurons() - 1).transpose();
  const Eigen::VectorXd w = RewardLearner::InvolvementAt(Map(), activity, places);
  EXPECT_DOUBLE_EQ(w[0], 1.0);
  EXPECT_DOUBLE_EQ(w[Map().num_neurons() - 1], 1.0);
  EXPECT_GE(w.minCoeff(), 0.0);
  EXPECT_LE(w.maxCoeff(), 1.0);
  EXPECT_EQ(RewardLearner::InvolvementAt(Map(), activity, Points3(0, 3)).sum(), 0.0);
}

}  // namespace
}  // namespace bodyspace::learn
