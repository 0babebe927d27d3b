#include "hw/deploy.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "hw/cell.h"
#include "hw/val3_export.h"
#include "io/atomic_file.h"
#include "io/error.h"
#include "io/manifest.h"
#include "io/program.h"
#include "io/val3_writer.h"
#include "tests/io/program_fixture.h"
#include "tests/io/test_dir.h"

namespace bodyspace::hw {
namespace {
namespace fs = std::filesystem;
using namespace bodyspace::io;
using ::testing::HasSubstr;

// rx130b makes one move; tx90l waits for it.
Program SmallProgram() {
  Program p = bodyspace::testing::TwoArmsAtHome('b');
  // The reference cell's joint names (the tool comes from its URDFs).
  for (ArmProgram& a : p.arms) a.joint_names = Cell::Load().arm(a.name).model.joint_names();
  ProgramStep move;
  move.index = 0;
  move.type = StepType::kMove;
  for (int k = 0; k <= 4; ++k) {
    ProgramJoints q = p.arms[0].home;
    q[0] += 0.01 * k;
    move.trajectory.t.push_back(0.25 * k);
    move.trajectory.q.push_back(q);
  }
  move.t_end = 1.0;
  p.arms[0].steps.push_back(move);
  ProgramStep wait;
  wait.index = 0;
  wait.type = StepType::kWait;
  wait.t_end = 1.0;
  wait.wait_arm = "rx130b";
  wait.wait_step = 0;
  p.arms[1].steps.push_back(wait);
  return p;
}

std::string WritePlan(const testing::TestDir& dir, const Program& program) {
  const std::string out = dir / "plan";
  ArtifactWriter writer(out, "plan", false);
  WriteProgram(writer.PathFor("program.json").string(), program);
  writer.manifest().producer.options = {{"speed_override", 0.4}};
  writer.Commit();
  return out;
}

DeployOptions Options(const testing::TestDir& dir, const std::string& plan) {
  DeployOptions o;
  o.plan_dir = plan;
  o.arm = "rx130b";
  o.to_dir = dir / "usrapp";
  return o;
}

TEST(Deploy, LaysOutTheApplicationAsUsrappHoldsIt) {
  testing::TestDir dir;
  const Program program = SmallProgram();
  const DeploySummary s = RunDeploy(Options(dir, WritePlan(dir, program)));
  EXPECT_EQ(s.application, "bsRx130b");
  EXPECT_EQ(s.folder, fs::path(dir / "usrapp") / "bsRx130b");
  EXPECT_DOUBLE_EQ(s.speed_percent, 40.0);  // the plan's speed override
  // Exactly the writer's files: the project, its data and the four programs, nothing else.
  Val3ExportOptions v;
  v.speed_percent = 40.0;
  const auto expected =
      Val3Application(program, "rx130b", Val3OptionsFor(Cell::Load(), program, v));
  int count = 0;
  for (const auto& e : fs::directory_iterator(s.folder)) {
    ++count;
    const std::string name = e.path().filename().string();
    ASSERT_TRUE(expected.count(name)) << name;
    EXPECT_EQ(ReadFile(e.path()), expected.at(name));
  }
  EXPECT_EQ(count, 8);
  for (const char* f : {"bsRx130b.pjx", "bsRx130b.dtx", "start.pgx", "stop.pgx"}) {
    EXPECT_TRUE(fs::exists(s.folder / f)) << f;
  }
  // Every file the project names is in the folder.
  const std::string pjx = ReadFile(s.folder / "bsRx130b.pjx");
  for (const char* f : {"start.pgx", "stop.pgx", "setStep.pgx", "readPeer.pgx", "waitPeer.pgx",
                        "fail.pgx", "bsRx130b.dtx"}) {
    EXPECT_THAT(pjx, HasSubstr(std::string("file=\"") + f + "\""));
  }
  EXPECT_THAT(s.TransferSteps(), HasSubstr("/usr/usrapp/"));
  EXPECT_THAT(s.TransferSteps(), HasSubstr("tx90l"));  // the peer to deploy too
  // Nothing staged is left behind.
  int entries = 0;
  for (const auto& e : fs::directory_iterator(dir / "usrapp")) entries += e.is_directory();
  EXPECT_EQ(entries, 1);
}

TEST(Deploy, RefusesToOverwriteUnlessTold) {
  testing::TestDir dir;
  const std::string plan = WritePlan(dir, SmallProgram());
  DeployOptions o = Options(dir, plan);
  RunDeploy(o);
  EXPECT_THAT([&] { RunDeploy(o); }, ::testing::ThrowsMessage<Error>(HasSubstr("--overwrite")));
  o.overwrite = true;
  o.speed_percent = 10.0;
  const DeploySummary s = RunDeploy(o);
  EXPECT_THAT(ReadFile(s.folder / "bsRx130b.dtx"), HasSubstr("vel=\"10\""));
}

TEST(Deploy, FlagsOverrideTheCellsWiring) {
  testing::TestDir dir;
  DeployOptions o = Options(dir, WritePlan(dir, SmallProgram()));
  const DeploySummary defaults = RunDeploy(o);
  const std::string dtx = ReadFile(defaults.folder / "bsRx130b.dtx");
  // The reference cell has no controller_io: the default CS8 wiring.
  EXPECT_THAT(dtx, HasSubstr("ioLink=\"BasicIO-1\\%Q0\""));
  EXPECT_THAT(dtx, HasSubstr("link=\"BasicIO-2\\%Q15\""));
  EXPECT_THAT(dtx, HasSubstr("link=\"BasicIO-2\\%I15\""));
  o.overwrite = true;
  o.gripper_output = "BasicIO-1\\%Q3";
  o.part_present_input = "BasicIO-1\\%I5";
  o.step_outputs = IoBlock{"FIO-1", 8};
  o.peer_inputs["tx90l"] = IoBlock{"FIO-1", 16};
  const DeploySummary s = RunDeploy(o);
  const std::string changed = ReadFile(s.folder / "bsRx130b.dtx");
  EXPECT_THAT(changed, HasSubstr("ioLink=\"BasicIO-1\\%Q3\""));
  EXPECT_THAT(changed, HasSubstr("link=\"BasicIO-1\\%I5\""));
  EXPECT_THAT(changed, HasSubstr("link=\"FIO-1\\%Q8\""));
  EXPECT_THAT(changed, HasSubstr("link=\"FIO-1\\%Q23\""));
  EXPECT_THAT(changed, HasSubstr("link=\"FIO-1\\%I31\""));
  EXPECT_THAT(s.TransferSteps(), HasSubstr("FIO-1\\%Q8"));
  // Wiring that cannot be: the peer's counter on the part-present input.
  o.peer_inputs["tx90l"] = IoBlock{"BasicIO-1", 0};
  o.part_present_input = "BasicIO-1\\%I3";
  EXPECT_THAT([&] { RunDeploy(o); }, ::testing::ThrowsMessage<Error>(HasSubstr("used twice")));
  o.gripper_output = "BasicIO-1\\%O0";
  std::string error;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_THAT(error, HasSubstr("no CS8 output"));
}

TEST(Deploy, ValidatesThePlan) {
  testing::TestDir dir;
  DeployOptions o = Options(dir, dir / "nowhere");
  EXPECT_THAT([&] { RunDeploy(o); },
              ::testing::ThrowsMessage<Error>(HasSubstr("no such plan directory")));
  fs::create_directories(dir / "empty");
  o.plan_dir = dir / "empty";
  EXPECT_THAT([&] { RunDeploy(o); },
              ::testing::ThrowsMessage<Error>(HasSubstr("program.json: missing")));

  Program one = SmallProgram();
  one.arms.erase(one.arms.begin());  // tx90l only, its wait now names an unknown arm
  one.arms[0].steps.clear();
  o.plan_dir = WritePlan(dir, one);
  EXPECT_THAT([&] { RunDeploy(o); }, ::testing::ThrowsMessage<Error>(HasSubstr(
                                         "no program for arm \"rx130b\" (the plan has: tx90l)")));

  // A program changed after planning fails the manifest's hash check.
  testing::TestDir dir2;
  const std::string plan = WritePlan(dir2, SmallProgram());
  WriteFileAtomic(fs::path(plan) / "program.json", ReadFile(fs::path(plan) / "program.json") + " ");
  EXPECT_THROW(RunDeploy(Options(dir2, plan)), Error);
  EXPECT_FALSE(fs::exists(dir2 / "usrapp/bsRx130b"));
}

}  // namespace
}  // namespace bodyspace::hw
