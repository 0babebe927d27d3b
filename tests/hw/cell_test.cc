#include "hw/cell.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <random>

#include "hw/geometry.h"
#include "hw/reachability.h"
#include "io/error.h"
#include "tests/hw/hw_test_util.h"

namespace bodyspace::hw {
namespace {

using testing::Deg;
using ::testing::HasSubstr;
using testing::ReferenceUrdf;

const Cell& Reference() {
  static const Cell cell = Cell::Load(io::ReferenceCellPath());
  return cell;
}

TEST(ReferenceCell, LoadsBothArmsWithTheirBases) {
  const Cell& cell = Reference();
  ASSERT_EQ(cell.arms().size(), 2u);
  EXPECT_EQ(cell.arms()[0].name(), "rx130b");
  EXPECT_EQ(cell.arms()[1].name(), "tx90l");
  EXPECT_EQ(cell.ArmIndex("tx90l"), 1);
  EXPECT_EQ(cell.ArmIndex("ur5"), -1);
  EXPECT_THAT([&] { cell.arm("ur5"); },
              ::testing::ThrowsMessage<Error>(HasSubstr("no arm named 'ur5'")));
  EXPECT_TRUE(cell.arm("rx130b").world_from_base.translation().isApprox(
      Eigen::Vector3d(-0.548, -0.912, -0.349)));
  EXPECT_TRUE(cell.arm("tx90l").world_from_base.translation().isApprox(
      Eigen::Vector3d(-0.568, 0.673, -0.341)));
  EXPECT_EQ(cell.arm("tx90l").model.name(), "tx90l");
  EXPECT_EQ(cell.arm("rx130b").model.name(), "rx130b");
  // The tray of cell.md.
  EXPECT_TRUE(cell.tray().min_xy.isApprox(Eigen::Vector2d(-0.20, -0.30)));
  EXPECT_TRUE(cell.tray().max_xy.isApprox(Eigen::Vector2d(0.50, 0.50)));
  EXPECT_DOUBLE_EQ(cell.tray().max_height, 0.35);
  for (const Arm& arm : cell.arms()) {
    EXPECT_TRUE(arm.tray.min_xy.isApprox(cell.tray().min_xy));
  }
}

TEST(ReferenceCell, WorkingRangesAreThoseOfCellMd) {
  Joints tx_lo, tx_hi, rx_lo, rx_hi;
  tx_lo << -100, -40, 0, -90, 0, -180;
  tx_hi << 10, 120, 145, 90, 140, 180;
  rx_lo << 0, -40, 0, -90, 0, -180;
  rx_hi << 110, 120, 142.5, 90, 120, 180;
  const Arm& tx = Reference().arm("tx90l");
  const Arm& rx = Reference().arm("rx130b");
  for (int i = 0; i < 6; ++i) {
    EXPECT_NEAR(tx.work_lower()[i], Deg(tx_lo[i]), 1e-12);
    EXPECT_NEAR(tx.work_upper()[i], Deg(tx_hi[i]), 1e-12);
    EXPECT_NEAR(rx.work_lower()[i], Deg(rx_lo[i]), 1e-12);
    EXPECT_NEAR(rx.work_upper()[i], Deg(rx_hi[i]), 1e-12);
  }
  for (const Arm& arm : Reference().arms()) {
    EXPECT_TRUE(arm.model.WithinLimits(arm.work_lower()));
    EXPECT_TRUE(arm.model.WithinLimits(arm.work_upper()));
  }
}

TEST(ReferenceCell, HomePosesWaitBesideTheTrayOnTheArmsOwnSide) {
  const Cell& cell = Reference();
  for (const Arm& arm : cell.arms()) {
    SCOPED_TRACE(arm.name());
    const Joints& home = arm.home();
    // Strictly inside the working range (with a margin of a degree).
    EXPECT_TRUE(((home.array() > arm.work_lower().array() + Deg(1)) &&
                 (home.array() < arm.work_upper().array() - Deg(1)))
                    .all());
    const RobotModel::EndPoints e = arm.EndPointsInWorld(home);
    // Beside the tray (out of the other arm's way), 0.30 m up, on the arm's own side.
    EXPECT_GT(e.tcp.x(), cell.tray().min_xy.x());
    EXPECT_LT(e.tcp.x(), cell.tray().max_xy.x());
    EXPECT_NEAR(e.tcp.z(), 0.30, 0.01);
    EXPECT_LT(e.tcp.z(), cell.tray().max_height);
    if (arm.name() == "rx130b") {
      EXPECT_LT(e.tcp.y(), cell.tray().min_xy.y() - 0.2);
    } else {
      EXPECT_GT(e.tcp.y(), cell.tray().max_xy.y() + 0.1);
    }
    // Gripper pointing down.
    EXPECT_LT(std::acos(-e.tool_axis.z()), Deg(0.1));
    // Clear of the table and of itself.
    EXPECT_GT(TableClearance(arm, home), 0.2);
    const std::vector<Capsule> capsules = arm.CapsulesInWorld(home);
    for (int i = 0; i < static_cast<int>(capsules.size()); ++i) {
      for (int j = i + 1; j < static_cast<int>(capsules.size()); ++j) {
        if (!arm.model.AdjacentCapsules(i, j)) {
          EXPECT_GT(CapsuleDistance(capsules[i], capsules[j]), 0.0) << i << " " << j;
        }
      }
    }
    // The home is what the top-down IK finds for its own TCP.
    const TopDownIkResult ik = SolveTopDownIk(arm, e.tcp);
    ASSERT_TRUE(ik.success) << TopDownIkStatusName(ik.status);
    EXPECT_LT((ik.q.head<5>() - home.head<5>()).norm(), 1e-3);
  }
}

// An arm waiting at home must never be in the way of the other: the planner serialises by
// making one arm wait there, and an arm at home over the tray (the first homes) was hit by the
// other's wrist reaching the far side. Every top-down pose of one arm over the tray, from the
// tray surface up to above the approach height, keeps 0.15 m from the other at home.
TEST(ReferenceCell, AnArmAtHomeIsClearOfTheOthersTopDownPosesOverTheTray) {
  const Cell& cell = Reference();
  const io::TrayDescription& tray = cell.tray();
  for (const Arm& mover : cell.arms()) {
    for (const Arm& idle : cell.arms()) {
      if (&mover == &idle) continue;
      SCOPED_TRACE(mover.name() + " moving, " + idle.name() + " at home");
      const std::vector<Capsule> waiting = idle.CapsulesInWorld(idle.home());
      double closest = std::numeric_limits<double>::infinity();
      int poses = 0;
      for (double x = tray.min_xy.x(); x <= tray.max_xy.x() + 1e-9; x += 0.05) {
        for (double y = tray.min_xy.y(); y <= tray.max_xy.y() + 1e-9; y += 0.05) {
          for (double z : {0.02, 0.10, 0.20, 0.30}) {
            const TopDownIkResult ik = SolveTopDownIk(mover, Eigen::Vector3d(x, y, z));
            if (!ik.success) continue;
            ++poses;
            for (const Capsule& a : mover.CapsulesInWorld(ik.q)) {
              for (const Capsule& b : waiting) closest = std::min(closest, CapsuleDistance(a, b));
            }
          }
        }
      }
      EXPECT_GT(poses, 200);
      EXPECT_GT(closest, 0.15);
    }
  }
}

TEST(ReferenceCell, WorldFramePointsMatchTheBaseFrameKinematics) {
  const Arm& arm = Reference().arm("tx90l");
  std::mt19937_64 rng(31);
  for (int n = 0; n < 50; ++n) {
    const Joints q = testing::RandomJoints(arm.work_lower(), arm.work_upper(), &rng);
    const Eigen::Isometry3d tcp = arm.world_from_base * arm.model.BaseFromTcp(q);
    EXPECT_LT((arm.TcpInWorld(q) - tcp.translation()).norm(), 1e-12);
    EXPECT_LT((arm.ToolAxisInWorld(q) - tcp.linear().col(2)).norm(), 1e-12);
    EXPECT_LT(
        (arm.FlangeInWorld(q) - arm.world_from_base * arm.model.BaseFromFlange(q).translation())
            .norm(),
        1e-12);
    EXPECT_TRUE(arm.WithinWorkingRange(q));
  }
  Joints outside = arm.home();
  outside[0] = Deg(20);  // the TX90L's j1 works in -100 .. 10 deg
  EXPECT_FALSE(arm.WithinWorkingRange(outside));
  EXPECT_TRUE(arm.model.WithinLimits(outside));
}

// ---- Cells written by the test ----

nlohmann::json ArmJson(const std::string& name, const std::string& urdf,
                       const Eigen::Vector3d& base, double yaw, const Arm& like) {
  const auto vec = [](const auto& v) {
    nlohmann::json a = nlohmann::json::array();
    for (int i = 0; i < v.size(); ++i) a.push_back(v[i]);
    return a;
  };
  return {
      {"name", name},
      {"urdf", urdf},
      {"base", {{"position", vec(base)}, {"yaw", yaw}}},
      {"home", vec(like.home())},
      {"working_range", {{"lower", vec(like.work_lower())}, {"upper", vec(like.work_upper())}}}};
}

nlohmann::json CellJson(const nlohmann::json& arms) {
  return {{"format", "bodyspace.cell/1"},
          {"name", "test-cell"},
          {"arms", arms},
          {"tray", {{"min_xy", {-0.2, -0.3}}, {"max_xy", {0.5, 0.5}}, {"max_height", 0.35}}}};
}

TEST(Cell, ThreeArmCellLoadsAndEveryArmWorks) {
  testing::TempDir dir;
  // The third arm's URDF sits next to the cell file and is named relative to it.
  testing::WriteText(dir / "tx90l_copy.urdf", testing::ReadText(ReferenceUrdf("tx90l")));
  const Arm& rx = Reference().arm("rx130b");
  const Arm& tx = Reference().arm("tx90l");
  const nlohmann::json arms = nlohmann::json::array(
      {ArmJson("rx130b", ReferenceUrdf("rx130b"), Eigen::Vector3d(-0.548, -0.912, -0.349), 0.0, rx),
       ArmJson("tx90l", ReferenceUrdf("tx90l"), Eigen::Vector3d(-0.568, 0.673, -0.341), 0.0, tx),
       // Facing the tray from the +x side, turned by -90 deg.
       ArmJson("tx90l_east", "tx90l_copy.urdf", Eigen::Vector3d(0.868, 0.673, -0.341), -M_PI / 2,
               tx)});
  testing::WriteText(dir / "cell.json", CellJson(arms).dump(2));

  const Cell cell = Cell::Load(dir / "cell.json");
  ASSERT_EQ(cell.arms().size(), 3u);
  EXPECT_EQ(cell.arms()[2].name(), "tx90l_east");
  std::mt19937_64 rng(32);
  for (const Arm& arm : cell.arms()) {
    SCOPED_TRACE(arm.name());
    // Its own base pose: the home TCP is the base-frame TCP carried into the world.
    const Eigen::Vector3d tcp = arm.TcpInWorld(arm.home());
    EXPECT_LT((tcp - arm.world_from_base * arm.model.BaseFromTcp(arm.home()).translation()).norm(),
              1e-12);
    EXPECT_LT(std::abs(arm.ToolAxisInWorld(arm.home()).z() + 1.0), 1e-6);
    EXPECT_EQ(arm.CapsulesInWorld(arm.home()).size(), arm.model.capsules().size());
    EXPECT_GT(TableClearance(arm, arm.home()), 0.0);
    // Reachability works in each arm's own frame.
    const TopDownIkResult ik = SolveTopDownIk(arm, tcp);
    EXPECT_TRUE(ik.success) << TopDownIkStatusName(ik.status);
    EXPECT_LT((arm.TcpInWorld(ik.q) - tcp).norm(), 1e-4);
  }
  // The third arm stands where the cell put it: its home TCP is east of the others'.
  EXPECT_GT(cell.arm("tx90l_east").TcpInWorld(tx.home()).x(), 0.4);
  EXPECT_NEAR(cell.arm("tx90l_east").TcpInWorld(tx.home()).y(), -0.045, 1e-3);
}

TEST(Cell, WorkingRangeBeyondTheUrdfLimitsIsRejected) {
  testing::TempDir dir;
  const Arm& rx = Reference().arm("rx130b");
  nlohmann::json arm = ArmJson("rx130b", ReferenceUrdf("rx130b"), Eigen::Vector3d::Zero(), 0.0, rx);
  arm["working_range"]["upper"][0] = 3.0;  // the URDF allows 160 deg = 2.79 rad
  testing::WriteText(dir / "cell.json", CellJson(nlohmann::json::array({arm})).dump());
  EXPECT_THAT([&] { Cell::Load(dir / "cell.json"); },
              ::testing::ThrowsMessage<Error>(::testing::AllOf(
                  HasSubstr(dir / "cell.json"), HasSubstr("arm 'rx130b'"),
                  HasSubstr("working_range.upper of j1"), HasSubstr("above the URDF limit"))));
}

TEST(Cell, BrokenUrdfNamesTheUrdfFile) {
  testing::TempDir dir;
  std::string text = testing::ReadText(ReferenceUrdf("tx90l"));
  const std::string from = "<joint name=\"j2\" type=\"revolute\">";
  text.replace(text.find(from), from.size(), "<joint name=\"j2\" type=\"prismatic\">");
  testing::WriteText(dir / "broken.urdf", text);
  const Arm& tx = Reference().arm("tx90l");
  testing::WriteText(dir / "cell.json",
                     CellJson(nlohmann::json::array({ArmJson("tx90l", "broken.urdf",
                                                             Eigen::Vector3d::Zero(), 0.0, tx)}))
                         .dump());
  EXPECT_THAT([&] { Cell::Load(dir / "cell.json"); },
              ::testing::ThrowsMessage<Error>(::testing::AllOf(
                  HasSubstr("broken.urdf"), HasSubstr("joint 'j2' is prismatic"))));
}

}  // namespace
}  // namespace bodyspace::hw
