#include "hw/simulated_arm_driver.h"

#include <gtest/gtest.h>

namespace bodyspace::hw {
namespace {

const Cell& ReferenceCell() {
  static const Cell cell = Cell::Load();
  return cell;
}

TEST(SimulatedArmDriverTest, FollowsThePointsAtTheSpeedLimit) {
  const Arm& arm = ReferenceCell().arm("tx90l");
  SimulatedArmDriver driver(arm);
  JointState s;
  EXPECT_EQ(driver.ReadJointState(&s).status, DriverStatus::kNotConnected);
  ASSERT_TRUE(driver.Connect().ok());
  TrajectoryPoint p;
  p.q = arm.home();
  p.q[0] += 0.2;
  p.velocity = 0.1;
  p.duration = 0.0;  // as fast as allowed: 0.2 rad at 10 % of j1's limit
  ASSERT_TRUE(driver.StreamTrajectory({p}).ok());
  const double expected = 0.2 / (0.1 * arm.model.max_velocity()[0]);
  while (std::abs(s.q[0] - p.q[0]) > 1e-9) ASSERT_TRUE(driver.ReadJointState(&s).ok());
  EXPECT_NEAR(s.time, expected, 0.005);
  EXPECT_TRUE(driver.SetGripper(true).ok());
  EXPECT_TRUE(driver.gripper_closed());
}

TEST(SimulatedArmDriverTest, RefusesPointsBeyondTheJointLimits) {
  const Arm& arm = ReferenceCell().arm("rx130b");
  SimulatedArmDriver driver(arm);
  ASSERT_TRUE(driver.Connect().ok());
  TrajectoryPoint p;
  p.q = arm.home();
  p.q[2] = arm.model.upper()[2] + 0.1;
  const DriverResult r = driver.StreamTrajectory({p});
  EXPECT_EQ(r.status, DriverStatus::kPointRefused);
  EXPECT_NE(r.message.find("j3"), std::string::npos);
}

}  // namespace
}  // namespace bodyspace::hw
