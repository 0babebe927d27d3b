#include "hw/sim_stage.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "hw/sim_program_builder.h"
#include "io/error.h"
#include "io/manifest.h"
#include "io/program.h"
#include "io/scene.h"
#include "io/sim_report.h"
#include "tests/io/command_run.h"
#include "tests/io/test_dir.h"

namespace bodyspace::hw {
namespace {
using ::testing::HasSubstr;
namespace fs = std::filesystem;

const Cell& ReferenceCell() {
  static const Cell cell = Cell::Load();
  return cell;
}

io::Scene OneFuse() {
  io::Scene scene;
  io::SceneObject fuse;
  fuse.id = "fuse1";
  fuse.kind = "fuse-14x51";
  fuse.position = Eigen::Vector3d(0.22, -0.16, 0.0);
  scene.objects = {fuse};
  return scene;
}

// Both arms into the shared band at once: unsafe.
io::Program Collision() {
  ProgramBuilder b(ReferenceCell(), OneFuse());
  b.MoveToTcp("rx130b", Eigen::Vector3d(0.08, 0.09, 0.15));
  b.MoveToTcp("tx90l", Eigen::Vector3d(0.08, 0.15, 0.15));
  return b.Build();
}

struct Files {
  testing::TestDir dir;
  std::string scene, program, out;
  Files(const io::Program& p) {
    scene = dir / "scene.json";
    program = dir / "program.json";
    out = dir / "report";
    io::WriteScene(scene, OneFuse());
    io::WriteProgram(program, p);
  }
};

TEST(SimStage, WritesTheReportArtifactForAnUnsafeProgram) {
  Files f(Collision());
  SimStageOptions o;
  o.scene_path = f.scene;
  o.program_path = f.program;
  o.out_dir = f.out;
  const SimulationSummary s = RunSimStage(o);
  EXPECT_EQ(s.status, SimStatus::kUnsafe);
  const io::Manifest m = io::ReadAndVerifyArtifact(f.out, io::kSimReportKind);
  EXPECT_EQ(m.metrics.at("verdict"), "unsafe");
  EXPECT_EQ(m.inputs.size(), 3u);
  const io::SimReport r = io::ReadSimReport((fs::path(f.out) / io::kSimReportFileName).string());
  EXPECT_EQ(r.verdict, io::SimVerdict::kUnsafe);
  ASSERT_FALSE(r.violations.empty());
  EXPECT_EQ(r.violations[0].kind, io::ViolationKind::kArmArm);
  EXPECT_GT(fs::file_size(fs::path(f.out) / "top_view.png"), 1000u);
  EXPECT_GT(fs::file_size(fs::path(f.out) / "gantt.png"), 1000u);
  // An existing report is kept unless told to overwrite.
  EXPECT_THROW(RunSimStage(o), Error);
  o.overwrite = true;
  EXPECT_NO_THROW(RunSimStage(o));
}

TEST(SimStage, BrokenInputsFailWithTheReadersMessage) {
  Files f(Collision());
  {
    std::ofstream broken(f.program);
    broken << R"({"format": "bodyspace.program/1", "cell": "reference-cell", "arms": []})";
  }
  SimStageOptions o;
  o.scene_path = f.scene;
  o.program_path = f.program;
  o.out_dir = f.out;
  try {
    RunSimStage(o);
    FAIL() << "broken program accepted";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("program.json"));
    EXPECT_THAT(e.what(), HasSubstr("scene_sha256"));
  }
  EXPECT_FALSE(fs::exists(f.out));
  SimStageOptions missing = o;
  missing.scene_path.clear();
  std::string error;
  EXPECT_FALSE(missing.IsValid(&error));
  EXPECT_THAT(error, HasSubstr("scene_path"));
}

// The command line: exit status and the one line naming the first violation.
using bodyspace::testing::CommandRun;
CommandRun RunCommand(const std::string& args) {
  return bodyspace::testing::RunStageCommand("bodyspace-sim", args);
}

TEST(SimCommand, ExitsNonZeroNamingTheFirstViolation) {
  if (!fs::exists(fs::path(BODYSPACE_TEST_BIN_DIR) / "bodyspace-sim")) {
    GTEST_SKIP() << "bodyspace-sim is not built";
  }
  Files f(Collision());
  const CommandRun unsafe =
      RunCommand("--scene " + f.scene + " --program " + f.program + " --out " + f.out);
  EXPECT_EQ(unsafe.status, 3) << unsafe.output;
  EXPECT_THAT(unsafe.output, HasSubstr("bodyspace sim: unsafe: t = "));
  EXPECT_THAT(unsafe.output, HasSubstr("rx130b"));
  EXPECT_TRUE(fs::exists(fs::path(f.out) / "report.json"));

  ProgramBuilder b(ReferenceCell(), OneFuse());
  b.MoveToTcp("rx130b", Eigen::Vector3d(0.15, -0.05, 0.15));
  io::WriteProgram(f.program, b.Build());
  const CommandRun ok = RunCommand("--scene " + f.scene + " --program " + f.program + " --out " +
                                   f.out + " --overwrite");
  EXPECT_EQ(ok.status, 0) << ok.output;
  EXPECT_THAT(ok.output, HasSubstr("sim: ok"));
  // One arm twice slower: still safe (it is alone in the tray); a slowed arm must exist.
  const CommandRun slow = RunCommand("--scene " + f.scene + " --program " + f.program + " --out " +
                                     f.out + " --overwrite --slow rx130b=2");
  EXPECT_EQ(slow.status, 0) << slow.output;
  const CommandRun nobody = RunCommand("--scene " + f.scene + " --program " + f.program +
                                       " --out " + f.out + " --overwrite --slow nobody=2");
  EXPECT_EQ(nobody.status, 3) << nobody.output;
  EXPECT_THAT(nobody.output, HasSubstr("arm_time_scale names arm \"nobody\""));
  const CommandRun malformed = RunCommand("--scene " + f.scene + " --program " + f.program +
                                          " --out " + f.out + " --overwrite --slow rx130b");
  EXPECT_EQ(malformed.status, 1) << malformed.output;
  EXPECT_THAT(malformed.output, HasSubstr("expected ARM=FACTOR"));

  {
    std::ofstream broken(f.program);
    broken << "{\"format\": \"bodyspace.program/1\",";
  }
  const CommandRun bad = RunCommand("--scene " + f.scene + " --program " + f.program + " --out " +
                                    f.out + " --overwrite");
  EXPECT_EQ(bad.status, 1) << bad.output;
  EXPECT_THAT(bad.output, HasSubstr("program.json: invalid JSON"));
}

}  // namespace
}  // namespace bodyspace::hw
