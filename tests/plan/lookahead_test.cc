// The look-ahead assignment on the learnt models: it plans the whole layout on the planner's
// own cycles, never does less than the paper's rule and gives the same plan every time.
#include <gtest/gtest.h>

#include "plan/verified_planning.h"
#include "tests/plan/layout.h"
#include "tests/plan/plan_fixture.h"

namespace bodyspace::plan {
namespace {

using testing::Layout;
using testing::Reference;

VerifiedPlanningOptions With(AssemblyPlannerOptions::Assignment assignment) {
  VerifiedPlanningOptions o;
  o.planner.assignment = assignment;
  return o;
}

TEST(LookAhead, NeverLessThanTheRewardFieldAndOftenShorter) {
  const auto& f = Reference();
  int shorter = 0, layouts = 0;
  for (datasets::LayoutKind kind :
       {datasets::LayoutKind::kScattered, datasets::LayoutKind::kRedundant,
        datasets::LayoutKind::kTwoTypes}) {
    for (unsigned seed = 1; seed <= 3; ++seed) {
      const io::Scene scene = Layout(f.cell, kind, seed);
      const VerifiedPlan ahead =
          PlanAndVerify(f.space, scene, With(AssemblyPlannerOptions::Assignment::kLookAhead));
      const VerifiedPlan field =
          PlanAndVerify(f.space, scene, With(AssemblyPlannerOptions::Assignment::kRewardField));
      ASSERT_TRUE(field.verified) << field.BriefReport();
      ASSERT_TRUE(ahead.verified) << ahead.BriefReport();
      ++layouts;
      const io::SimReport& a = ahead.verification.report;
      const io::SimReport& r = field.verification.report;
      const std::string what = std::string(datasets::ToString(kind)) + " seed " +
                               std::to_string(seed) + ": " + ahead.plan.assignment.BriefReport();
      EXPECT_TRUE(ahead.plan.assignment.looked_ahead) << what;
      EXPECT_GE(a.parts_inserted, r.parts_inserted) << what;
      if (a.parts_inserted == r.parts_inserted) {
        EXPECT_GE(a.assemblies_completed, r.assemblies_completed) << what;
      }
      if (a.parts_inserted == r.parts_inserted &&
          a.assemblies_completed == r.assemblies_completed) {
        EXPECT_LE(ahead.plan.makespan, field.plan.makespan + 1e-9) << what;
        shorter += ahead.plan.makespan < field.plan.makespan - 0.1;
      }
    }
  }
  EXPECT_EQ(layouts, 9);
  // The faster arm takes more parts on some of these layouts.
  EXPECT_GE(shorter, 1);
}

TEST(LookAhead, TheSameLayoutGivesTheSamePlan) {
  const auto& f = Reference();
  const io::Scene scene = Layout(f.cell, datasets::LayoutKind::kScattered, 2);
  const VerifiedPlanningOptions o = With(AssemblyPlannerOptions::Assignment::kLookAhead);
  const VerifiedPlan first = PlanAndVerify(f.space, scene, o);
  const VerifiedPlan second = PlanAndVerify(f.space, scene, o);
  ASSERT_TRUE(first.verified) << first.BriefReport();
  ASSERT_EQ(first.plan.sub_tasks.size(), second.plan.sub_tasks.size());
  for (std::size_t k = 0; k < first.plan.sub_tasks.size(); ++k) {
    EXPECT_EQ(first.plan.sub_tasks[k].arm_name, second.plan.sub_tasks[k].arm_name);
    EXPECT_EQ(first.plan.sub_tasks[k].part, second.plan.sub_tasks[k].part);
    EXPECT_EQ(first.plan.sub_tasks[k].hole, second.plan.sub_tasks[k].hole);
  }
  EXPECT_DOUBLE_EQ(first.plan.makespan, second.plan.makespan);
  EXPECT_EQ(first.plan.assignment.evaluations, second.plan.assignment.evaluations);
}

TEST(LookAhead, ReportsTheOwnOptimumWhenAsked) {
  const auto& f = Reference();
  const io::Scene scene = Layout(f.cell, datasets::LayoutKind::kScattered, 1);
  VerifiedPlanningOptions o = With(AssemblyPlannerOptions::Assignment::kLookAhead);
  o.planner.own_optimum = true;
  const VerifiedPlan v = PlanAndVerify(f.space, scene, o);
  ASSERT_TRUE(v.verified) << v.BriefReport();
  const AssignmentReport& a = v.plan.assignment;
  EXPECT_GT(a.model_parts, 0) << a.BriefReport();
  EXPECT_NE(a.optimum, OwnOptimumStatus::kNotRun) << a.BriefReport();
  if (a.optimum == OwnOptimumStatus::kOptimal) {
    EXPECT_LE(a.optimum_makespan, a.model_makespan + 1e-9) << a.BriefReport();
    EXPECT_DOUBLE_EQ(a.optimum_bound, a.optimum_makespan);
  }
  std::string error;
  o.planner.lookahead_rounds = 0;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("lookahead_rounds"), std::string::npos) << error;
}

}  // namespace
}  // namespace bodyspace::plan
