// Nothing in the planner assumes two arms: a third arm beyond the tray's +x edge takes part.
#include <gtest/gtest.h>

#include "datasets/scene_generator.h"
#include "hw/sim.h"
#include "io/atomic_file.h"
#include "io/json_fields.h"
#include "plan/verified_planning.h"
#include "tests/hw/three_arm_cell.h"
#include "tests/plan/plan_fixture.h"

namespace bodyspace::plan {
namespace {

// Written next to the model cache, which keys the third arm's models by where it stands.
hw::Cell ThreeArmCell() {
  const auto dir = testing::ModelCacheDir();
  std::filesystem::create_directories(dir);
  return bodyspace::testing::LoadThreeArmCell(dir / "three_arm_cell.json");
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
