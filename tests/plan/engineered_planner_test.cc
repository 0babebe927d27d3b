// The engineered baseline: plans of the scenario layouts pass the cell simulator.
#include "plan/engineered_planner.h"

#include <gtest/gtest.h>

#include <filesystem>

#include "datasets/scene_generator.h"
#include "hw/sim.h"
#include "io/error.h"
#include "plan/planner_strategy.h"
#include "tests/plan/layout.h"

namespace bodyspace::plan {
namespace {

using testing::Layout;

const hw::Cell& Reference() {
  static const hw::Cell cell = hw::Cell::Load();
  return cell;
}

// The planner's logic on the kinematics of the arms as built (the reference variant).
EngineeredVerifiedOptions Exact() {
  EngineeredVerifiedOptions o;
  o.planner.cell.kinematics = EngineeredKinematics::kExact;
  return o;
}

VerifiedPlan Checked(const io::Scene& scene) {
  const VerifiedPlan v = PlanAndVerifyEngineered(Reference(), scene, Exact());
  std::cerr << v.BriefReport() << "\n" << v.plan.FullReport();
  for (const auto& a : v.attempts)
    std::cerr << "  attempt: " << a.verdict << " " << a.excluded << "\n";
  if (v.verified) {
    const hw::SimulationSummary sim = hw::Simulate(Reference(), scene, v.plan.program);
    EXPECT_TRUE(sim.ok()) << sim.BriefReport();
    EXPECT_EQ(sim.report.parts_inserted, v.plan.insertions);
  }
  return v;
}

TEST(Engineered, StructuredLayoutIsCompletedInParallel) {
  const io::Scene scene = Layout(Reference(), datasets::LayoutKind::kStructured, 101);
  const VerifiedPlan v = Checked(scene);
  ASSERT_TRUE(v.verified);
  EXPECT_EQ(v.plan.insertions, 6);
  EXPECT_EQ(v.verification.report.assemblies_completed, 2);
  EXPECT_EQ(v.plan.relocations, 0);
  // Both arms work at once: the makespan is below the sum of the sub-tasks.
  double sum = 0.0;
  for (const SubTask& t : v.plan.sub_tasks) sum += t.t_end - t.t_start;
  EXPECT_LT(v.plan.makespan, 0.8 * sum);
}

TEST(Engineered, CooperationLayoutRelocatesThroughTheHandoverSpot) {
  const io::Scene scene = Layout(Reference(), datasets::LayoutKind::kCooperation, 104);
  const VerifiedPlan v = Checked(scene);
  ASSERT_TRUE(v.verified);
  EXPECT_GE(v.plan.relocations, 1);
  EXPECT_GE(v.plan.insertions, 1);
  // Every pickup waits for its part to be put down.
  int part_waits = 0;
  for (const SubTask& t : v.plan.sub_tasks) part_waits += t.wait_reason == "part";
  EXPECT_GE(part_waits, 1);
}

TEST(Engineered, EveryLayoutKindPassesTheSimulator) {
  for (datasets::LayoutKind kind :
       {datasets::LayoutKind::kScattered, datasets::LayoutKind::kRedundant,
        datasets::LayoutKind::kTwoTypes}) {
    const io::Scene scene = Layout(Reference(), kind, 102);
    const VerifiedPlan v = Checked(scene);
    EXPECT_TRUE(v.verified) << datasets::ToString(kind);
    EXPECT_GE(v.plan.insertions, 3) << datasets::ToString(kind);
  }
}

TEST(Engineered, ZonesAndBand) {
  const io::Scene scene = Layout(Reference(), datasets::LayoutKind::kScattered, 102);
  EngineeredCell cell(Reference(), scene, {});
  const auto& arms = Reference().arms();
  const Eigen::Vector3d home0 = arms[0].TcpInWorld(arms[0].home());
  const Eigen::Vector3d home1 = arms[1].TcpInWorld(arms[1].home());
  EXPECT_FALSE(cell.InBand(home0));
  EXPECT_FALSE(cell.InBand(home1));
  EXPECT_TRUE(cell.InBand(0.5 * (home0 + home1)));
  EXPECT_EQ(cell.ZoneOwner(home0, {0, 1}), 0);
  EXPECT_EQ(cell.ZoneOwner(home1, {0, 1}), 1);
  EXPECT_EQ(cell.ZoneOwner(home1, {0}), 0);
  // At home every capsule of each arm is in its exclusive zone.
  EXPECT_EQ(cell.ZoneState(0, arms[0].home()), 0);
  EXPECT_EQ(cell.ZoneState(1, arms[1].home()), 0);
  EXPECT_TRUE(cell.Usable(0, home0));
  EXPECT_FALSE(cell.Usable(0, home1));
}

TEST(Engineered, TheVariantsSolveOnTheirOwnKinematics) {
  const hw::Cell& cell = Reference();
  const io::Scene scene = Layout(cell, datasets::LayoutKind::kStructured, 101);
  EngineeredCellOptions nominal;
  EngineeredCellOptions exact = Exact().planner.cell;
  const EngineeredCell on_description(cell, scene, nominal), on_truth(cell, scene, exact);
  const hw::Joints q = cell.arms()[1].home();
  EXPECT_EQ(on_description.arms()[1].TcpInWorld(q), cell.arms()[1].TcpInWorld(q));
  EXPECT_EQ(on_truth.arms()[1].TcpInWorld(q), cell.true_arms()[1].TcpInWorld(q));
  // KDL's chain is the rigid arm as built: within the compliance of the truth.
  EXPECT_LT((on_truth.kdl(1).TcpInWorld(q) - cell.true_arms()[1].TcpInWorld(q)).norm(), 1e-3);
  EXPECT_LT((on_description.kdl(1).TcpInWorld(q) - cell.arms()[1].TcpInWorld(q)).norm(), 1e-9);
  EngineeredCellOptions calibrated;
  calibrated.kinematics = EngineeredKinematics::kCalibrated;
  EXPECT_THROW(EngineeredCell(cell, scene, calibrated), Error);
}

TEST(Engineered, OnAnExactCellTheDescriptionIsEnough) {
  const hw::Cell exact_cell = hw::Cell::Load(
      (std::filesystem::path(io::DataDirectory()) / "reference_cell" / "cell_exact.json").string());
  ASSERT_FALSE(exact_cell.HasDeviations());
  const io::Scene scene = Layout(exact_cell, datasets::LayoutKind::kStructured, 101);
  const VerifiedPlan v = PlanAndVerifyEngineered(exact_cell, scene);  // nominal kinematics
  ASSERT_TRUE(v.verified) << v.BriefReport();
  EXPECT_EQ(v.plan.insertions, 6);
}

TEST(Engineered, InvalidOptionsAreReported) {
  EngineeredPlannerOptions o;
  o.cell.gripper_time = 0.05;
  EngineeredPlanner planner(Reference(), o);
  AssemblyProblem problem;
  const PlanResult r = planner.Solve(problem);
  EXPECT_EQ(r.status, PlanStatus::kInvalidOptions);
  EXPECT_NE(r.message.find("gripper_time"), std::string::npos);
}

}  // namespace
}  // namespace bodyspace::plan
