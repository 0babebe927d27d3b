#include "datasets/tracker_join.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "io/error.h"

namespace bodyspace::datasets {
namespace {
using ::testing::HasSubstr;

io::BabbleLog Log(int n) {
  io::BabbleLog log;
  log.Resize(n);
  for (int i = 0; i < n; ++i) {
    log.t[i] = 0.1 * i;
    log.q.row(i).setConstant(0.01 * i);
    log.tcp.row(i).setConstant(-1.0);  // the kinematic value, to be replaced
    log.flange.row(i).setConstant(0.5);
  }
  return log;
}

TEST(TrackerJoin, InterpolatesByHostTimeAndDropsUncoveredSamples) {
  io::TrackerLog tracker;
  tracker.t.resize(3);
  tracker.t << 1000.0, 1000.02, 1000.5;  // a 0.48 s hole after the second sample
  tracker.p.resize(3, 3);
  tracker.p << 0, 0, 0, 0.2, 0.4, 0.6, 1, 1, 1;
  io::BabbleLog log = Log(3);
  std::vector<double> host = {1000.01, 1000.2, 999.0};
  const TrackerJoinSummary s = JoinTracker(tracker, "t.csv", &host, 0.05, &log);
  EXPECT_EQ(s.joined, 1);
  EXPECT_EQ(s.dropped, 2);
  ASSERT_EQ(log.size(), 1);
  EXPECT_NEAR(log.tcp(0, 0), 0.1, 1e-9);
  EXPECT_NEAR(log.tcp(0, 2), 0.3, 1e-9);
  EXPECT_EQ(log.flange(0, 0), 0.5);
  EXPECT_EQ(log.t[0], 0.0);
  EXPECT_EQ(host, std::vector<double>{1000.01});
}

TEST(TrackerJoin, NoOverlapIsAClearError) {
  io::TrackerLog tracker;
  tracker.t.resize(2);
  tracker.t << 5.0, 6.0;
  tracker.p.setZero(2, 3);
  io::BabbleLog log = Log(2);
  std::vector<double> host = {1000.0, 1000.1};
  EXPECT_THAT([&] { JoinTracker(tracker, "t.csv", &host, 0.05, &log); },
              ::testing::ThrowsMessage<Error>(HasSubstr("t.csv: the tracker covers none")));
}

}  // namespace
}  // namespace bodyspace::datasets
