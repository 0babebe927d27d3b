#include "datasets/driver_babbler.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <array>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "datasets/babble_stage.h"
#include "hw/geometry.h"
#include "hw/simulated_arm_driver.h"
#include "io/error.h"
#include "io/manifest.h"
#include "tests/hw/fake_controller.h"
#include "tests/io/command_run.h"
#include "tests/io/test_dir.h"

namespace bodyspace::datasets {
namespace {
using testing::FakeController;
using testing::FakeControllerOptions;
using ::testing::HasSubstr;

const hw::Cell& ReferenceCell() {
  static const hw::Cell cell = hw::Cell::Load();
  return cell;
}

FakeControllerOptions ControllerAtHome(const std::string& arm_name = "tx90l") {
  const hw::Arm& arm = ReferenceCell().arm(arm_name);
  FakeControllerOptions o;
  o.start = arm.home();
  o.max_velocity = arm.model.max_velocity();
  return o;
}

BabbleStageOptions RealArmOptions(const FakeController& controller, const std::string& out) {
  BabbleStageOptions o;
  o.babble.arm = "tx90l";
  o.babble.samples = 40;
  o.babble.show_progress = false;
  o.driver = BabbleDriver::kSimpleMessage;
  o.simple_message = controller.DriverOptions();
  o.out_dir = out;
  return o;
}

// The artifact of a run that ended early is as valid as a complete one.
io::BabbleLog ReadPartial(const std::string& dir, int expected_samples) {
  const io::Manifest m = io::ReadAndVerifyArtifact(dir, "babble");
  EXPECT_EQ(m.metrics["complete"], false);
  EXPECT_EQ(m.metrics["samples"], expected_samples);
  const hw::Arm& arm = ReferenceCell().arm("tx90l");
  return io::ReadBabbleLog(dir + "/babble.csv",
                           io::JointBounds{arm.model.lower(), arm.model.upper()});
}

TEST(DriverBabbler, FullBabbleThroughTheFakeControllerWritesAValidLog) {
  testing::TestDir dir;
  FakeController controller(ControllerAtHome());
  const auto start = std::chrono::steady_clock::now();
  const BabbleSummary s = RunBabbleStage(RealArmOptions(controller, dir / "b"));
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  ASSERT_TRUE(s.IsSuccess()) << s.BriefReport();
  EXPECT_EQ(s.samples, 40);
  EXPECT_GE(s.points_sent, 1);
  EXPECT_EQ(controller.points_accepted(), s.points_sent);
  EXPECT_DOUBLE_EQ(s.speed_override, 0.25);  // the default 0.3 is capped for a real arm
  EXPECT_THAT(s.message, HasSubstr("capped"));
  for (const auto& p : controller.points()) EXPECT_FLOAT_EQ(p.velocity, 0.25f);
  const io::Manifest m = io::ReadAndVerifyArtifact(dir / "b", "babble");
  EXPECT_EQ(m.metrics["complete"], true);
  EXPECT_EQ(m.metrics["source"], "real arm");
  EXPECT_EQ(m.producer.options["real_arm"]["driver"], "simple-message");
  const hw::Arm& arm = ReferenceCell().arm("tx90l");
  const io::BabbleLog log = io::ReadBabbleLog(
      dir / "b/babble.csv", io::JointBounds{arm.model.lower(), arm.model.upper()});
  ASSERT_EQ(log.size(), 40);
  for (int i = 0; i < log.size(); ++i) {
    const hw::Joints q = log.q.row(i).transpose();
    // TCP from the true kinematics of the reported joints (float on the wire).
    EXPECT_LT((arm.TcpInWorld(q) - log.tcp.row(i).transpose()).norm(), 1e-9);
    EXPECT_TRUE(InBabbleVolume(ReferenceCell(), BabbleVolume{}, log.tcp.row(i).transpose(),
                               arm.ToolAxisInWorld(q)));
    if (i > 0) {
      // One sample per 0.1 s of the controller clock, on the first state (every 0.02 s) after it.
      EXPECT_GE(log.t[i] - log.t[i - 1], 0.1 - 0.02 - 1e-4);
    }
  }
  std::ifstream times(dir / "b/host_time.csv");
  int lines = 0;
  for (std::string line; std::getline(times, line);) ++lines;
  EXPECT_EQ(lines, 1 + log.size());
  std::cout << "babble of " << log.size() << " samples, " << s.points_sent
            << " points through the fake controller in " << wall << " s\n";
}

TEST(DriverBabbler, TrackerPositionsReplaceTheKinematicTcp) {
  testing::TestDir dir;
  // A tracker that saw the tool at x = 0.1 + t/100 (t on the UNIX clock, from now on).
  const double now =
      std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
  {
    std::ofstream out(dir / "tracker.csv");
    out.precision(17);
    out << "t,x,y,z\n";
    for (int k = 0; k < 3000; ++k) {
      const double t = now - 1.0 + 0.005 * k;
      out << t << "," << 0.1 + (t - now) / 100.0 << ",0.2,0.05\n";
    }
  }
  FakeController controller(ControllerAtHome());
  BabbleStageOptions o = RealArmOptions(controller, dir / "b");
  o.tracker_csv = dir / "tracker.csv";
  const BabbleSummary s = RunBabbleStage(o);
  ASSERT_TRUE(s.IsSuccess()) << s.BriefReport();
  const io::Manifest m = io::ReadAndVerifyArtifact(dir / "b", "babble");
  EXPECT_EQ(m.metrics["tcp_source"], "tracker");
  EXPECT_EQ(m.metrics["tracker_dropped"], 0);
  const io::BabbleLog log = io::ReadBabbleLog(dir / "b/babble.csv");
  ASSERT_EQ(log.size(), 40);
  for (int i = 0; i < log.size(); ++i) {
    EXPECT_NEAR(log.tcp(i, 0), 0.1, 0.1);  // the run lasts well under 10 s
    EXPECT_DOUBLE_EQ(log.tcp(i, 1), 0.2);
  }
  // A tracker file with a broken line fails naming file and line.
  std::ofstream(dir / "bad.csv") << "t,x,y,z\n1,2,3\n";
  BabbleStageOptions bad = RealArmOptions(controller, dir / "c");
  bad.tracker_csv = dir / "bad.csv";
  FakeController controller2(ControllerAtHome());
  bad.simple_message = controller2.DriverOptions();
  EXPECT_THAT([&] { RunBabbleStage(bad); },
              ::testing::ThrowsMessage<Error>(HasSubstr("bad.csv:2: expected 4 columns")));
  // ... and keeps the run's log, with the kinematic TCP.
  const io::Manifest kept = io::ReadAndVerifyArtifact(dir / "c", "babble");
  EXPECT_EQ(kept.metrics["tcp_source"], "kinematics");
  EXPECT_EQ(io::ReadBabbleLog(dir / "c/babble.csv").size(), 40);
}

TEST(DriverBabbler, DroppedConnectionKeepsAValidPartialLog) {
  testing::TestDir dir;
  FakeControllerOptions o = ControllerAtHome();
  o.drop_at_point = 3;
  FakeController controller(o);
  BabbleStageOptions so = RealArmOptions(controller, dir / "b");
  so.babble.samples = 100000;  // more than two moves can give
  const BabbleSummary s = RunBabbleStage(so);
  EXPECT_EQ(s.status, BabbleStatus::kDriverFailed);
  EXPECT_EQ(s.driver_status, "connection lost");
  EXPECT_EQ(s.points_sent, 2);
  EXPECT_THAT(s.BriefReport(), HasSubstr("connection lost"));
  ASSERT_GT(s.samples, 0);
  EXPECT_EQ(ReadPartial(dir / "b", s.samples).size(), s.samples);
}

TEST(DriverBabbler, RefusedPointKeepsAValidPartialLog) {
  testing::TestDir dir;
  FakeControllerOptions o = ControllerAtHome();
  o.refuse_at_point = 2;
  FakeController controller(o);
  BabbleStageOptions so = RealArmOptions(controller, dir / "b");
  so.babble.samples = 100000;
  const BabbleSummary s = RunBabbleStage(so);
  EXPECT_EQ(s.status, BabbleStatus::kDriverFailed);
  EXPECT_EQ(s.driver_status, "point refused");
  EXPECT_THAT(s.message, HasSubstr("refused trajectory point 1"));
  ASSERT_GT(s.samples, 0);
  EXPECT_EQ(ReadPartial(dir / "b", s.samples).size(), s.samples);
}

TEST(DriverBabbler, UnansweringControllerTimesOut) {
  testing::TestDir dir;
  FakeControllerOptions o = ControllerAtHome();
  o.silent_at_point = 2;
  FakeController controller(o);
  BabbleStageOptions so = RealArmOptions(controller, dir / "b");
  so.babble.samples = 100000;
  so.simple_message.reply_timeout = 0.3;
  const auto start = std::chrono::steady_clock::now();
  const BabbleSummary s = RunBabbleStage(so);
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_EQ(s.status, BabbleStatus::kDriverFailed);
  EXPECT_EQ(s.driver_status, "controller timeout");
  EXPECT_THAT(s.message, HasSubstr("stopped answering"));
  EXPECT_LT(wall, 3.0);
  ASSERT_GT(s.samples, 0);
  ReadPartial(dir / "b", s.samples);
}

TEST(DriverBabbler, FailureBeforeAnySampleWritesNoArtifact) {
  testing::TestDir dir;
  FakeControllerOptions o = ControllerAtHome();
  // Start outside the babbling volume (home is beside the tray) and refuse the first point.
  o.refuse_at_point = 1;
  FakeController controller(o);
  EXPECT_THAT([&] { RunBabbleStage(RealArmOptions(controller, dir / "b")); },
              ::testing::ThrowsMessage<Error>(HasSubstr("nothing recorded")));
  EXPECT_FALSE(std::filesystem::exists(dir / "b"));
}

TEST(DriverBabbler, DryRunSendsNothing) {
  testing::TestDir dir;
  FakeController controller(ControllerAtHome());
  BabbleStageOptions so = RealArmOptions(controller, dir / "b");
  so.dry_run = true;
  std::ostringstream out;
  so.dry_run_out = &out;
  const BabbleSummary s = RunBabbleStage(so);
  EXPECT_TRUE(s.IsSuccess()) << s.BriefReport();
  EXPECT_THAT(out.str(), HasSubstr("dry run: nothing is sent to 127.0.0.1"));
  EXPECT_THAT(out.str(), HasSubstr("JOINT_TRAJ_PT seq=0 q_rad=["));
  EXPECT_THAT(out.str(), HasSubstr("velocity=0.25"));
  EXPECT_EQ(controller.connections(), 0);
  EXPECT_EQ(controller.messages_received(), 0);
  EXPECT_FALSE(std::filesystem::exists(dir / "b"));
}

TEST(DriverBabbler, RefusesToStartInTheTable) {
  const hw::Arm& arm = ReferenceCell().arm("tx90l");
  hw::SimulatedArmDriverOptions so;
  so.start = arm.home();
  (*so.start)[1] = 1.9;  // shoulder far forward: the arm reaches down into the table
  (*so.start)[2] = 0.3;
  ASSERT_FALSE(UnsafeReason(ReferenceCell(), arm, BabbleOptions{}, DriverBabbleOptions{}, *so.start)
                   .empty());
  hw::SimulatedArmDriver driver(arm, so);
  BabbleOptions b;
  b.arm = "tx90l";
  b.show_progress = false;
  io::BabbleLog log;
  const BabbleSummary s = RunDriverBabble(ReferenceCell(), b, DriverBabbleOptions{}, &driver, &log);
  EXPECT_EQ(s.status, BabbleStatus::kUnsafeStart);
  EXPECT_THAT(s.message, HasSubstr("jog it"));
  EXPECT_EQ(driver.points_received(), 0);
  EXPECT_EQ(log.size(), 0);
}

TEST(DriverBabbler, GoalsAndPathsStayOutOfKeepOutBoxes) {
  io::CellDescription d = ReferenceCell().description();
  // A pillar over the tray's far half: babbling must work around it.
  d.keep_out.push_back({"pillar", Eigen::Vector3d(0.25, 0.1, 0.0), Eigen::Vector3d(0.5, 0.5, 2.0)});
  const hw::Cell cell = hw::Cell::FromDescription(d);
  const hw::Arm& arm = cell.arm("tx90l");
  hw::SimulatedArmDriver driver(arm);
  BabbleOptions b;
  b.arm = "tx90l";
  b.samples = 60;
  b.show_progress = false;
  DriverBabbleOptions o;
  io::BabbleLog log;
  const BabbleSummary s = RunDriverBabble(cell, b, o, &driver, &log);
  ASSERT_TRUE(s.IsSuccess()) << s.BriefReport();
  EXPECT_GT(s.goals_rejected, 0);  // the pillar was in the way
  const hw::Box pillar{d.keep_out[0].min, d.keep_out[0].max};
  for (int i = 0; i < log.size(); ++i) {
    for (const hw::Capsule& c : arm.CapsulesInWorld(log.q.row(i).transpose())) {
      EXPECT_GE(hw::CapsuleBoxDistance(c, pillar), o.keep_out_margin - 1e-9);
    }
  }
  EXPECT_THAT(UnsafeReason(cell, arm, b, o,
                           hw::Joints(log.q.row(0).transpose()) + hw::Joints::Constant(0.0))
                  .empty(),
              true);
}

// The command line: exit status and what it prints, stdout and stderr.
using bodyspace::testing::CommandRun;
CommandRun RunBabbleCommand(const std::string& args) {
  return bodyspace::testing::RunStageCommand("bodyspace-babble", args);
}

TEST(DriverBabbler, CommandExitsNonZeroAndKeepsThePartialLog) {
  if (!std::filesystem::exists(std::filesystem::path(BODYSPACE_TEST_BIN_DIR) /
                               "bodyspace-babble")) {
    GTEST_SKIP() << "bodyspace-babble is not built";
  }
  testing::TestDir dir;
  auto args = [&](const FakeController& c, const std::string& out, int samples) {
    return "--driver simple-message --host 127.0.0.1 --port " + std::to_string(c.motion_port()) +
           " --state-port " + std::to_string(c.state_port()) + " --arm tx90l --samples " +
           std::to_string(samples) +
           " --reply-timeout 0.5 --state-timeout 0.5 --feedback-time --out " + out;
  };
  {
    FakeController ok(ControllerAtHome());
    const CommandRun r = RunBabbleCommand(args(ok, dir / "ok", 30));
    EXPECT_EQ(r.status, 0) << r.output;
    EXPECT_THAT(r.output, HasSubstr("babble tx90l: 30 samples"));
  }
  {
    FakeControllerOptions o = ControllerAtHome();
    o.drop_at_point = 3;
    FakeController drop(o);
    const CommandRun r = RunBabbleCommand(args(drop, dir / "drop", 100000));
    EXPECT_EQ(r.status, 1) << r.output;
    EXPECT_THAT(r.output, HasSubstr("bodyspace babble: error: babble tx90l: driver failed "
                                    "(connection lost)"));
    EXPECT_THAT(r.output, HasSubstr("complete = false"));
    io::ReadAndVerifyArtifact(dir / "drop", "babble");
  }
}

TEST(DriverBabbler, OptionsAreChecked) {
  BabbleStageOptions o;
  o.babble.arm = "tx90l";
  o.driver = BabbleDriver::kSimpleMessage;
  o.out_dir = "x";
  std::string error;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_THAT(error, HasSubstr("host"));
  o.simple_message.host = "ctrl";
  EXPECT_TRUE(o.IsValid(&error)) << error;
  o.real.max_speed_override = 1.5;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_THAT(error, HasSubstr("max_speed_override"));
  o.real.max_speed_override = 0.25;
  o.import_csv = "log.csv";
  EXPECT_FALSE(o.IsValid(&error));
  o.import_csv.clear();
  o.driver = BabbleDriver::kSimulation;
  o.tracker_csv = "tracker.csv";
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_THAT(error, HasSubstr("--driver simple-message"));
}

}  // namespace
}  // namespace bodyspace::datasets
