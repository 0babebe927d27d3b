#include "hw/trajectory_timing.h"

#include <gtest/gtest.h>

#include <cmath>

#include "hw/cell.h"

namespace bodyspace::hw {
namespace {

constexpr double kDeg = M_PI / 180.0;

const Cell& ReferenceCell() {
  static const Cell cell = Cell::Load();
  return cell;
}

double LargestJointStep(const TimedJointPath& p) {
  double largest = 0.0;
  for (std::size_t k = 1; k < p.q.size(); ++k) {
    largest = std::max(largest, (p.q[k] - p.q[k - 1]).cwiseAbs().maxCoeff());
  }
  return largest;
}

TEST(TrajectoryTiming, StraightMoveFollowsTheTrapezoid) {
  const RobotModel& model = ReferenceCell().arm("tx90l").model;
  const Joints start = ReferenceCell().arm("tx90l").home();
  Joints goal = start;
  goal[0] -= 1.0;                   // 1 rad on j1 only
  TrajectoryTimingOptions options;  // 30 %
  const TrajectoryTimingResult r = TimeJointPath({start, goal}, model, options);
  ASSERT_TRUE(r.ok()) << r.message;
  const double v = options.speed_override * model.max_velocity()[0];
  const double a = options.speed_override * model.max_acceleration()[0];
  ASSERT_GT(1.0, v * v / a);  // long enough to cruise
  const double trapezoid = 1.0 / v + v / a;
  EXPECT_NEAR(r.path.duration(), trapezoid, 0.02 * trapezoid);
  EXPECT_GE(r.path.duration(), trapezoid * 0.995);  // never faster than the limits allow
  EXPECT_EQ(r.path.q.front(), start);
  EXPECT_EQ(r.path.q.back(), goal);
  EXPECT_EQ(r.path.t.front(), 0.0);
  EXPECT_LE(LargestJointStep(r.path), 1.0 * kDeg + 1e-12);
  const LimitExcess e = FindLimitExcess(r.path.t, r.path.q, model.max_velocity(),
                                        model.max_acceleration(), options.speed_override, true);
  EXPECT_FALSE(e.found) << "joint " << e.joint << " value " << e.value << " limit " << e.limit;
}

TEST(TrajectoryTiming, CurvedMultiJointPathRespectsEveryLimit) {
  const RobotModel& model = ReferenceCell().arm("rx130b").model;
  const Joints home = ReferenceCell().arm("rx130b").home();
  std::vector<Joints> path;
  for (int k = 0; k <= 40; ++k) {
    const double s = k / 40.0;
    Joints q = home;
    q[0] += 0.8 * std::sin(M_PI * s);
    q[1] += 0.3 * s;
    q[2] -= 0.4 * s * s;
    q[5] += 2.0 * s;
    path.push_back(q);
  }
  for (double override : {0.1, 0.3, 1.0}) {
    TrajectoryTimingOptions options;
    options.speed_override = override;
    const TrajectoryTimingResult r = TimeJointPath(path, model, options);
    ASSERT_TRUE(r.ok()) << r.message;
    EXPECT_LE(LargestJointStep(r.path), options.max_joint_step + 1e-12);
    const LimitExcess e = FindLimitExcess(r.path.t, r.path.q, model.max_velocity(),
                                          model.max_acceleration(), override, true);
    EXPECT_FALSE(e.found) << "override " << override << ": sample " << e.sample << " joint "
                          << e.joint << " " << (e.acceleration ? "acc " : "vel ") << e.value
                          << " > " << e.limit;
    // Some joint is at a limit somewhere: the profile is not needlessly slow.
    const LimitExcess tighter = FindLimitExcess(r.path.t, r.path.q, model.max_velocity(),
                                                model.max_acceleration(), 0.97 * override, true);
    EXPECT_TRUE(tighter.found) << "override " << override;
  }
}

TEST(TrajectoryTiming, HigherOverrideIsFaster) {
  const RobotModel& model = ReferenceCell().arm("tx90l").model;
  Joints a = ReferenceCell().arm("tx90l").home(), b = a;
  b[1] += 0.5;
  b[2] -= 0.3;
  TrajectoryTimingOptions slow, fast;
  slow.speed_override = 0.3;
  fast.speed_override = 0.6;
  const double t_slow = TimeJointPath({a, b}, model, slow).path.duration();
  const double t_fast = TimeJointPath({a, b}, model, fast).path.duration();
  EXPECT_LT(t_fast, t_slow);
  EXPECT_GT(t_fast, 0.4 * t_slow);
}

TEST(TrajectoryTiming, DegenerateAndInvalidInputs) {
  const RobotModel& model = ReferenceCell().arm("tx90l").model;
  const Joints q = ReferenceCell().arm("tx90l").home();
  const TrajectoryTimingResult still = TimeJointPath({q, q, q}, model);
  ASSERT_TRUE(still.ok());
  EXPECT_EQ(still.path.t.size(), 1u);
  EXPECT_EQ(still.path.duration(), 0.0);
  EXPECT_EQ(TimeJointPath({}, model).status, TimingStatus::kInvalidInput);
  Joints bad = q;
  bad[2] = std::nan("");
  EXPECT_EQ(TimeJointPath({q, bad}, model).status, TimingStatus::kInvalidInput);
  TrajectoryTimingOptions o;
  o.speed_override = 1.5;
  std::string error;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("speed_override"), std::string::npos);
  EXPECT_EQ(TimeJointPath({q, bad}, model, o).status, TimingStatus::kInvalidOptions);
}

TEST(TrajectoryTiming, LimitCheckFindsSpeedAndAccelerationExcess) {
  const RobotModel& model = ReferenceCell().arm("tx90l").model;
  Joints a = ReferenceCell().arm("tx90l").home(), b = a;
  b[0] -= 1.0;
  TrajectoryTimingResult r = TimeJointPath({a, b}, model);  // 30 %
  ASSERT_TRUE(r.ok());
  // In 70 % of the time: speeds at 43 % of rated, past the 30 % the check is asked for;
  // accelerations at 61 %.
  std::vector<double> hurried = r.path.t;
  for (double& t : hurried) t *= 0.7;
  const LimitExcess speed =
      FindLimitExcess(hurried, r.path.q, model.max_velocity(), model.max_acceleration(), 0.3, true);
  ASSERT_TRUE(speed.found);
  EXPECT_EQ(speed.joint, 0);
  // Within the arm's full rating it passes.
  EXPECT_FALSE(
      FindLimitExcess(hurried, r.path.q, model.max_velocity(), model.max_acceleration(), 1.0, true)
          .found);

  // Constant speed from the first sample: a jump from rest, an acceleration excess only.
  std::vector<double> t;
  std::vector<Joints> q;
  const double v = 0.5 * model.max_velocity()[0];
  for (int k = 0; k <= 20; ++k) {
    t.push_back(k * 0.001);
    Joints x = a;
    x[0] += v * k * 0.001;
    q.push_back(x);
  }
  const LimitExcess jump =
      FindLimitExcess(t, q, model.max_velocity(), model.max_acceleration(), 1.0, true);
  ASSERT_TRUE(jump.found);
  EXPECT_TRUE(jump.acceleration);
  EXPECT_EQ(jump.sample, 0);
  EXPECT_FALSE(
      FindLimitExcess(t, q, model.max_velocity(), model.max_acceleration(), 1.0, false).found);
  // Already moving before and after (a piece of a longer motion): no jump.
  EXPECT_FALSE(
      FindLimitExcess(t, q, model.max_velocity(), model.max_acceleration(), 1.0, true, false, false)
          .found);
}

}  // namespace
}  // namespace bodyspace::hw
