#include "plan/motion_checker.h"

#include <gtest/gtest.h>

#include <cmath>

#include "tests/plan/plan_fixture.h"

namespace bodyspace::plan {
namespace {

TEST(MotionChecker, ClearanceFollowsTheLearntDistalPointsInTime) {
  const auto& f = testing::Reference();
  const hw::Arm& rx = f.cell.arm("rx130b");
  const hw::Arm& tx = f.cell.arm("tx90l");
  BodyEvaluator rx_body(f.models[0].body), tx_body(f.models[1].body);
  MotionChecker checker;
  const PredictedMotion still_rx = checker.Predict(rx_body, {0.0, 2.0}, {rx.home(), rx.home()});
  const PredictedMotion still_tx = checker.Predict(tx_body, {0.0, 2.0}, {tx.home(), tx.home()});
  EXPECT_NEAR(still_rx.duration(), 2.0, checker.options().time_step);
  // At home the arms stand apart (the homes lie over their own sides of the tray).
  const double apart = checker.Clearance(still_rx, 0.0, still_tx, 0.0);
  EXPECT_GT(apart, checker.options().threshold);
  // The learnt flange is close to the true one (the model is millimetres off).
  EXPECT_LT((still_rx.flange.front() - rx.FlangeInWorld(rx.home())).norm(), 0.02);
  // A motion against itself at the same time is at distance 0, shifted apart in time it is not
  // compared at all.
  EXPECT_NEAR(checker.Clearance(still_rx, 0.0, still_rx, 0.0), 0.0, 1e-12);
  EXPECT_TRUE(std::isinf(checker.Clearance(still_rx, 0.0, still_rx, 5.0)));
  EXPECT_TRUE(checker.Collides(still_rx, 0.0, still_rx, 1.0));
  MotionCheckOptions bad;
  bad.threshold = -0.1;
  std::string error;
  EXPECT_FALSE(bad.IsValid(&error));
  EXPECT_NE(error.find("threshold"), std::string::npos);
}

}  // namespace
}  // namespace bodyspace::plan
