// The whole pipeline on a cell of two other makers' arms, loaded from their descriptions as
// shipped (hw/data/mixed_cell: an ABB IRB 2400 and a UR5 with its offset wrist): babble,
// train-body, calibrate, train-space, scene, plan, sim, through the stage commands a user runs.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <random>
#include <string>

#include "io/cell.h"
#include "io/json_fields.h"
#include "tests/io/command_run.h"

namespace bodyspace::plan {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

using bodyspace::testing::CommandRun;
CommandRun Bodyspace(const std::string& args) {
  return bodyspace::testing::RunStageCommand("bodyspace", args);
}

TEST(MakerCellPipeline, TwoMakersArmsRunTheWholePipelineToAProgramThatPassesTheSimulator) {
  for (const char* stage : {"babble", "train-body", "calibrate", "train-space", "plan", "sim"}) {
    if (!fs::exists(fs::path(BODYSPACE_TEST_BIN_DIR) / (std::string("bodyspace-") + stage))) {
      GTEST_SKIP() << "bodyspace-" << stage << " is not built";
    }
  }
  std::random_device rd;
  const fs::path out = fs::temp_directory_path() / ("bodyspace_maker_cell_" + std::to_string(rd()));
  fs::create_directories(out);
  const std::string cell = io::DataDirectory() + "/mixed_cell/cell.json";
  const std::string o = out.string();
  const auto run = [&](const std::string& args) {
    const CommandRun r = Bodyspace(args);
    EXPECT_EQ(r.status, 0) << "bodyspace " << args << "\n" << r.output;
    return r;
  };
  for (const std::string arm : {"irb2400", "ur5"}) {
    run("babble --cell " + cell + " --arm " + arm + " --samples 2000 --seed 2 --out " + o + "/" +
        arm + "/babble");
    run("train-body --log " + o + "/" + arm + "/babble --out " + o + "/models/" + arm +
        "/body --time-budget 12");
    run("calibrate --cell " + cell + " --log " + o + "/" + arm + "/babble --out " + o + "/models/" +
        arm + "/calibration");
    run("train-space --cloud " + o + "/" + arm + "/babble/tcp.pcd --out " + o + "/models/" + arm +
        "/space");
  }
  run("scene --cell " + cell + " --kind scattered --seed 3 --out " + o + "/scene.json");
  const CommandRun plan = run("plan --cell " + cell + " --models " + o + "/models --scene " + o +
                              "/scene.json --out " + o + "/plan");
  EXPECT_THAT(plan.output, HasSubstr("verified by the cell simulator"));
  // Both arms run on ROS: their trajectories are written, no VAL3 application.
  EXPECT_TRUE(fs::exists(out / "plan/ros/ur5"));
  EXPECT_FALSE(fs::exists(out / "plan/val3"));
  const CommandRun sim = run("sim --cell " + cell + " --scene " + o + "/scene.json --program " + o +
                             "/plan/program.json --out " + o + "/sim");
  EXPECT_THAT(sim.output, HasSubstr("sim: ok"));
  // Both arms worked: each has motion in the program.
  const nlohmann::json program = io::ReadJsonFile(o + "/plan/program.json");
  const std::string text = program.dump();
  EXPECT_THAT(text, HasSubstr("\"irb2400\""));
  EXPECT_THAT(text, HasSubstr("\"ur5\""));
  std::error_code ec;
  fs::remove_all(out, ec);
}

}  // namespace
}  // namespace bodyspace::plan
