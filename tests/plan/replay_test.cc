#include <gtest/gtest.h>

#include <filesystem>
#include <iostream>

#include "io/atomic_file.h"
#include "io/program.h"
#include "io/replay_page.h"
#include "io/scene.h"
#include "plan/plan_stage.h"
#include "tests/io/test_dir.h"
#include "tests/plan/layout.h"
#include "tests/plan/plan_fixture.h"

namespace bodyspace::plan {
namespace {

TEST(PlanReplay, ThePlanArtifactHoldsAReplayOfTheVerifiedProgram) {
  const auto& f = testing::Reference();
  bodyspace::testing::TestDir dir;
  testing::WriteModelsDir(dir.path() / "models", f.models);
  const io::Scene scene = testing::Layout(f.cell, datasets::LayoutKind::kStructured, 107);
  io::WriteScene(dir / "scene.json", scene);
  PlanStageOptions o;
  o.models_dir = (dir.path() / "models").string();
  o.scene_path = dir / "scene.json";
  o.out_dir = dir / "plan";
  o.robot_programs = false;
  const VerifiedPlan v = RunPlanStage(o);
  ASSERT_TRUE(v.verified) << v.BriefReport();
  const std::filesystem::path out = o.out_dir;
  const std::filesystem::path page = out / "figures" / "replay.html";
  ASSERT_TRUE(std::filesystem::exists(page));
  const std::string html = io::ReadFile(page);
  std::cout << "replay.html: " << html.size() << " bytes for a " << v.plan.program.Makespan()
            << " s program\n";
  EXPECT_LE(html.size(), 3000000u);  // the page budget: 3 MB
  const nlohmann::json j = io::ReplayJsonFromPage(html);
  EXPECT_EQ(j["source"], "plan");
  const io::Program program = io::ReadProgram((out / "program.json").string());
  ASSERT_EQ(j["arms"].size(), program.arms.size());
  for (std::size_t a = 0; a < program.arms.size(); ++a) {
    EXPECT_EQ(j["arms"][a]["name"], program.arms[a].name);
  }
  // Frames at 20 Hz from 0 to the makespan.
  const nlohmann::json& frames = j["frames"];
  ASSERT_GE(frames.size(), 2u);
  EXPECT_DOUBLE_EQ(frames.front()["t"].get<double>(), 0.0);
  EXPECT_NEAR(frames.back()["t"].get<double>(), program.Makespan(), 1e-3);
  EXPECT_NEAR(j["makespan"].get<double>(), program.Makespan(), 1e-3);
  EXPECT_NEAR(frames.size(), program.Makespan() * 20.0 + 1.0, 1.0);
  // Every grasp, release and wait of the program, at its time.
  std::size_t marks = 0;
  for (const io::ArmProgram& arm : program.arms) {
    for (const io::ProgramStep& s : arm.steps) marks += s.type != io::StepType::kMove;
  }
  EXPECT_GT(marks, 0u);
  ASSERT_EQ(j["events"].size(), marks);
  int grasps = 0;
  for (const nlohmann::json& e : j["events"]) grasps += e["type"] == "grasp";
  EXPECT_EQ(grasps, v.plan.insertions + v.plan.relocations);
  // The closest approach agrees with the verification's simulator.
  ASSERT_TRUE(v.verification.report.min_arm_clearance.measured);
  EXPECT_NEAR(j["min_approach"]["d"].get<double>(),
              v.verification.report.min_arm_clearance.distance, 2e-3);
  EXPECT_EQ(html.find("src=\"http"), std::string::npos);
}

}  // namespace
}  // namespace bodyspace::plan
