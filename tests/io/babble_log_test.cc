#include "io/babble_log.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <sstream>

#include "io/error.h"

namespace bodyspace::io {
namespace {
using ::testing::HasSubstr;

const std::string kHeader = std::string(kBabbleColumns) + "\n";
const std::string kRow1 = "0,0.1,0.2,0.3,0.4,0.5,0.6,0.1,0.2,0.05,0.1,0.2,0.27\n";
const std::string kRow2 = "0.1,0.11,0.2,0.3,0.4,0.5,0.6,0.1,0.21,0.05,0.1,0.21,0.27\n";

std::string ErrorOf(const std::string& text, const std::optional<JointBounds>& b = std::nullopt) {
  std::istringstream in(text);
  try {
    ReadBabbleLog(in, "babble.csv", b);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(BabbleLog, RoundTripIsExact) {
  BabbleLog log;
  log.Resize(3);
  log.t << 0.0, 0.1, 0.2;
  log.q.setRandom();
  log.tcp.setRandom();
  log.flange.setRandom();
  log.q(1, 2) = 1.0 / 3.0;
  std::ostringstream out;
  WriteBabbleLog(out, log);
  std::istringstream in(out.str());
  const BabbleLog back = ReadBabbleLog(in, "mem");
  EXPECT_EQ(back.t, log.t);
  EXPECT_EQ(back.q, log.q);  // shortest round-trip formatting: bit-exact
  EXPECT_EQ(back.tcp, log.tcp);
  EXPECT_EQ(back.flange, log.flange);
}

TEST(BabbleLog, ParsesRows) {
  std::istringstream in(kHeader + kRow1 + kRow2);
  const BabbleLog log = ReadBabbleLog(in, "mem");
  ASSERT_EQ(log.size(), 2);
  EXPECT_DOUBLE_EQ(log.q(1, 0), 0.11);
  EXPECT_DOUBLE_EQ(log.flange(0, 2), 0.27);
}

TEST(BabbleLog, BrokenInputsNameFileLineAndProblem) {
  EXPECT_THAT(ErrorOf(""), HasSubstr("babble.csv: empty file"));
  EXPECT_THAT(ErrorOf(kHeader), HasSubstr("no samples"));
  EXPECT_THAT(ErrorOf("t,q1,q2\n" + kRow1), HasSubstr("babble.csv:1: header must be exactly"));
  EXPECT_THAT(ErrorOf(kHeader + kRow1 + "0.1,0.2,0.3\n"), HasSubstr("babble.csv:3: expected 13 columns, got 3"));
  EXPECT_THAT(ErrorOf(kHeader + kRow1.substr(0, kRow1.size() - 1) + ",7\n"), HasSubstr("more than 13 columns"));
  EXPECT_THAT(ErrorOf(kHeader + "0,nan,0.2,0.3,0.4,0.5,0.6,0.1,0.2,0.05,0.1,0.2,0.27\n"),
              HasSubstr("q1 is NaN"));
  EXPECT_THAT(ErrorOf(kHeader + "0,abc,0.2,0.3,0.4,0.5,0.6,0.1,0.2,0.05,0.1,0.2,0.27\n"),
              HasSubstr("column q1: \"abc\" is not a number"));
  EXPECT_THAT(ErrorOf(kHeader + "0,90,0.2,0.3,0.4,0.5,0.6,0.1,0.2,0.05,0.1,0.2,0.27\n"),
              HasSubstr("radians"));
  EXPECT_THAT(ErrorOf(kHeader + "0,0.1,0.2,0.3,0.4,0.5,0.6,100,200,50,0.1,0.2,0.27\n"),
              HasSubstr("metres"));
  EXPECT_THAT(ErrorOf(kHeader + kRow2 + kRow1), HasSubstr("time goes backwards"));
  JointBounds b;
  b.lower.setConstant(-0.15);
  b.upper.setConstant(0.15);
  EXPECT_THAT(ErrorOf(kHeader + kRow1, b), HasSubstr("q2 = 0.2 rad outside the joint range"));
}

TEST(BabbleLog, MissingFileIsNamed) {
  try {
    ReadBabbleLog("/nonexistent/babble.csv");
    FAIL();
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("/nonexistent/babble.csv"));
  }
}

}  // namespace
}  // namespace bodyspace::io
