// Where a relocated part is put down: the paper's least activated place of the shared region
// (the default) and the aim line.
#include <gtest/gtest.h>

#include "io/error.h"
#include "plan/verified_planning.h"
#include "tests/plan/layout.h"
#include "tests/plan/plan_fixture.h"

namespace bodyspace::plan {
namespace {

using testing::Layout;
using testing::Reference;

TEST(HandOver, BothRulesRelayEveryFuseOfACooperationLayout) {
  const auto& f = Reference();
  int different = 0;
  for (unsigned seed = 1; seed <= 3; ++seed) {
    const io::Scene scene = Layout(f.cell, datasets::LayoutKind::kCooperation, seed);
    std::vector<Eigen::Vector3d> places[2];
    int inserted[2] = {0, 0};
    for (int rule = 0; rule < 2; ++rule) {
      VerifiedPlanningOptions o;
      o.planner.hand_over = rule == 0 ? AssemblyPlannerOptions::HandOver::kLeastActivity
                                      : AssemblyPlannerOptions::HandOver::kAimLine;
      const VerifiedPlan v = PlanAndVerify(f.space, scene, o);
      ASSERT_TRUE(v.verified) << v.BriefReport();
      inserted[rule] = v.verification.report.parts_inserted;
      for (const SubTask& t : v.plan.sub_tasks) {
        if (t.relocation) places[rule].push_back(t.release_tcp);
      }
      EXPECT_FALSE(places[rule].empty()) << "seed " << seed << ": no relocation";
    }
    EXPECT_GE(inserted[0], inserted[1]) << "seed " << seed;
    if (!places[0].empty() && !places[1].empty() &&
        (places[0].front() - places[1].front()).norm() > 0.01)
      ++different;
  }
  // The rules choose different places.
  EXPECT_GE(different, 1);
}

TEST(HandOver, NamesAreParsed) {
  EXPECT_EQ(HandOverFromString("least-activity"), AssemblyPlannerOptions::HandOver::kLeastActivity);
  EXPECT_EQ(HandOverFromString("aim-line"), AssemblyPlannerOptions::HandOver::kAimLine);
  EXPECT_STREQ(ToString(AssemblyPlannerOptions::HandOver::kAimLine), "aim-line");
  EXPECT_THROW(HandOverFromString("argmin"), Error);
}

}  // namespace
}  // namespace bodyspace::plan
