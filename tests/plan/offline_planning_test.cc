// Planning uses only what a real cell knows offline: the arms as built are behind a guard that
// throws while the planner runs, and the programs it emits are judged on them afterwards.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "datasets/scene_generator.h"
#include "hw/arm_perturbation.h"
#include "hw/sim.h"
#include "io/error.h"
#include "plan/verified_planning.h"
#include "tests/plan/layout.h"
#include "tests/plan/plan_fixture.h"

namespace bodyspace::plan {
namespace {

using ::testing::HasSubstr;
using testing::Layout;

TEST(OfflinePlanning, TheGuardKeepsTheArmsAsBuiltOutOfReach) {
  const hw::Cell& cell = testing::Reference().cell;
  {
    const hw::Cell::TruthGuard guard(cell, "the test");
    EXPECT_THAT([&] { cell.true_arms(); },
                ::testing::ThrowsMessage<Error>(HasSubstr("read by the test")));
    EXPECT_NO_THROW(cell.arms());
  }
  EXPECT_NO_THROW(cell.true_arms());
}

TEST(OfflinePlanning, PlansWithoutTheTruthAndPassOnIt) {
  const auto& f = testing::Reference();
  for (const auto kind : {datasets::LayoutKind::kScattered, datasets::LayoutKind::kCooperation}) {
    const io::Scene scene = Layout(f.cell, kind, 102);
    VerifiedPlan v;
    {
      const hw::Cell::TruthGuard guard(f.cell, "the planner");
      const PlanningSpace space(f.cell, f.models);
      v = PlanAndVerify(space, scene);
    }
    ASSERT_TRUE(v.verified) << v.BriefReport();
    EXPECT_GE(v.plan.insertions, 3);
    // The judge: the arms as built.
    const hw::SimulationSummary judged = hw::Simulate(f.cell, scene, v.plan.program);
    EXPECT_TRUE(judged.ok()) << judged.BriefReport();
    EXPECT_EQ(judged.report.parts_inserted, v.plan.insertions);
  }
}

TEST(OfflinePlanning, TheBeliefsMarginsNarrowTheVerification) {
  const hw::SimOptions base;
  const hw::SimOptions o = BeliefSimOptions(base, 3e-4);
  // In quadrature: the belief's error and a detected object's are independent.
  EXPECT_NEAR(o.world.insertion_tolerance, std::sqrt(1e-6 - 9e-8), 1e-12);
  EXPECT_NEAR(o.world.grasp_position_tolerance, std::sqrt(4e-6 - 9e-8), 1e-12);
  EXPECT_NEAR(o.arm_arm_margin, base.arm_arm_margin + 6e-4, 1e-12);
  // A belief worse than the play leaves a sliver: nothing passes as sure.
  EXPECT_LT(BeliefSimOptions(base, 5e-3).world.insertion_tolerance, 1e-4);
}

TEST(OfflinePlanning, WithoutACalibrationTheDescriptionIsFittedToTheBody) {
  const auto& f = testing::Reference();
  const ArmModels& m = f.models[1];
  const ArmBelief fitted = FitDescriptionToBody(f.cell.arms()[1], m.body, 1e-3);
  EXPECT_FALSE(fitted.measured);
  EXPECT_GT(fitted.error_bound, 1e-3);
  // Over the tray the fitted description sits closer to the body model than the URDF does.
  const hw::Arm believed = hw::ApplyDeviation(f.cell.arms()[1], fitted.deviation);
  double fitted_sum = 0.0, urdf_sum = 0.0;
  for (const hw::Joints& q : hw::TrayWorkspaceConfigurations(f.cell.arms()[1], 200, 5)) {
    const Eigen::Vector3d body = m.body.Predict(q).head<3>();
    fitted_sum += (believed.TcpInWorld(q) - body).squaredNorm();
    urdf_sum += (f.cell.arms()[1].TcpInWorld(q) - body).squaredNorm();
  }
  EXPECT_LT(fitted_sum, urdf_sum);
}

}  // namespace
}  // namespace bodyspace::plan
