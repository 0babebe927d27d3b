#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>

#include "io/atomic_file.h"
#include "io/controller_io.h"
#include "io/error.h"
#include "io/ros_trajectory_writer.h"
#include "io/val3_writer.h"
#include "tests/io/program_fixture.h"
#include "tests/io/test_dir.h"
#include "tests/io/val3_check.h"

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

// Both arms with a 220 mm tool, rx130b's first move written as a straight line.
Val3Options Options() {
  Val3Options o;
  for (const char* arm : {"rx130b", "tx90l"}) {
    Val3Arm a;
    a.tool.xyz = Eigen::Vector3d(0, 0, 0.22);
    o.arms[arm] = a;
  }
  Val3Pose end;
  end.xyz = Eigen::Vector3d(0.8, -0.1, 0.3);
  end.rxyz = Eigen::Vector3d(M_PI, 0, M_PI / 2);
  o.arms["rx130b"].linear_moves[0] = end;
  return o;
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
  const auto files = Val3Application(p, "rx130b", Options());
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
  Val3Options o = Options();
  o.arms["rx130b"].linear_moves.clear();
  const auto files = Val3Application(p, "rx130b", o);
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
  const std::string rx = Val3Application(p, "rx130b", Options()).at("start.pgx");
  const std::string tx = Val3Application(p, "tx90l", Options()).at("start.pgx");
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

    if (line.find("//") == std::string::npos) previous = line;
  }
  EXPECT_EQ(set_steps, 3);
  // tx waits until rx has ended step 2: rx's counter at least 3.
  EXPECT_THAT(tx, HasSubstr("call waitPeer(0, 3)"));
  EXPECT_THROW(Val3Application(p, "nobody", Options()), Error);
  // No tool, no program: the writer never guesses the TCP.
  EXPECT_THAT([&] { Val3Application(p, "rx130b"); },
              ::testing::ThrowsMessage<Error>(HasSubstr("no tool")));
}

// The tool is the description's, the gripper is the tool's valve, the part-present input is
// checked after every grasp and release, straight moves are movel to a pointRx.
TEST(Val3Writer, ToolGripperAndStraightMoves) {
  const Program p = TwoArmProgram();
  const auto files = Val3Application(p, "rx130b", Options());
  const std::string& dtx = files.at("bsRx130b.dtx");
  const std::string& start = files.at("start.pgx");
  EXPECT_THAT(dtx, HasSubstr("fatherId=\"flange[0]\" x=\"0\" y=\"0\" z=\"220\""));
  EXPECT_THAT(dtx, HasSubstr("ioLink=\"BasicIO-1\\%Q0\" open=\"0.5\" close=\"0.5\""));
  EXPECT_THAT(dtx, HasSubstr("<Data name=\"pS0\""));
  EXPECT_THAT(dtx, HasSubstr("x=\"800\" y=\"-100\" z=\"300\" rx=\"180\" ry=\"0\" rz=\"90\""));
  EXPECT_THAT(start, HasSubstr("movel(pS0[0], tGripper, mLine)"));
  EXPECT_EQ(dtx.find("<Data name=\"jS0\""), std::string::npos);
  EXPECT_THAT(start, HasSubstr("close(tGripper)\n  if diPartPresent == false"));
  EXPECT_THAT(start, HasSubstr("open(tGripper)\n  if diPartPresent == true"));
  EXPECT_THAT(start, HasSubstr("no fuse1 in the gripper after the grasp"));
  // Start-up checks come before the first move.
  const std::size_t first_move = start.find("movel(");
  for (const char* check :
       {"esStatus()", "isPowered()", "herej()", "call readPeer(0, l_nPeer)", "call setStep(0)"}) {
    const std::size_t at = start.find(check);
    EXPECT_NE(at, std::string::npos) << check;
    EXPECT_LT(at, first_move) << check;
  }
  // Stop clears the counter; the gripper is left as it is (a held part stays held).
  EXPECT_THAT(files.at("stop.pgx"), HasSubstr("call setStep(0)"));
  EXPECT_EQ(files.at("stop.pgx").find("open("), std::string::npos);
}

// setStep.pgx and readPeer.pgx as C++ (the test below checks the text is this algorithm): the
// outputs written from the highest down, a reader decoding from the highest down.
std::vector<bool> GrayOutputs(int n, int bits) {
  std::vector<bool> bin(bits), out(bits);
  for (int i = 0; i < bits; ++i, n /= 2) bin[i] = n % 2 == 1;
  out[bits - 1] = bin[bits - 1];
  for (int i = bits - 2; i >= 0; --i) out[i] = bin[i] != bin[i + 1];
  return out;
}
int GrayDecode(const std::vector<bool>& wires) {
  int count = 0;
  bool b = false;
  for (int i = static_cast<int>(wires.size()) - 1; i >= 0; --i) {
    b = b != wires[i];
    count = 2 * count + (b ? 1 : 0);
  }
  return count;
}

// The handshake cannot be torn: one output changes per step (a reader sees the old or the new
// count), and a reset written from the highest output down, read from the lowest input up,
// never shows a peer a count above the one it had, however the reads and writes interleave.
TEST(Val3Writer, StepCounterIsGrayCoded) {
  const int bits = 16;
  for (int n = 0; n < 5000; ++n) {
    const auto a = GrayOutputs(n, bits), b = GrayOutputs(n + 1, bits);
    int changed = 0;
    for (int i = 0; i < bits; ++i) changed += a[i] != b[i];
    EXPECT_EQ(changed, 1) << n;
    EXPECT_EQ(GrayDecode(a), n);
  }
  // Every interleaving of a reset (outputs cleared 5, 4, ... 0) with one read (inputs 0 ... 5):
  // a merge of the two sequences, as a bit mask of which of the 12 events are writes.
  const int small = 6;
  int torn = 0;
  for (int n = 0; n < (1 << small); ++n) {
    const auto before = GrayOutputs(n, small);
    for (int merge = 0; merge < (1 << (2 * small)); ++merge) {
      if (__builtin_popcount(merge) != small) continue;
      std::vector<bool> wires = before, seen(small);
      int next_write = small - 1, next_read = 0;
      for (int e = 0; e < 2 * small; ++e) {
        if (merge & (1 << e)) {
          wires[next_write--] = false;
        } else {
          seen[next_read] = wires[next_read];
          ++next_read;
        }
      }
      EXPECT_LE(GrayDecode(seen), n) << n << " merge " << merge;
      ++torn;
    }
  }
  EXPECT_EQ(torn, 64 * 924);
  const auto files = Val3Application(TwoArmProgram(), "rx130b", Options());
  EXPECT_THAT(files.at("setStep.pgx"),
              HasSubstr("doStep[15] = l_bBin[15]\n  for l_i = 14 to 0 step -1\n"
                        "    doStep[l_i] = l_bBin[l_i] != l_bBin[l_i + 1]"));
  EXPECT_THAT(
      files.at("readPeer.pgx"),
      HasSubstr("for l_i = 0 to 15\n      l_bIn[l_i] = diPeer[x_nPeer * 16 + l_i] == true"));
  EXPECT_THAT(files.at("readPeer.pgx"), HasSubstr("for l_i = 15 to 0 step -1\n      l_bBin = "
                                                  "l_bBin != l_bIn[l_i]"));
  EXPECT_THAT(files.at("readPeer.pgx"), HasSubstr("until x_nCount == l_nLast"));
}

TEST(Val3Writer, InterlocksWaitForThePeerStep) {
  Program p = TwoArmProgram();
  p.arms[1].steps[1].after.push_back({"rx130b", 0});
  const std::string tx = Val3Application(p, "tx90l", Options()).at("start.pgx");
  EXPECT_THAT(
      tx, HasSubstr(
              "// interlock: not before rx130b has ended its step 0\n"
              "  call waitPeer(0, 1)\n  for l_i = 1 to 9\n    movej(jS1[l_i], tGripper, mBlend)"));
}

TEST(Val3Writer, FilesAreWellFormedXmlWithCs8Links) {
  const Program p = TwoArmProgram();
  int links = 0;
  for (const char* arm : {"rx130b", "tx90l"})
    testing::CheckVal3Files(Val3Application(p, arm, Options()), &links);
  EXPECT_EQ(links, 2 * (1 + 1 + 16 + 16));  // tool, part present, counter, peer counter
  EXPECT_FALSE(IsCs8OutputLink("BasicIO-1\\%O0"));
  EXPECT_FALSE(IsCs8InputLink("BasicIO-2\\%I015"));
  EXPECT_TRUE(IsCs8InputLink("BasicIO-2\\%I15"));
  // Three arms: every peer counter on inputs of its own.
  Program three = p;
  ArmProgram third = three.arms[1];
  third.name = "tx90r";
  third.steps.clear();
  three.arms.push_back(third);
  Val3Options o = Options();
  o.arms["tx90r"] = o.arms["tx90l"];
  const std::string dtx = Val3Application(three, "rx130b", o).at("bsRx130b.dtx");
  EXPECT_THAT(dtx, HasSubstr("link=\"BasicIO-2\\%I31\""));
  int three_links = 0;
  testing::CheckVal3Files(Val3Application(three, "rx130b", o), &three_links);
}

// The files as they are, against tests/io/golden/val3/ (BODYSPACE_UPDATE_GOLDEN=1 rewrites them
// after an intended change; review the diff).
TEST(Val3Writer, GoldenFiles) {
  Program p = TwoArmProgram();
  p.arms[1].steps[1].after.push_back({"rx130b", 0});
  const std::filesystem::path golden =
      std::filesystem::path(BODYSPACE_TEST_SOURCE_DIR) / "tests/io/golden/val3";
  const bool update = std::getenv("BODYSPACE_UPDATE_GOLDEN") != nullptr;
  int compared = 0;
  for (const char* arm : {"rx130b", "tx90l"}) {
    const std::string app = Val3ApplicationName(arm);
    for (const auto& [name, text] : Val3Application(p, arm, Options())) {
      const auto path = golden / app / name;
      if (update) {
        std::filesystem::create_directories(path.parent_path());
        WriteFileAtomic(path, text);
      }
      ASSERT_TRUE(std::filesystem::exists(path)) << path;
      EXPECT_EQ(ReadFile(path), text) << path;
      ++compared;
    }
  }
  EXPECT_EQ(compared, 16);
}

TEST(RosWriter, MovesRoundTripThroughYaml) {
  const Program p = TwoArmProgram();
  const auto moves = RosMoves(p, "rx130b");
  ASSERT_EQ(moves.size(), 1u);
  const std::string yaml = RosTrajectoryToYaml(moves[0], RosVersion::kRos2, "test");
  RosVersion version = RosVersion::kRos1;
  const RosJointTrajectory back = RosTrajectoryFromYaml(yaml, "test.yaml", &version);
  EXPECT_EQ(version, RosVersion::kRos2);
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
  EXPECT_THROW(RosTrajectoryFromYaml("points: [1", "bad.yaml"), Error);
  std::string bad = yaml;
  bad.replace(bad.find("positions: ["), 12, "positions: [.nan, ");
  EXPECT_THROW(RosTrajectoryFromYaml(bad, "nan.yaml"), Error);
  // ROS 1 reads back the same.
  const std::string ros1 = RosTrajectoryToYaml(moves[0], RosVersion::kRos1, "test");
  EXPECT_THAT(ros1, HasSubstr("secs:"));
  EXPECT_EQ(RosTrajectoryFromYaml(ros1, "ros1.yaml", &version).points.size(), 11u);
  EXPECT_EQ(version, RosVersion::kRos1);
}

// The ROS 2 file in trajectory_msgs/msg/JointTrajectory's field layout, read with yaml-cpp as
// ros2 topic pub reads it: header {stamp {sec, nanosec}, frame_id}, joint_names, points
// {positions, velocities, accelerations, effort, time_from_start {sec, nanosec}}.
TEST(RosWriter, Ros2LayoutIsTheMessages) {
  const Program p = TwoArmProgram();
  const auto moves = RosMoves(p, "tx90l");
  ASSERT_EQ(moves.size(), 1u);
  const YAML::Node m = YAML::Load(RosTrajectoryToYaml(moves[0], RosVersion::kRos2, "x"));
  EXPECT_EQ(m["header"]["stamp"]["sec"].as<int>(), 0);
  EXPECT_EQ(m["header"]["stamp"]["nanosec"].as<int>(), 0);
  EXPECT_EQ(m["header"]["frame_id"].as<std::string>(), "world");
  EXPECT_EQ(m["joint_names"].as<std::vector<std::string>>(), p.arms[1].joint_names);
  ASSERT_EQ(m["points"].size(), 11u);
  for (std::size_t k = 0; k < 11; ++k) {
    const YAML::Node pt = m["points"][k];
    EXPECT_EQ(pt["positions"].size(), 6u);
    EXPECT_EQ(pt["velocities"].size(), 6u);
    EXPECT_TRUE(pt["accelerations"].IsSequence());
    EXPECT_TRUE(pt["effort"].IsSequence());
    // From the step's start (2 s into the program), not the program's.
    const double t = pt["time_from_start"]["sec"].as<double>() +
                     1e-9 * pt["time_from_start"]["nanosec"].as<double>();
    EXPECT_NEAR(t, 0.1 * k, 1e-9);
  }
  for (const auto& key : {"sec", "nanosec"}) EXPECT_TRUE(m["points"][3]["time_from_start"][key]);
}

TEST(RosWriter, EventsNameGraspsReleasesAndWaits) {
  Program p = TwoArmProgram();
  p.arms[1].steps[1].after.push_back({"rx130b", 0});
  const YAML::Node rx = YAML::Load(RosEventsToYaml(p, "rx130b"));
  ASSERT_EQ(rx["events"].size(), 3u);
  EXPECT_EQ(rx["events"][1]["type"].as<std::string>(), "grasp");
  EXPECT_EQ(rx["events"][1]["object"].as<std::string>(), "fuse1");
  EXPECT_EQ(rx["events"][2]["hole"].as<std::string>(), "stand1/h2");
  const YAML::Node tx = YAML::Load(RosEventsToYaml(p, "tx90l"));
  EXPECT_EQ(tx["events"][0]["wait_for"]["arm"].as<std::string>(), "rx130b");
  EXPECT_EQ(tx["events"][0]["wait_for"]["step"].as<int>(), 2);
  EXPECT_EQ(tx["events"][1]["after"][0]["step"].as<int>(), 0);
}

TEST(RosWriter, CombinedFileHasOneTimeBase) {
  const Program p = TwoArmProgram();
  const RosJointTrajectory all = RosCombined(p);
  ASSERT_EQ(all.joint_names.size(), 12u);
  EXPECT_EQ(all.joint_names[6], "tx90l_j1");
  EXPECT_NEAR(all.points.back().time_from_start, 3.0, 1e-12);
  // At t = 2.5 s rx stands where its move ended, tx is half way.
  for (const auto& pt : all.points) {
    if (std::abs(pt.time_from_start - 2.5) > 1e-9) continue;
    EXPECT_NEAR(pt.positions[0], p.arms[0].steps[0].trajectory.q.back()[0], 1e-12);
    EXPECT_NEAR(pt.positions[7], p.arms[1].home[1] + 0.05, 1e-12);
  }
  testing::TestDir dir;
  const auto files = WriteRosTrajectories(dir.path(), p);
  EXPECT_EQ(files.size(), 8u);  // per arm a move in ROS 2 and 1 and its events; combined twice
  std::ifstream in(dir.path() / "combined.yaml");
  std::stringstream text;
  text << in.rdbuf();
  EXPECT_EQ(RosTrajectoryFromYaml(text.str(), "combined.yaml").points.size(), all.points.size());
}

}  // namespace
}  // namespace bodyspace::io
