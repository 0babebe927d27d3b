#include "datasets/babbler.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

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

BabbleOptions PerfectTracker(BabbleOptions o) {
  o.tracker.noise = 0.0;
  o.tracker.frame_shift = 0.0;
  o.tracker.frame_turn = 0.0;
  o.tracker.lost_share = 0.0;
  return o;
}

class BabbleEveryArm : public ::testing::TestWithParam<std::string> {};

TEST_P(BabbleEveryArm, SamplesRespectVolumeConeRangesSpeedAndTable) {
  const hw::Cell& cell = ReferenceCell();
  const hw::Arm& arm = cell.arm(GetParam());
  const hw::Arm& built = cell.true_arm(GetParam());
  const BabbleOptions o = PerfectTracker(Small(GetParam()));
  io::BabbleLog log;
  const BabbleSummary s = RunBabble(cell, o, &log);
  ASSERT_TRUE(s.IsSuccess()) << s.BriefReport();
  ASSERT_EQ(log.size(), o.samples);
  const hw::Joints vmax = arm.model.max_velocity() * o.speed_override;
  for (int i = 0; i < log.size(); ++i) {
    const hw::Joints q = log.q.row(i).transpose();
    ASSERT_TRUE(arm.WithinWorkingRange(q, 1e-9)) << "sample " << i;
    // Decisions on the description, measurements of the arm as built.
    const Eigen::Vector3d tcp = arm.TcpInWorld(q);
    EXPECT_LT((built.TcpInWorld(q) - log.tcp.row(i).transpose()).norm(), 1e-12);
    EXPECT_LT((built.FlangeInWorld(q) - log.flange.row(i).transpose()).norm(), 1e-12);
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

TEST(Babble, TrackerNoiseHasTheStatisticsAsked) {
  for (const double sigma : {2e-5, 5e-4}) {
    BabbleOptions noisy = PerfectTracker(Small("rx130b", 3));
    noisy.samples = 2000;
    noisy.tracker.noise = sigma;
    BabbleOptions clean = noisy;
    clean.tracker.noise = 0.0;
    io::BabbleLog a, b;
    RunBabble(ReferenceCell(), clean, &a);
    RunBabble(ReferenceCell(), noisy, &b);
    ASSERT_EQ(a.q, b.q);  // the motion is the same, only the measurement differs
    const Eigen::MatrixXd d = b.tcp - a.tcp;
    for (int k = 0; k < 3; ++k) {
      const double mean = d.col(k).mean();
      const double sd = std::sqrt((d.col(k).array() - mean).square().mean());
      EXPECT_NEAR(mean, 0.0, 4.0 * sigma / std::sqrt(2000.0)) << "axis " << k;
      EXPECT_NEAR(sd, sigma, 0.06 * sigma) << "axis " << k;  // 2000 samples: 1.6 % per sigma
    }
  }
}

TEST(Babble, TheTrackerMeasuresTheArmAsBuiltAndLosesSamples) {
  const hw::Cell& cell = ReferenceCell();
  BabbleOptions o = PerfectTracker(Small("tx90l", 4));
  o.samples = 1000;
  o.tracker.lost_share = 0.1;
  io::BabbleLog log;
  const BabbleSummary s = RunBabble(cell, o, &log);
  ASSERT_TRUE(s.IsSuccess());
  const double lost = static_cast<double>(s.samples_lost) / (s.samples_lost + s.samples);
  EXPECT_NEAR(lost, 0.1, 0.03);
  const hw::Arm& built = cell.true_arm("tx90l");
  const hw::Arm& described = cell.arm("tx90l");
  double off = 0.0;
  for (int i = 0; i < log.size(); ++i) {
    const hw::Joints q = log.q.row(i).transpose();
    EXPECT_LT((log.tcp.row(i).transpose() - built.TcpInWorld(q)).norm(), 1e-12);
    off = std::max(off, (log.tcp.row(i).transpose() - described.TcpInWorld(q)).norm());
  }
  EXPECT_GT(off, 2e-4);  // the reference cell's arms are not their URDFs
}

TEST(Babble, EncodersCanBeQuantised) {
  BabbleOptions o = Small("rx130b", 5);
  o.tracker.encoder_resolution = 1e-4;
  io::BabbleLog log;
  ASSERT_TRUE(RunBabble(ReferenceCell(), o, &log).IsSuccess());
  for (int i = 0; i < log.size(); ++i) {
    for (int k = 0; k < 6; ++k) {
      const double counts = log.q(i, k) / 1e-4;
      EXPECT_NEAR(counts, std::round(counts), 1e-6);
    }
  }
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
