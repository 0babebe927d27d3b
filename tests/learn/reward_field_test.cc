#include "learn/reward_field.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>

#include "io/error.h"
#include "learn/space_figures.h"
#include "space_test_maps.h"

namespace bodyspace::learn {
namespace {

TEST(RewardFieldTest, SumsToOneAndPeaksAtTheArmsSide) {
  const SpaceMap& tx = testing::TxMap();
  const SpaceMap& rx = testing::RxMap();
  const RewardField rtx = RewardField::Default(tx, testing::kTxRobotY);
  const RewardField rrx = RewardField::Default(rx, testing::kRxRobotY);
  EXPECT_NEAR(rtx.Sum(), 1.0, 1e-12);
  EXPECT_NEAR(rrx.Sum(), 1.0, 1e-12);
  // TX stands at +y: its best neuron is its map's highest-y one; RX's the lowest.
  EXPECT_NEAR(tx.weights()(rtx.BestNeuron(), 1), tx.weights().col(1).maxCoeff(), 1e-12);
  EXPECT_NEAR(rx.weights()(rrx.BestNeuron(), 1), rx.weights().col(1).minCoeff(), 1e-12);
  // Monotone in the distance along y to the robot.
  for (int i = 0; i < tx.num_neurons(); ++i) {
    for (int j = 0; j < tx.num_neurons(); j += 7) {
      if (tx.weights()(i, 1) > tx.weights()(j, 1) + 1e-9) {
        EXPECT_GT(rtx[i], rtx[j]);
      }
    }
  }
  // In the shared band each arm prefers the place on its own side.
  const Eigen::Vector3d near_tx(0.1, 0.22, 0.05), near_rx(0.1, 0.05, 0.05);
  EXPECT_GT(rtx.At(tx, near_tx), rtx.At(tx, near_rx));
  EXPECT_GT(rrx.At(rx, near_rx), rrx.At(rx, near_tx));
}

TEST(RewardFieldTest, MatchesThePapersFormula) {
  Points3 w(3, 3);
  w << 0, 0.0, 0, 0, 0.25, 0, 0, 0.5, 0;
  const SpaceMap map(w, {{0, 1, 0}, {1, 2, 0}});
  RewardOptions o;
  o.sigma_r = 0.25;
  o.r_c = 1.0;
  const RewardField r = RewardField::Default(map, 0.5, o);
  const double raw[3] = {std::exp(-2.0) + 1.0, std::exp(-0.5) + 1.0, 2.0};
  const double z = raw[0] + raw[1] + raw[2];
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(r[i], raw[i] / z, 1e-12);
}

TEST(RewardFieldTest, RejectsBadInput) {
  std::string error;
  RewardOptions o;
  o.sigma_r = -1;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_THAT(error, ::testing::HasSubstr("sigma_r = -1"));
  EXPECT_THROW(RewardField(Eigen::VectorXd::Constant(3, -1.0)), Error);
  EXPECT_THROW(RewardField::Default(testing::TxMap(), std::nan("")), Error);
}

TEST(RewardFieldTest, FigureOfBothArms) {
  const std::string path =
      (std::filesystem::temp_directory_path() / ("reward_" + std::to_string(::getpid()) + ".png"))
          .string();
  std::vector<RewardCurve> curves = {
      {"TX90L", &testing::TxMap(), RewardField::Default(testing::TxMap(), testing::kTxRobotY),
       testing::kTxRobotY},
      {"RX130B", &testing::RxMap(), RewardField::Default(testing::RxMap(), testing::kRxRobotY),
       testing::kRxRobotY}};
  SaveRewardPng(curves, path);
  EXPECT_GT(std::filesystem::file_size(path), 1000u);
  std::filesystem::remove(path);
}

TEST(RewardFieldTest, FieldsSideBySideAndAFieldOfAnotherMapRefused) {
  const std::string path = (std::filesystem::temp_directory_path() /
                            ("bodyspace_reward_fields_" + std::to_string(::getpid()) + ".png"))
                               .string();
  const SpaceMap& tx = testing::TxMap();
  const RewardField d = RewardField::Default(tx, testing::kTxRobotY);
  Eigen::VectorXd learnt = d.values();
  learnt.head(10) *= 20.0;
  SaveRewardFieldsPng(tx, {{"default", d}, {"learnt", RewardField(learnt / learnt.sum())}}, "TX90L",
                      path);
  EXPECT_GT(std::filesystem::file_size(path), 1000u);
  std::filesystem::remove(path);
  const RewardField other = RewardField::Default(testing::RxMap(), testing::kRxRobotY);
  EXPECT_THROW(SaveRewardFieldsPng(tx, {{"default", d}, {"rx", other}}, "TX90L", path), Error);
  EXPECT_FALSE(std::filesystem::exists(path));
}

}  // namespace
}  // namespace bodyspace::learn
