// Nothing in the planner assumes two arms: a third arm beyond the tray's +x edge takes part.
#include <gtest/gtest.h>

#include "datasets/scene_generator.h"
#include "hw/sim.h"
#include "io/atomic_file.h"
#include "io/json_fields.h"
#include "plan/verified_planning.h"
#include "tests/plan/plan_fixture.h"

namespace bodyspace::plan {
namespace {

// The three-arm cell of tests/datasets/three_arm_cell_test.cc, written next to the model cache.
hw::Cell ThreeArmCell() {
  nlohmann::json j = io::ReadJsonFile(io::ReferenceCellPath());
  const std::string data = io::DataDirectory() + "/reference_cell/";
  for (auto& arm : j["arms"]) arm["urdf"] = data + arm["urdf"].get<std::string>();
  nlohmann::json third = j["arms"][1];
  third["name"] = "tx90l_far";
  third["base"] = {{"position", {1.25, 0.10, -0.341}}, {"yaw", M_PI}};
  third["working_range"]["lower"][0] = -0.9;
  third["working_range"]["upper"][0] = 0.9;
  third["home"] = {0.0, 0.3, 1.33, 0.0, 1.49, 0.0};
  j["arms"].push_back(third);
  const auto dir = testing::ModelCacheDir();
  std::filesystem::create_directories(dir);
  io::WriteFileAtomic(dir / "three_arm_cell.json", j.dump(2));
  return hw::Cell::Load((dir / "three_arm_cell.json").string());
}

TEST(ThreeArmCell, EveryArmPlansAndTheProgramPasses) {
  const hw::Cell cell = ThreeArmCell();
  ASSERT_EQ(cell.arms().size(), 3u);
  const std::vector<ArmModels> models = testing::CellModels(cell);
  const PlanningSpace space(cell, models);
  datasets::SceneOptions o;
  o.kind = datasets::LayoutKind::kScattered;
  std::set<std::string> arms;
  int inserted = 0;
  for (unsigned seed = 201; seed <= 203; ++seed) {
    o.seed = seed;
    io::Scene scene;
    ASSERT_TRUE(datasets::GenerateScene(cell, o, &scene).success);
    const VerifiedPlan v = PlanAndVerify(space, scene);
    std::cerr << v.BriefReport() << "\n" << v.plan.FullReport();
    ASSERT_TRUE(v.verified) << v.BriefReport();
    ASSERT_EQ(v.plan.program.arms.size(), 3u);
    const hw::SimulationSummary sim = hw::Simulate(cell, scene, v.plan.program);
    EXPECT_TRUE(sim.ok()) << sim.BriefReport();
    inserted += sim.report.parts_inserted;
    for (const SubTask& t : v.plan.sub_tasks) arms.insert(t.arm_name);
  }
  // The small test models do not bring every part to a hole (see the scenario suite).
  EXPECT_GE(inserted, 8);
  EXPECT_TRUE(arms.count("tx90l_far")) << "the third arm never worked";
}

}  // namespace
}  // namespace bodyspace::plan
