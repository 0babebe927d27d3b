#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>
#include <regex>

#include "io/error.h"
#include "io/ros_trajectory_writer.h"
#include "io/val3_writer.h"
#include "tests/io/program_fixture.h"
#include "tests/io/test_dir.h"

namespace bodyspace::io {
namespace {
using ::testing::HasSubstr;

// Two arms: "rx130b" moves, grasps, releases; "tx90l" waits for its release, then moves.
Program TwoArmProgram() {
  Program p = bodyspace::testing::TwoArmsAtHome('a');
  ArmProgram& rx = p.arms[0];
  ProgramStep move;
  move.index = 0;
  move.type = StepType::kMove;
  move.t_start = 0.0;
  for (int k = 0; k <= 10; ++k) {
    ProgramJoints q = rx.home;
    q[0] += 0.01 * k;
    q[2] -= 0.005 * k;
    move.trajectory.t.push_back(0.1 * k);
    move.trajectory.q.push_back(q);
  }
  move.t_end = 1.0;
  rx.steps.push_back(move);
  ProgramStep grasp;
  grasp.index = 1;
  grasp.type = StepType::kGrasp;
  grasp.t_start = 1.0;
  grasp.t_end = 1.5;
  grasp.object = "fuse1";
  grasp.tcp = Eigen::Vector3d(0.1, 0.2, 0.041);
  rx.steps.push_back(grasp);
  ProgramStep release = grasp;
  release.index = 2;
  release.type = StepType::kRelease;
  release.t_start = 1.5;
  release.t_end = 2.0;
  release.hole = "stand1/h2";
  rx.steps.push_back(release);
  ArmProgram& tx = p.arms[1];
  ProgramStep wait;
  wait.index = 0;
  wait.type = StepType::kWait;
  wait.t_start = 0.0;
  wait.t_end = 2.0;
  wait.wait_arm = "rx130b";
  wait.wait_step = 2;
  tx.steps.push_back(wait);
  ProgramStep txmove = move;
  txmove.index = 1;
  txmove.t_start = 2.0;
  txmove.t_end = 3.0;
  for (std::size_t k = 0; k < txmove.trajectory.t.size(); ++k) {
    txmove.trajectory.t[k] += 2.0;
    txmove.trajectory.q[k] = tx.home;
    txmove.trajectory.q[k][1] += 0.01 * k;
  }
  tx.steps.push_back(txmove);
  ValidateProgram(p, "test");
  return p;
}

TEST(Val3Writer, NamesAreValidForVal3) {
  EXPECT_EQ(Val3ApplicationName("rx130b"), "bsRx130b");
  EXPECT_EQ(Val3ApplicationName("tx90l_far"), "bsTx90lFar");
  EXPECT_TRUE(IsValidVal3ApplicationName("bsTx90lFar"));
  EXPECT_FALSE(IsValidVal3ApplicationName("bs_tx"));
  EXPECT_FALSE(IsValidVal3ApplicationName("9abc"));
  EXPECT_FALSE(IsValidVal3Name("waitPeerForeverAndEver"));  // 16 characters or more
  EXPECT_TRUE(IsValidVal3Name("waitPeer"));
  const Program p = TwoArmProgram();
  const auto files = Val3Application(p, "rx130b");
  for (const char* f :
       {"bsRx130b.pjx", "bsRx130b.dtx", "start.pgx", "stop.pgx", "setStep.pgx", "waitPeer.pgx"}) {
    EXPECT_TRUE(files.count(f)) << f;
  }
  const std::regex program_name(R"(<Program name="([^"]+)\")");
  const std::regex data_name(R"(<Data name="([^"]+)\")");
  for (const auto& [name, content] : files) {
    for (auto it = std::sregex_iterator(content.begin(), content.end(), program_name);
         it != std::sregex_iterator(); ++it) {
      EXPECT_TRUE(IsValidVal3Name((*it)[1])) << (*it)[1];
    }
    for (auto it = std::sregex_iterator(content.begin(), content.end(), data_name);
         it != std::sregex_iterator(); ++it) {
      EXPECT_TRUE(IsValidVal3Name((*it)[1])) << (*it)[1];
    }
  }
}

TEST(Val3Writer, JointsRoundTripInDegrees) {
  const Program p = TwoArmProgram();
  const auto files = Val3Application(p, "rx130b");
  const std::string& dtx = files.at("bsRx130b.dtx");
  // jS0 holds step 0's samples, in degrees.
  const std::size_t begin = dtx.find("<Data name=\"jS0\"");
  ASSERT_NE(begin, std::string::npos);
  const std::string block = dtx.substr(begin, dtx.find("</Data>", begin) - begin);
  const std::regex value(
      R"re(key="(\d+)" j1="([^"]+)" j2="([^"]+)" j3="([^"]+)" j4="([^"]+)" j5="([^"]+)" j6="([^"]+)")re");
  int n = 0;
  for (auto it = std::sregex_iterator(block.begin(), block.end(), value);
       it != std::sregex_iterator(); ++it, ++n) {
    const int k = std::stoi((*it)[1]);
    for (int j = 0; j < 6; ++j) {
      const double deg = std::stod((*it)[j + 2]);
      EXPECT_NEAR(deg * M_PI / 180.0, p.arms[0].steps[0].trajectory.q[k][j], 1e-9);
    }
  }
  EXPECT_EQ(n, 11);
  // jHome too.
  EXPECT_THAT(dtx, HasSubstr("j5=\"68.75493542\""));  // 1.2 rad
}

TEST(Val3Writer, SignalsFollowWaitEndMoveAndWaitsUseCounters) {
  const Program p = TwoArmProgram();
  const std::string rx = Val3Application(p, "rx130b").at("start.pgx");
  const std::string tx = Val3Application(p, "tx90l").at("start.pgx");
  // Every counter update and gripper signal comes after the motion has stopped.
  std::istringstream in(rx);
  std::string line, previous;
  int set_steps = 0;
  while (std::getline(in, line)) {
    if (line.find("call setStep(") != std::string::npos &&
        line.find("setStep(0)") == std::string::npos) {
      EXPECT_THAT(previous, HasSubstr("waitEndMove()"));
      ++set_steps;
    }
    if (line.find("doGripper = true") != std::string::npos) {
      EXPECT_THAT(previous, HasSubstr("waitEndMove()"));
    }
    if (line.find("//") == std::string::npos) previous = line;
  }
  EXPECT_EQ(set_steps, 3);
  // tx waits until rx has ended step 2: rx's counter at least 3.
  EXPECT_THAT(tx, HasSubstr("call waitPeer(0, 3)"));
  EXPECT_THROW(Val3Application(p, "nobody"), Error);
}

TEST(RosWriter, MovesRoundTripThroughYaml) {
  const Program p = TwoArmProgram();
  const auto moves = RosMoves(p, "rx130b");
  ASSERT_EQ(moves.size(), 1u);
  const std::string yaml = RosTrajectoryToYaml(moves[0], "test");
  const RosJointTrajectory back = RosTrajectoryFromYaml(yaml, "test.yaml");
  ASSERT_EQ(back.points.size(), 11u);
  EXPECT_EQ(back.joint_names, p.arms[0].joint_names);
  for (std::size_t k = 0; k < back.points.size(); ++k) {
    for (int j = 0; j < 6; ++j) {
      EXPECT_DOUBLE_EQ(back.points[k].positions[j], p.arms[0].steps[0].trajectory.q[k][j]);
    }
    EXPECT_NEAR(back.points[k].time_from_start, 0.1 * k, 1e-9);
  }
  // SI velocities: joint 1 moves 0.01 rad per 0.1 s; at rest at both ends.
  EXPECT_NEAR(back.points[5].velocities[0], 0.1, 1e-9);
  EXPECT_EQ(back.points.front().velocities[0], 0.0);
  EXPECT_EQ(back.points.back().velocities[0], 0.0);
  EXPECT_THROW(RosTrajectoryFromYaml(yaml + "garbage: 1\n", "bad.yaml"), Error);
}

TEST(RosWriter, CombinedFileHasOneTimeBase) {
  const Program p = TwoArmProgram();
  const RosJointTrajectory all = RosCombined(p);
  ASSERT_EQ(all.joint_names.size(), 12u);
  EXPECT_EQ(all.joint_names[6], "tx90l/j1");
  EXPECT_NEAR(all.points.back().time_from_start, 3.0, 1e-12);
  // At t = 2.5 s rx stands where its move ended, tx is half way.
  for (const auto& pt : all.points) {
    if (std::abs(pt.time_from_start - 2.5) > 1e-9) continue;
    EXPECT_NEAR(pt.positions[0], p.arms[0].steps[0].trajectory.q.back()[0], 1e-12);
    EXPECT_NEAR(pt.positions[7], p.arms[1].home[1] + 0.05, 1e-12);
  }
  testing::TestDir dir;
  const auto files = WriteRosTrajectories(dir.path(), p);
  EXPECT_EQ(files.size(), 3u);
  std::ifstream in(files.back());
  std::stringstream text;
  text << in.rdbuf();
  EXPECT_EQ(RosTrajectoryFromYaml(text.str(), "combined.yaml").points.size(), all.points.size());
}

}  // namespace
}  // namespace bodyspace::io
