#include "plan/plan_stage.h"

#include <gtest/gtest.h>

#include <fstream>

#include "datasets/scene_generator.h"
#include "hw/sim.h"
#include "io/error.h"
#include "io/manifest.h"
#include "io/program.h"
#include "io/ros_trajectory_writer.h"
#include "io/space_map_format.h"
#include "io/val3_writer.h"
#include "tests/io/test_dir.h"
#include "tests/plan/plan_fixture.h"

namespace bodyspace::plan {
namespace {

// MODELS_DIR as `bodyspace plan` reads it: <arm>/body (weights file) and <arm>/space (artifact).
void WriteModelsDir(const std::filesystem::path& dir, const std::vector<ArmModels>& models) {
  for (const ArmModels& m : models) {
    std::filesystem::create_directories(dir / m.arm);
    io::WriteBodyModel((dir / m.arm / "body").string(), m.body.ToData());
    io::ArtifactWriter writer(dir / m.arm / "space", io::kSpaceMapKind, false);
    io::WriteSpaceMapFiles(writer.PathFor(io::kSpaceMapNodesFile).parent_path(), m.map.ToFiles());
    writer.manifest().metrics = {{"format", io::kSpaceMapFormat}, {"arm", m.arm}};
    writer.Commit();
  }
}

TEST(PlanStage, WritesAVerifiedProgramAndEveryRobotFormat) {
  const auto& f = testing::Reference();
  bodyspace::testing::TestDir dir;
  WriteModelsDir(dir.path() / "models", f.models);
  datasets::SceneOptions so;
  so.kind = datasets::LayoutKind::kStructured;
  so.seed = 107;
  io::Scene scene;
  ASSERT_TRUE(datasets::GenerateScene(f.cell, so, &scene).success);
  io::WriteScene(dir / "scene.json", scene);

  PlanStageOptions o;
  o.models_dir = (dir.path() / "models").string();
  o.scene_path = dir / "scene.json";
  o.out_dir = dir / "plan";
  const VerifiedPlan v = RunPlanStage(o);
  ASSERT_TRUE(v.verified) << v.BriefReport();
  const std::filesystem::path out = o.out_dir;
  io::ReadAndVerifyArtifact(out, "plan");
  // The program as written passes the simulator again.
  const io::Program program = io::ReadProgram((out / "program.json").string());
  EXPECT_TRUE(hw::Simulate(f.cell, scene, program).ok());
  std::ifstream report_file(out / "report.json");
  const nlohmann::json report = nlohmann::json::parse(report_file);
  EXPECT_EQ(report["insertions"], v.plan.insertions);
  EXPECT_TRUE(report["verified"].get<bool>());
  EXPECT_TRUE(report.contains("unreachable_parts"));
  for (const char* arm : {"rx130b", "tx90l"}) {
    const std::string app = io::Val3ApplicationName(arm);
    EXPECT_TRUE(std::filesystem::exists(out / "val3" / app / (app + ".pjx"))) << app;
    EXPECT_TRUE(std::filesystem::exists(out / "val3" / app / "start.pgx"));
    EXPECT_TRUE(std::filesystem::is_directory(out / "ros" / arm));
  }
  std::ifstream combined(out / "ros" / "combined.yaml");
  std::stringstream text;
  text << combined.rdbuf();
  const io::RosJointTrajectory all = io::RosTrajectoryFromYaml(text.str(), "combined.yaml");
  EXPECT_NEAR(all.points.back().time_from_start, program.Makespan(), 1e-6);
  EXPECT_TRUE(std::filesystem::exists(out / "figures" / "gantt.png"));
  EXPECT_TRUE(std::filesystem::exists(out / "figures" / "decision_1.png"));
  // An existing plan is not overwritten unless asked.
  EXPECT_THROW(RunPlanStage(o), Error);
}

TEST(PlanStage, MissingModelsNameTheArm) {
  bodyspace::testing::TestDir dir;
  PlanStageOptions o;
  o.models_dir = dir / "nothing";
  o.scene_path = dir / "scene.json";
  o.out_dir = dir / "plan";
  io::WriteScene(o.scene_path, io::Scene{});
  try {
    RunPlanStage(o);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("rx130b"), std::string::npos) << e.what();
  }
  PlanStageOptions bad = o;
  bad.planning.planner.motion.threshold = -1;
  std::string error;
  EXPECT_FALSE(bad.IsValid(&error));
  EXPECT_NE(error.find("motion.threshold"), std::string::npos) << error;
}

}  // namespace
}  // namespace bodyspace::plan
