// The engineered baseline's KDL chain against hw's true kinematics.
#include "plan/kdl_kinematics.h"

#include <gtest/gtest.h>

#include <kdl/chain.hpp>
#include <random>

#include "hw/cell.h"

namespace bodyspace::plan {
namespace {

TEST(KdlKinematics, ChainHasTheSixJointsOfTheUrdf) {
  const hw::Cell cell = hw::Cell::Load();
  for (const hw::Arm& arm : cell.arms()) {
    const KdlArm kdl(arm);
    EXPECT_EQ(kdl.chain().getNrOfJoints(), 6u) << arm.name();
  }
}

TEST(KdlKinematics, ForwardKinematicsMatchesHwOnAThousandConfigurations) {
  const hw::Cell cell = hw::Cell::Load();
  std::mt19937 rng(8);
  for (const hw::Arm& arm : cell.arms()) {
    const KdlArm kdl(arm);
    double worst_p = 0.0, worst_r = 0.0;
    for (int k = 0; k < 1000; ++k) {
      hw::Joints q;
      for (int i = 0; i < 6; ++i) {
        std::uniform_real_distribution<double> u(arm.model.lower()[i], arm.model.upper()[i]);
        q[i] = u(rng);
      }
      const Eigen::Isometry3d a = kdl.BaseFromTcp(q);
      const Eigen::Isometry3d b = arm.model.BaseFromTcp(q);
      worst_p = std::max(worst_p, (a.translation() - b.translation()).norm());
      worst_r = std::max(worst_r, (a.linear() - b.linear()).cwiseAbs().maxCoeff());
    }
    EXPECT_LT(worst_p, 1e-9) << arm.name() << ": TCP positions differ";
    EXPECT_LT(worst_r, 1e-9) << arm.name() << ": TCP orientations differ";
  }
}

TEST(KdlKinematics, TopDownIkReachesTrayPointsWithAVerticalToolAxis) {
  const hw::Cell cell = hw::Cell::Load();
  const hw::Arm& arm = cell.arm("rx130b");
  const KdlArm kdl(arm);
  int solved = 0;
  for (double x : {0.0, 0.15, 0.3}) {
    for (double y : {-0.2, -0.05, 0.1}) {
      const Eigen::Vector3d target(x, y, 0.08);
      const KdlIkResult r = kdl.SolveTopDown(target, arm.home());
      if (!r.ok()) continue;
      ++solved;
      // Judged with hw's kinematics, not KDL's.
      EXPECT_LT((arm.TcpInWorld(r.q) - target).norm(), 2e-5);
      EXPECT_LT((arm.ToolAxisInWorld(r.q) - Eigen::Vector3d(0, 0, -1)).norm(), 0.005);
      EXPECT_TRUE(arm.WithinWorkingRange(r.q));
    }
  }
  EXPECT_GE(solved, 7);  // the RX130B reaches most of its side of the tray
}

TEST(KdlKinematics, FarPointIsNotSolved) {
  const hw::Cell cell = hw::Cell::Load();
  const KdlArm kdl(cell.arm("tx90l"));
  const KdlIkResult r = kdl.SolveTopDown(Eigen::Vector3d(3.0, 3.0, 0.1));
  EXPECT_FALSE(r.ok());
  EXPECT_GT(r.position_error, 1.0);
}

TEST(KdlKinematics, OptionsAreValidated) {
  KdlIkOptions o;
  std::string error;
  EXPECT_TRUE(o.IsValid(&error));
  o.position_tolerance = 0.0;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("position_tolerance"), std::string::npos);
}

}  // namespace
}  // namespace bodyspace::plan
