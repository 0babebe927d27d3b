#include "hw/reachability.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <random>

#include "tests/hw/hw_test_util.h"

namespace bodyspace::hw {
namespace {

using testing::Deg;
using ::testing::HasSubstr;

const Cell& Reference() {
  static const Cell cell = Cell::Load(io::ReferenceCellPath());
  return cell;
}

// A configuration in the working range whose tool axis is vertical: j1..j3 uniform, then j4
// and j5 turn the tool straight down (the wrist is spherical), j6 uniform. False when j4 or j5
// would leave the working range.
bool RandomTopDownConfiguration(const Arm& arm, std::mt19937_64* rng, Joints* q) {
  *q = testing::RandomJoints(arm.work_lower(), arm.work_upper(), rng);
  RobotModel::Frames frames;
  arm.model.ForwardKinematics(*q, &frames);
  const Eigen::Vector3d down =
      (arm.world_from_base.linear() * frames[3].linear()).transpose() * Eigen::Vector3d(0, 0, -1);
  // link_3 -> tool: Rz(q4) Ry(q5) maps z to (cos q4 sin q5, sin q4 sin q5, cos q5).
  (*q)[3] = std::atan2(down.y(), down.x());
  (*q)[4] = std::atan2(std::hypot(down.x(), down.y()), down.z());
  return arm.WithinWorkingRange(*q);
}

class TopDownIkTest : public ::testing::TestWithParam<std::string> {
 protected:
  const Arm& arm() const { return Reference().arm(GetParam()); }
};

TEST_P(TopDownIkTest, SolvesTargetsFromRandomTopDownConfigurations) {
  std::mt19937_64 rng(41);
  int targets = 0, solved = 0;
  while (targets < 5000) {
    Joints truth;
    if (!RandomTopDownConfiguration(arm(), &rng, &truth)) continue;
    ASSERT_NEAR(arm().ToolAxisInWorld(truth).z(), -1.0, 1e-12);
    if (TableClearance(arm(), truth) < 0.0) continue;  // not a valid grasp pose
    ++targets;
    const Eigen::Vector3d target = arm().TcpInWorld(truth);
    const TopDownIkResult r = SolveTopDownIk(arm(), target);
    if (!r.success) continue;
    ++solved;
    // What success promises.
    ASSERT_LT((arm().TcpInWorld(r.q) - target).norm(), 1e-4);
    ASSERT_LT(std::acos(std::min(1.0, -arm().ToolAxisInWorld(r.q).z())), Deg(0.5));
    ASSERT_TRUE(arm().WithinWorkingRange(r.q));
    ASSERT_GE(TableClearance(arm(), r.q), 0.0);
    ASSERT_EQ(r.status, TopDownIkStatus::kSolved);
  }
  EXPECT_GE(solved, 0.999 * targets) << solved << " of " << targets;
}

TEST_P(TopDownIkTest, SolvesEveryGraspHeightOverItsSideOfTheTray) {
  // A grid over the near half of the arm's own side of the tray, at fuse-grasp and carrying
  // heights: all of it lies well inside the arm's top-down reach.
  const bool rx = GetParam() == "rx130b";
  int n = 0;
  for (double x = -0.15; x <= 0.15 + 1e-9; x += 0.05) {
    for (double y = rx ? -0.25 : 0.10; y <= (rx ? -0.05 : 0.45) + 1e-9; y += 0.05) {
      for (double z : {0.03, 0.08, 0.15, 0.30}) {
        const TopDownIkResult r = SolveTopDownIk(arm(), Eigen::Vector3d(x, y, z));
        EXPECT_TRUE(r.success) << x << " " << y << " " << z << ": "
                               << TopDownIkStatusName(r.status);
        ++n;
      }
    }
  }
  EXPECT_GT(n, 100);
}

TEST_P(TopDownIkTest, RejectsPointsOutOfReachWithoutIterating) {
  const Eigen::Vector3d base = arm().world_from_base.translation();
  const TopDownIkResult far = SolveTopDownIk(arm(), base + Eigen::Vector3d(2.0, 1.0, 0.5));
  EXPECT_FALSE(far.success);
  EXPECT_EQ(far.status, TopDownIkStatus::kOutOfReach);
  EXPECT_EQ(far.iterations, 0);
  // Beyond the stretched arm: the wrist cannot reach, but the quick bound may not say so
  // (it is loose by the tool length); the solver must still fail.
  const RobotModel::ReachGeometry& reach = arm().model.reach_geometry();
  const Eigen::Vector3d shoulder = arm().world_from_base * reach.shoulder_centre;
  const double just_beyond = reach.max_shoulder_to_wrist + 0.10;
  const TopDownIkResult beyond =
      SolveTopDownIk(arm(), shoulder + Eigen::Vector3d(just_beyond, 0, -reach.wrist_to_tcp));
  EXPECT_FALSE(beyond.success);
  EXPECT_NE(beyond.status, TopDownIkStatus::kSolved);
}

TEST_P(TopDownIkTest, RejectsPointsReachableOnlyOutsideTheWorkingRange) {
  // Behind the arm: j1 would have to turn 180 deg from the tray, outside the working range
  // but inside the URDF limits (the TX90L's j1 is +-180 deg, the RX130B's +-160 deg).
  const Eigen::Isometry3d& world_from_base = arm().world_from_base;
  const double j1 = 0.5 * (arm().work_lower()[0] + arm().work_upper()[0]) + Deg(150);
  const Eigen::Vector3d in_base(0.8 * std::cos(j1), 0.8 * std::sin(j1), 0.4);
  const Eigen::Vector3d target = world_from_base * in_base;
  const TopDownIkResult in_range = SolveTopDownIk(arm(), target);
  EXPECT_FALSE(in_range.success);
  EXPECT_EQ(in_range.status, TopDownIkStatus::kNotConverged);
  EXPECT_TRUE(arm().WithinWorkingRange(in_range.q));  // the best attempt stays in range
  TopDownIkOptions urdf_limits;
  urdf_limits.use_working_range = false;
  const TopDownIkResult anywhere = SolveTopDownIk(arm(), target, urdf_limits);
  ASSERT_TRUE(anywhere.success) << TopDownIkStatusName(anywhere.status);
  EXPECT_FALSE(arm().WithinWorkingRange(anywhere.q));
  EXPECT_TRUE(arm().model.WithinLimits(anywhere.q));
}

TEST_P(TopDownIkTest, RejectsSolutionsInsideTheTable) {
  // Below the tray surface over its middle: the arm reaches it, but only through the table.
  const Eigen::Vector3d target(0.15, GetParam() == "rx130b" ? -0.1 : 0.3, -0.05);
  const TopDownIkResult r = SolveTopDownIk(arm(), target);
  EXPECT_FALSE(r.success);
  EXPECT_EQ(r.status, TopDownIkStatus::kOnlyInTable);
  TopDownIkOptions no_table;
  no_table.check_table = false;
  const TopDownIkResult ignoring = SolveTopDownIk(arm(), target, no_table);
  ASSERT_TRUE(ignoring.success);
  EXPECT_LT(TableClearance(arm(), ignoring.q), 0.0);
  // A clearance margin moves the lowest reachable grasp up.
  TopDownIkOptions margin;
  margin.table_clearance = 0.02;
  EXPECT_TRUE(SolveTopDownIk(arm(), Eigen::Vector3d(0.15, target.y(), 0.03)).success);
  EXPECT_FALSE(SolveTopDownIk(arm(), Eigen::Vector3d(0.15, target.y(), 0.01), margin).success);
}

TEST_P(TopDownIkTest, AGoodStartConvergesAtOnce) {
  const Joints& home = arm().home();
  const TopDownIkResult r = SolveTopDownIk(arm(), arm().TcpInWorld(home), {}, home);
  ASSERT_TRUE(r.success);
  EXPECT_EQ(r.starts, 1);
  EXPECT_LE(r.iterations, 2);
  EXPECT_LT((r.q - home).norm(), 1e-5);
}

TEST_P(TopDownIkTest, IsDeterministic) {
  const Eigen::Vector3d target(0.2, GetParam() == "rx130b" ? -0.2 : 0.4, 0.1);
  const TopDownIkResult a = SolveTopDownIk(arm(), target);
  const TopDownIkResult b = SolveTopDownIk(arm(), target);
  ASSERT_TRUE(a.success);
  EXPECT_EQ(a.q, b.q);
  EXPECT_EQ(a.iterations, b.iterations);
}

INSTANTIATE_TEST_SUITE_P(ReferenceArms, TopDownIkTest, ::testing::Values("tx90l", "rx130b"));

TEST(TopDownIk, EachArmHasItsOwnRegionAndTheyShareTheNearSide) {
  // With the true kinematics the region both arms reach top-down is a wedge on the side of
  // the tray near both bases (small x), wider than the band y 0.03 .. 0.24 m that the
  // original system's learnt maps suggest; far from the bases each arm is alone, and the far
  // corner between them (x = 0.5, y = 0.05) is out of reach of both.
  const Arm& rx = Reference().arm("rx130b");
  const Arm& tx = Reference().arm("tx90l");
  const auto reaches = [](const Arm& arm, double x, double y) {
    return SolveTopDownIk(arm, Eigen::Vector3d(x, y, 0.04)).success;
  };
  EXPECT_TRUE(reaches(rx, 0.0, 0.10) && reaches(tx, 0.0, 0.10));
  EXPECT_TRUE(reaches(rx, 0.0, -0.10) && reaches(tx, 0.0, -0.10));
  EXPECT_TRUE(reaches(rx, 0.30, -0.20) && !reaches(tx, 0.30, -0.20));
  EXPECT_TRUE(reaches(tx, 0.30, 0.35) && !reaches(rx, 0.30, 0.35));
  EXPECT_FALSE(reaches(rx, 0.50, 0.05) || reaches(tx, 0.50, 0.05));
}

TEST(TopDownIkOptions, ValidationNamesFieldValueAndRule) {
  std::string error;
  EXPECT_TRUE(TopDownIkOptions{}.IsValid(&error));
  EXPECT_EQ(error, "");
  TopDownIkOptions o;
  o.position_tolerance = -1;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_THAT(error, HasSubstr("position_tolerance = -1"));
  EXPECT_THAT(error, HasSubstr("> 0"));
  o = {};
  o.axis_tolerance = 4;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_THAT(error, HasSubstr("axis_tolerance"));
  o = {};
  o.max_iterations = 0;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_THAT(error, HasSubstr("max_iterations = 0"));
  o = {};
  o.restarts = -2;
  EXPECT_FALSE(o.IsValid(&error));
  o = {};
  o.axis_weight = 0;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_THAT(error, HasSubstr("axis_weight"));
  // Solving with bad options reports them instead of solving.
  o = {};
  o.restarts = -1;
  const TopDownIkResult r =
      SolveTopDownIk(Reference().arm("tx90l"), Eigen::Vector3d(0.1, 0.3, 0.1), o);
  EXPECT_FALSE(r.success);
  EXPECT_EQ(r.status, TopDownIkStatus::kInvalidOptions);
}

TEST(Table, BoxAndClearance) {
  const Cell& cell = Reference();
  const Box table = TableBox(cell.tray());
  EXPECT_EQ(table.max.z(), 0.0);
  EXPECT_LT(table.min.z(), -1.0);
  EXPECT_TRUE(table.min.head<2>().isApprox(cell.tray().min_xy));
  EXPECT_TRUE(table.max.head<2>().isApprox(cell.tray().max_xy));
  const Arm& tx = cell.arm("tx90l");
  // Top-down grasps: the finger tips end at the TCP, so the clearance is the TCP's height
  // as long as nothing else is lower.
  for (double z : {0.02, 0.05, 0.10}) {
    const TopDownIkResult r = SolveTopDownIk(tx, Eigen::Vector3d(0.1, 0.3, z));
    ASSERT_TRUE(r.success);
    EXPECT_NEAR(TableClearance(tx, r.q), z, 1e-4);
  }
  TopDownIkOptions no_table;
  no_table.check_table = false;
  const TopDownIkResult r = SolveTopDownIk(tx, Eigen::Vector3d(0.1, 0.3, -0.03), no_table);
  ASSERT_TRUE(r.success);
  // The finger segments end 12 mm short of the TCP, so they enter the table and the
  // clearance bottoms out at minus their radius.
  EXPECT_NEAR(TableClearance(tx, r.q), -0.012, 1e-9);
}

}  // namespace
}  // namespace bodyspace::hw
