#include "plan/plan_stage.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>

#include "datasets/scene_generator.h"
#include "hw/interlock.h"
#include "hw/sim.h"
#include "io/atomic_file.h"
#include "io/error.h"
#include "io/manifest.h"
#include "io/program.h"
#include "io/reward_field_format.h"
#include "io/ros_trajectory_writer.h"
#include "io/space_map_format.h"
#include "io/val3_writer.h"
#include "tests/io/test_dir.h"
#include "tests/io/val3_check.h"
#include "tests/plan/layout.h"
#include "tests/plan/plan_fixture.h"

namespace bodyspace::plan {
namespace {

TEST(PlanStage, WritesAVerifiedProgramAndEveryRobotFormat) {
  const auto& f = testing::Reference();
  bodyspace::testing::TestDir dir;
  testing::WriteModelsDir(dir.path() / "models", f.models);
  const io::Scene scene = testing::Layout(f.cell, datasets::LayoutKind::kStructured, 107);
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
  // The cell URDF's movable joints are combined.yaml's, in order.
  TiXmlDocument urdf((out / "ros" / "cell.urdf").string().c_str());
  ASSERT_TRUE(urdf.LoadFile()) << urdf.ErrorDesc();
  std::vector<std::string> movable;
  for (const TiXmlElement* j = urdf.RootElement()->FirstChildElement("joint"); j != nullptr;
       j = j->NextSiblingElement("joint")) {
    if (std::string(j->Attribute("type")) != "fixed") movable.push_back(j->Attribute("name"));
  }
  EXPECT_EQ(movable, all.joint_names);
  // No arm-arm clearance rests on timing: the program stays safe with either arm 2x slower.
  EXPECT_TRUE(hw::FullyInterlocked(f.cell, scene, program));
  const hw::SlowedArmsResult slowed = hw::SimulateSlowedArms(f.cell, scene, program, 2.0);
  EXPECT_EQ(slowed.arm_arm_violations, 0)
      << (slowed.messages.empty() ? "" : slowed.messages.front());
  EXPECT_TRUE(report.contains("interlocks"));
  // The VAL3 files as written: well-formed, CS8 links, the approaches and descents as movel.
  int links = 0, movel = 0;
  for (const char* arm : {"rx130b", "tx90l"}) {
    const std::string app = io::Val3ApplicationName(arm);
    std::map<std::string, std::string> files;
    for (const auto& e : std::filesystem::directory_iterator(out / "val3" / app)) {
      files[e.path().filename().string()] = io::ReadFile(e.path());
    }
    EXPECT_EQ(files.size(), 8u);
    bodyspace::testing::CheckVal3Files(files, &links);
    for (std::size_t p = files["start.pgx"].find("movel("); p != std::string::npos;
         p = files["start.pgx"].find("movel(", p + 1)) {
      ++movel;
    }
  }
  EXPECT_GT(movel, 0);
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

TEST(PlanStage, LearntRewardIsAnInputOfThePlan) {
  const auto& f = testing::Reference();
  bodyspace::testing::TestDir dir;
  const std::filesystem::path models = dir.path() / "models";
  testing::WriteModelsDir(models, f.models);
  const io::Scene scene = testing::Layout(f.cell, datasets::LayoutKind::kStructured, 107);
  io::WriteScene(dir / "scene.json", scene);
  PlanStageOptions o;
  o.models_dir = models.string();
  o.scene_path = dir / "scene.json";
  o.out_dir = dir / "plan";
  o.reward = RewardSource::kLearnt;
  o.figures = false;
  o.robot_programs = false;
  // Without MODELS_DIR/<arm>/reward the stage stops before planning, naming the arm.
  try {
    RunPlanStage(o);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("arm rx130b: no learnt reward field"), std::string::npos)
        << e.what();
  }
  EXPECT_FALSE(std::filesystem::exists(o.out_dir));
  // The default fields, stored as learnt ones: the manifest says which fields the plan used.
  for (const ArmModels& m : f.models) {
    testing::WriteRewardArtifact(models / m.arm, m.reward.values(),
                                 io::ArtifactManifestSha256(models / m.arm / "space"));
  }
  const VerifiedPlan v = RunPlanStage(o);
  ASSERT_TRUE(v.verified) << v.BriefReport();
  const io::Manifest manifest = io::ReadAndVerifyArtifact(o.out_dir, "plan");
  EXPECT_EQ(manifest.producer.options["reward"], "learnt");
  for (const ArmModels& m : f.models) {
    const std::string role = m.arm + "/reward";
    const auto input = std::find_if(manifest.inputs.begin(), manifest.inputs.end(),
                                    [&](const io::ManifestInput& i) { return i.role == role; });
    ASSERT_NE(input, manifest.inputs.end()) << role;
    EXPECT_EQ(input->sha256, io::ArtifactManifestSha256(models / m.arm / "reward"));
  }
}

TEST(PlanStage, LearntRewardNeedsTheNeuralStrategy) {
  PlanStageOptions o;
  o.scene_path = "scene.json";
  o.out_dir = "plan";
  o.strategy = PlanStrategy::kEngineered;
  std::string error;
  EXPECT_TRUE(o.IsValid(&error)) << error;
  o.reward = RewardSource::kLearnt;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("reward"), std::string::npos) << error;
  EXPECT_NE(error.find("neural"), std::string::npos) << error;
}

}  // namespace
}  // namespace bodyspace::plan
