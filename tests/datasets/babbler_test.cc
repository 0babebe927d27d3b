#include "datasets/babbler.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "hw/reachability.h"

namespace bodyspace::datasets {
namespace {
using ::testing::HasSubstr;

const hw::Cell& ReferenceCell() {
  static const hw::Cell cell = hw::Cell::Load(io::ReferenceCellPath());
  return cell;
}

BabbleOptions Small(const std::string& arm, unsigned seed = 1) {
  BabbleOptions o;
  o.arm = arm;
  o.samples = 400;
  o.seed = seed;
  o.show_progress = false;
  return o;
}

class BabbleEveryArm : public ::testing::TestWithParam<std::string> {};

TEST_P(BabbleEveryArm, SamplesRespectVolumeConeRangesSpeedAndTable) {
  const hw::Cell& cell = ReferenceCell();
  const hw::Arm& arm = cell.arm(GetParam());
  const BabbleOptions o = Small(GetParam());
  io::BabbleLog log;
  const BabbleSummary s = RunBabble(cell, o, &log);
  ASSERT_TRUE(s.IsSuccess()) << s.BriefReport();
  ASSERT_EQ(log.size(), o.samples);
  const hw::Joints vmax = arm.model.max_velocity() * o.speed_override;
  for (int i = 0; i < log.size(); ++i) {
    const hw::Joints q = log.q.row(i).transpose();
    ASSERT_TRUE(arm.WithinWorkingRange(q, 1e-9)) << "sample " << i;
    const Eigen::Vector3d tcp = arm.TcpInWorld(q);
    EXPECT_LT((tcp - log.tcp.row(i).transpose()).norm(), 1e-12);
    EXPECT_LT((arm.FlangeInWorld(q) - log.flange.row(i).transpose()).norm(), 1e-12);
    EXPECT_TRUE(InBabbleVolume(cell, o.volume, tcp, arm.ToolAxisInWorld(q)));
    EXPECT_GE(hw::TableClearance(arm, q), o.table_clearance - 1e-12);
    if (i > 0) {
      const double dt = log.t[i] - log.t[i - 1];
      ASSERT_GT(dt, 0.0);
      // Samples are on a fixed clock: the time step is a multiple of the period.
      const double periods = dt * o.sample_rate;
      EXPECT_NEAR(periods, std::round(periods), 1e-6);
      // No joint moves faster than its limit times the override.
      const hw::Joints dq = (log.q.row(i) - log.q.row(i - 1)).transpose().cwiseAbs();
      for (int k = 0; k < 6; ++k) EXPECT_LE(dq[k] / dt, vmax[k] * (1 + 1e-9)) << "joint " << k;
    }
  }
  // The TCP spreads over the tray rather than clumping.
  EXPECT_GT(s.tcp_max.x() - s.tcp_min.x(), 0.3);
  EXPECT_GT(s.tcp_max.y() - s.tcp_min.y(), 0.2);
}

INSTANTIATE_TEST_SUITE_P(ReferenceCell, BabbleEveryArm, ::testing::Values("rx130b", "tx90l"));

TEST(Babble, DeterministicForASeed) {
  io::BabbleLog a, b, c;
  RunBabble(ReferenceCell(), Small("tx90l", 7), &a);
  RunBabble(ReferenceCell(), Small("tx90l", 7), &b);
  RunBabble(ReferenceCell(), Small("tx90l", 8), &c);
  EXPECT_EQ(a.q, b.q);
  EXPECT_EQ(a.t, b.t);
  EXPECT_NE(a.q, c.q);
}

TEST(Babble, TrackingNoiseTouchesOnlyTheRecordedPoints) {
  BabbleOptions noisy = Small("rx130b", 3);
  noisy.tracking_noise = 0.002;
  io::BabbleLog clean, with_noise;
  RunBabble(ReferenceCell(), Small("rx130b", 3), &clean);
  RunBabble(ReferenceCell(), noisy, &with_noise);
  EXPECT_EQ(clean.q, with_noise.q);
  const double rms = std::sqrt((clean.tcp - with_noise.tcp).squaredNorm() / (3.0 * clean.size()));
  EXPECT_NEAR(rms, 0.002, 0.0003);
}

TEST(Babble, NarrowVolumeIsHonoured) {
  BabbleOptions o = Small("tx90l", 2);
  o.volume.min_xy = Eigen::Vector2d(0.0, 0.2);
  o.volume.max_xy = Eigen::Vector2d(0.2, 0.4);
  o.volume.max_z = 0.15;
  o.volume.cone = 10.0 * M_PI / 180.0;
  io::BabbleLog log;
  ASSERT_TRUE(RunBabble(ReferenceCell(), o, &log).IsSuccess());
  for (int i = 0; i < log.size(); ++i) {
    EXPECT_GE(log.tcp(i, 0), 0.0);
    EXPECT_LE(log.tcp(i, 1), 0.4);
    EXPECT_LE(log.tcp(i, 2), 0.15);
  }
}

TEST(Babble, InvalidOptionsAreReported) {
  io::BabbleLog log;
  BabbleOptions o = Small("tx90l");
  o.samples = 0;
  BabbleSummary s = RunBabble(ReferenceCell(), o, &log);
  EXPECT_EQ(s.status, BabbleStatus::kInvalidOptions);
  EXPECT_THAT(s.message, HasSubstr("samples"));
  o = Small("ur5");
  s = RunBabble(ReferenceCell(), o, &log);
  EXPECT_THAT(s.message, HasSubstr("no arm \"ur5\""));
  o = Small("tx90l");
  o.speed_override = 1.5;
  EXPECT_FALSE(o.IsValid(nullptr));
}

TEST(Babble, UnreachableVolumeIsReportedNotLooped) {
  BabbleOptions o = Small("tx90l");
  o.volume.min_xy = Eigen::Vector2d(3.0, 3.0);  // far outside any reach
  o.volume.max_xy = Eigen::Vector2d(3.1, 3.1);
  o.max_goal_draws = 2000;
  io::BabbleLog log;
  const BabbleSummary s = RunBabble(ReferenceCell(), o, &log);
  EXPECT_EQ(s.status, BabbleStatus::kVolumeUnreachable);
}

}  // namespace
}  // namespace bodyspace::datasets
