// `bodyspace plan --strategy engineered`: the same outputs as the neural planner, no models.
#include <gtest/gtest.h>

#include <fstream>

#include "datasets/scene_generator.h"
#include "hw/sim.h"
#include "io/error.h"
#include "io/manifest.h"
#include "io/program.h"
#include "io/val3_writer.h"
#include "plan/plan_stage.h"
#include "tests/io/test_dir.h"

namespace bodyspace::plan {
namespace {

TEST(EngineeredStage, WritesAVerifiedProgramAndEveryRobotFormatWithoutModels) {
  const hw::Cell cell = hw::Cell::Load();
  bodyspace::testing::TestDir dir;
  datasets::SceneOptions so;
  so.kind = datasets::LayoutKind::kStructured;
  so.seed = 107;
  io::Scene scene;
  ASSERT_TRUE(datasets::GenerateScene(cell, so, &scene).success);
  io::WriteScene(dir / "scene.json", scene);

  PlanStageOptions o;
  o.strategy = PlanStrategy::kEngineered;
  o.engineered.planner.cell.kinematics = EngineeredKinematics::kExact;
  o.scene_path = dir / "scene.json";
  o.out_dir = dir / "plan";
  const VerifiedPlan v = RunPlanStage(o);
  ASSERT_TRUE(v.verified) << v.BriefReport();
  EXPECT_GE(v.plan.insertions, 5);
  const std::filesystem::path out = o.out_dir;
  io::ReadAndVerifyArtifact(out, "plan");
  const io::Program program = io::ReadProgram((out / "program.json").string());
  EXPECT_TRUE(hw::Simulate(cell, scene, program).ok());
  std::ifstream report_file(out / "report.json");
  const nlohmann::json report = nlohmann::json::parse(report_file);
  EXPECT_EQ(report["insertions"], v.plan.insertions);
  for (const char* arm : {"rx130b", "tx90l"}) {
    const std::string app = io::Val3ApplicationName(arm);
    EXPECT_TRUE(std::filesystem::exists(out / "val3" / app / (app + ".pjx"))) << app;
    EXPECT_TRUE(std::filesystem::is_directory(out / "ros" / arm));
  }
  EXPECT_TRUE(std::filesystem::exists(out / "figures" / "gantt.png"));
}

TEST(EngineeredStage, StrategyNamesAreChecked) {
  EXPECT_EQ(PlanStrategyFromString("engineered"), PlanStrategy::kEngineered);
  EXPECT_EQ(PlanStrategyFromString("neural"), PlanStrategy::kNeural);
  EXPECT_THROW(PlanStrategyFromString("magic"), Error);
  PlanStageOptions o;
  o.scene_path = "s.json";
  o.out_dir = "out";
  std::string error;
  EXPECT_FALSE(o.IsValid(&error));  // neural needs models
  o.strategy = PlanStrategy::kEngineered;
  EXPECT_TRUE(o.IsValid(&error)) << error;
}

}  // namespace
}  // namespace bodyspace::plan
