#include "io/tracker_log.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <sstream>

#include "io/error.h"

namespace bodyspace::io {
namespace {
using ::testing::HasSubstr;

TrackerLog Parse(const std::string& text) {
  std::istringstream in(text);
  return ReadTrackerLog(in, "tracker.csv");
}

void ExpectError(const std::string& text, const std::string& what) {
  EXPECT_THAT([&] { Parse(text); }, ::testing::ThrowsMessage<Error>(HasSubstr(what))) << text;
}

TEST(TrackerLog, ReadsAValidFile) {
  const TrackerLog log =
      Parse("t,x,y,z\n1700000000.0, 0.1,0.2,0.3\r\n1700000000.01,0.1,0.2,0.31\n\n");
  ASSERT_EQ(log.size(), 2);
  EXPECT_DOUBLE_EQ(log.t[1], 1700000000.01);
  EXPECT_DOUBLE_EQ(log.p(1, 2), 0.31);
}

TEST(TrackerLog, RejectsBadFilesNamingFileAndLine) {
  ExpectError("", "tracker.csv: empty file");
  ExpectError("time,x,y,z\n1,0,0,0\n", "tracker.csv:1: header must be exactly \"t,x,y,z\"");
  ExpectError("t,x,y,z\n1,0,0,0\n2,0,0\n", "tracker.csv:3: expected 4 columns, got 3");
  ExpectError("t,x,y,z\n1,0,0,0\n2,0,0,0,5\n", "tracker.csv:3: more than 4 columns");
  ExpectError("t,x,y,z\n1,0,abc,0\n2,0,0,0\n", "tracker.csv:2: column y: \"abc\" is not a number");
  ExpectError("t,x,y,z\n1,0,0,nan\n", "tracker.csv:2: column z is NaN");
  ExpectError("t,x,y,z\n2,0,0,0\n2,0,0,0\n", "tracker.csv:3: time does not increase");
  ExpectError("t,x,y,z\n1,0,0,0\n2,150,0,0\n", "tracker.csv:3: x = 150 more than 10 m");
  ExpectError("t,x,y,z\n1,0,0,0\n", "fewer than 2 samples");
  EXPECT_THAT([] { ReadTrackerLog("/nonexistent/tracker.csv"); },
              ::testing::ThrowsMessage<Error>(HasSubstr("/nonexistent/tracker.csv")));
}

}  // namespace
}  // namespace bodyspace::io
