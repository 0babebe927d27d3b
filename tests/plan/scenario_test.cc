// The scenario suite: layouts from `bodyspace scene`, planned on the learnt models
// and checked by the cell simulator.
#include <gtest/gtest.h>

#include <algorithm>

#include "datasets/scene_generator.h"
#include "hw/sim.h"
#include "plan/verified_planning.h"
#include "tests/plan/layout.h"
#include "tests/plan/plan_fixture.h"

namespace bodyspace::plan {
namespace {

using testing::Reference;

using testing::Layout;

VerifiedPlan PlanChecked(const PlanningSpace& space, const io::Scene& scene) {
  const VerifiedPlan v = PlanAndVerify(space, scene);
  std::cerr << v.BriefReport() << "\n" << v.plan.FullReport();
  for (const auto& a : v.attempts)
    std::cerr << "  attempt: " << a.verdict << " " << a.excluded << "\n";
  if (v.verified) {
    // The simulator's verdict on what is handed out, judged again independently.
    const hw::SimulationSummary sim = hw::Simulate(space.cell(), scene, v.plan.program);
    EXPECT_TRUE(sim.ok()) << sim.BriefReport();
  }
  return v;
}

int CollisionWaits(const PlanResult& plan) {
  int n = 0;
  for (const SubTask& t : plan.sub_tasks)
    n += t.wait_reason == "collision" || t.wait_reason == "serial";
  return n;
}

// Fig. 1b: each arm its own stand and fuses; they work at the same time.
TEST(Scenario, StructuredArmsWorkInParallel) {
  const auto& f = Reference();
  const io::Scene scene = Layout(f.cell, datasets::LayoutKind::kStructured, 101);
  const VerifiedPlan v = PlanChecked(f.space, scene);
  ASSERT_TRUE(v.verified) << v.BriefReport();
  // The small test models leave parts at the edge of the TX90L's reach undone (PMP on them
  // stops short); what is done is done in parallel, without serialisation.
  EXPECT_GE(v.verification.report.parts_inserted, 4);
  EXPECT_GE(v.verification.report.assemblies_completed, 1);
  EXPECT_EQ(v.plan.insertions, v.verification.report.parts_inserted);
  // The small test models' distal points are centimetres off, so a pair of sub-tasks across
  // the band (wrists about 0.3 m apart) may be anticipated to collide; with the demo's models
  // the plan bench measures the structured kind without serialisation.
  EXPECT_LE(CollisionWaits(v.plan), 2);
  EXPECT_FALSE(v.attempts.front().serialised);
  EXPECT_EQ(v.attempts.size(), 1u);
  for (const UnplacedPart& u : v.plan.unplaced) EXPECT_FALSE(u.reason.empty());
  // Both arms busy at once: the makespan is below the sum of the sub-tasks.
  double busy = 0;
  for (const SubTask& t : v.plan.sub_tasks) busy += t.t_end - t.t_start;
  EXPECT_LT(v.plan.makespan, busy - 1.0);
}

// Fig. 1c / 6: fuses anywhere; anticipated collisions serialise the arms.
TEST(Scenario, ScatteredSixInsertionsCollisionFree) {
  const auto& f = Reference();
  const io::Scene scene = Layout(f.cell, datasets::LayoutKind::kScattered, 102);
  const VerifiedPlan v = PlanChecked(f.space, scene);
  ASSERT_TRUE(v.verified) << v.BriefReport();
  EXPECT_GE(v.verification.report.parts_inserted, 5);
  EXPECT_GE(v.verification.report.min_arm_clearance.distance, 0.010);
}

// Fig. 1d: three stands, six fuses: two stands completed, the third untouched.
TEST(Scenario, RedundantCompletesTwoStands) {
  const auto& f = Reference();
  const io::Scene scene = Layout(f.cell, datasets::LayoutKind::kRedundant, 103);
  const VerifiedPlan v = PlanChecked(f.space, scene);
  ASSERT_TRUE(v.verified) << v.BriefReport();
  EXPECT_GE(v.verification.report.parts_inserted, 5);
  EXPECT_GE(v.verification.report.assemblies_completed, 1);
  int untouched = 0;
  for (const auto& s : v.verification.report.stands) untouched += s.filled_after == s.filled_before;
  EXPECT_EQ(untouched, 1);
}

// Fig. 1e / 7: the fuses only one arm reaches, the stand only the other: relocation to the
// empty area of the shared workspace, then the other arm inserts.
TEST(Scenario, CooperationThroughRelocation) {
  const auto& f = Reference();
  const io::Scene scene = Layout(f.cell, datasets::LayoutKind::kCooperation, 104);
  const VerifiedPlan v = PlanChecked(f.space, scene);
  ASSERT_TRUE(v.verified) << v.BriefReport();
  EXPECT_EQ(v.verification.report.parts_inserted, 3);
  EXPECT_EQ(v.plan.relocations, 3);
  for (const SubTask& t : v.plan.sub_tasks) {
    if (t.relocation) {
      EXPECT_EQ(t.arm_name, "tx90l");
      EXPECT_EQ(t.for_arm, "rx130b");
    } else {
      EXPECT_EQ(t.arm_name, "rx130b");
    }
  }
}

// Fig. 8: both kinds of fuses; each goes into a stand of its kind (the simulator refuses
// anything else).
TEST(Scenario, TwoTypesEachFuseInItsKind) {
  const auto& f = Reference();
  const io::Scene scene = Layout(f.cell, datasets::LayoutKind::kTwoTypes, 105);
  int fuses = 0;
  for (const auto& o : scene.objects) fuses += !f.cell.catalogue().Get(o.kind).IsStand();
  const VerifiedPlan v = PlanChecked(f.space, scene);
  ASSERT_TRUE(v.verified) << v.BriefReport();
  EXPECT_GE(v.verification.report.parts_inserted, fuses - 2);
  for (const SubTask& t : v.plan.sub_tasks) {
    if (t.relocation) continue;  // put down for the other arm, inserted by a later sub-task
    ASSERT_TRUE(t.hole.has_value());
    const std::string stand = t.hole->substr(0, t.hole->find('/'));
    EXPECT_EQ(f.cell.catalogue().Get(scene.Find(stand)->kind).accepts, scene.Find(t.part)->kind);
  }
}

// A fuse no arm reaches is reported with the reason; the rest is done.
TEST(Scenario, ImpossibleFuseReportedRestDone) {
  const auto& f = Reference();
  io::Scene scene = Layout(f.cell, datasets::LayoutKind::kRedundant, 106);
  io::SceneObject far;
  far.id = "fuse_far";
  far.kind = "fuse-14x51";
  bool placed = false;
  for (const Eigen::Vector3d& p :
       {Eigen::Vector3d(0.48, 0.12, 0), Eigen::Vector3d(0.48, -0.05, 0),
        Eigen::Vector3d(0.47, 0.3, 0), Eigen::Vector3d(-0.18, 0.48, 0)}) {
    far.position = p;
    bool clear = true;
    for (const auto& o : scene.objects) {
      clear = clear && !io::FootprintsOverlap(o, f.cell.catalogue().Get(o.kind), far,
                                              f.cell.catalogue().Get(far.kind), 0.03);
    }
    if (clear && datasets::ReachOf(f.cell, far).arms.empty()) {
      placed = true;
      break;
    }
  }
  ASSERT_TRUE(placed);
  scene.objects.push_back(far);
  const VerifiedPlan v = PlanChecked(f.space, scene);
  ASSERT_TRUE(v.verified) << v.BriefReport();
  EXPECT_EQ(v.plan.status, PlanStatus::kPartial);
  EXPECT_GE(v.verification.report.parts_inserted, 3);
  bool reported = false;
  for (const UnplacedPart& u : v.plan.unplaced) {
    if (u.part != "fuse_far") continue;
    reported = true;
    EXPECT_NE(u.reason.find("cannot reach"), std::string::npos) << u.reason;
    EXPECT_EQ(u.reason.find("rejected"), std::string::npos) << u.reason;
  }
  EXPECT_TRUE(reported);
}

// Six fuses, three stands of three holes: every insertion that opens a third stand leaves two
// stands incomplete. Two arms deciding alone each start a stand of their own side unless an arm
// leaves a part it can only put into a stand the rest cannot complete to the arm that can.
TEST(Scenario, RedundantNeverOpensAStandTheRestCannotComplete) {
  const auto& f = Reference();
  int layouts = 0, spoilt = 0, spoilt_without = 0;
  for (std::uint64_t seed = 3; seed <= 12; ++seed) {
    const io::Scene scene = Layout(f.cell, datasets::LayoutKind::kRedundant, seed);
    // The rules of the paper's assignment by reward field (the look-ahead does not use them).
    VerifiedPlanningOptions o;
    o.planner.assignment = AssemblyPlannerOptions::Assignment::kRewardField;
    const VerifiedPlan v = PlanAndVerify(f.space, scene, o);
    ASSERT_TRUE(v.verified) << v.BriefReport();
    // Holes by reward keep each arm at its own stands, which hides what the rule prevents;
    // filling the fullest stand first shows it.
    o.planner.holes_by_reward = false;
    const VerifiedPlan fullest = PlanAndVerify(f.space, scene, o);
    ASSERT_TRUE(fullest.verified) << fullest.BriefReport();
    o.planner.keep_stands_completable = false;
    const VerifiedPlan without = PlanAndVerify(f.space, scene, o);
    ASSERT_TRUE(without.verified) << without.BriefReport();
    const auto& r = v.verification.report;
    std::cerr << "seed " << seed << ": " << r.parts_inserted << " inserted, "
              << r.assemblies_completed
              << " stands; without: " << without.verification.report.parts_inserted << ", "
              << without.verification.report.assemblies_completed << "\n";
    if (r.parts_inserted < 6) continue;  // the small test models leave a fuse out of reach
    ++layouts;
    spoilt += r.assemblies_completed < 2;
    spoilt += fullest.verification.report.parts_inserted == 6 &&
              fullest.verification.report.assemblies_completed < 2;
    spoilt_without += without.verification.report.parts_inserted == 6 &&
                      without.verification.report.assemblies_completed < 2;
  }
  EXPECT_GE(layouts, 4);
  EXPECT_EQ(spoilt, 0);
  // The rule is what makes the difference on some of these layouts.
  EXPECT_GE(spoilt_without, 1);
}

// The second step of target selection: each arm fills the holes its reward field rates highest
// (its own side's stands) instead of the fullest started stand, which drew both arms to the
// stand the first decision had opened and made them wait on each other there.
TEST(Scenario, HolesByRewardKeepTheArmsOnTheirSidesAndShortenTheMakespan) {
  const auto& f = Reference();
  std::vector<double> by_reward, fullest_first;
  for (std::uint64_t seed = 1; seed <= 6; ++seed) {
    const io::Scene scene = Layout(f.cell, datasets::LayoutKind::kRedundant, seed);
    VerifiedPlanningOptions o;
    o.planner.assignment = AssemblyPlannerOptions::Assignment::kRewardField;
    const VerifiedPlan v = PlanAndVerify(f.space, scene, o);
    ASSERT_TRUE(v.verified) << v.BriefReport();
    o.planner.holes_by_reward = false;
    const VerifiedPlan old = PlanAndVerify(f.space, scene, o);
    ASSERT_TRUE(old.verified) << old.BriefReport();
    EXPECT_GE(v.verification.report.assemblies_completed,
              old.verification.report.assemblies_completed)
        << "seed " << seed;
    by_reward.push_back(v.verification.report.makespan);
    fullest_first.push_back(old.verification.report.makespan);
  }
  std::sort(by_reward.begin(), by_reward.end());
  std::sort(fullest_first.begin(), fullest_first.end());
  const double median = 0.5 * (by_reward[2] + by_reward[3]);
  const double median_old = 0.5 * (fullest_first[2] + fullest_first[3]);
  std::cerr << "median makespan by reward " << median << " s, fullest stand first " << median_old
            << " s\n";
  EXPECT_LT(median, 0.95 * median_old);
}

// A placement the simulator rejected is dropped alone: the arm takes the part to another hole
// (the verifier drops the whole sub-task only when the part fails again).
TEST(Scenario, AnExcludedPlacementSendsThePartToAnotherHole) {
  const auto& f = Reference();
  const io::Scene scene = Layout(f.cell, datasets::LayoutKind::kScattered, 1);
  AssemblyProblem problem;
  problem.scene = scene;
  const PlanResult first = AssemblyPlanner::Create(f.space, {})->Solve(problem);
  ASSERT_TRUE(first.ok()) << first.BriefReport();
  ASSERT_FALSE(first.sub_tasks.empty());
  const SubTask& t = first.sub_tasks.front();
  ASSERT_TRUE(t.hole.has_value());
  problem.excluded_placements.insert(AssemblyProblem::PlacementKey(t.arm_name, t.part, *t.hole));
  const PlanResult again = AssemblyPlanner::Create(f.space, {})->Solve(problem);
  bool inserted_elsewhere = false;
  for (const SubTask& u : again.sub_tasks) {
    if (u.part != t.part || !u.hole) continue;
    EXPECT_FALSE(u.arm_name == t.arm_name && *u.hole == *t.hole) << "the placement was used";
    inserted_elsewhere = true;
  }
  EXPECT_TRUE(inserted_elsewhere) << again.FullReport();
  EXPECT_EQ(again.insertions, first.insertions);
}

// The motion model: transits as joint-space lines between the approach configurations and
// waits on the other arm's step that ends the conflict (not on its whole sub-task) make the
// plan faster, and it still passes the simulator.
TEST(Scenario, JointTransitsAndStepWaitsShortenTheMakespan) {
  const auto& f = Reference();
  double with = 0.0, without = 0.0;
  for (std::uint64_t seed : {102u, 105u}) {
    const io::Scene scene = Layout(f.cell, datasets::LayoutKind::kScattered, seed);
    VerifiedPlanningOptions o;
    const VerifiedPlan fast = PlanChecked(f.space, scene);
    ASSERT_TRUE(fast.verified) << fast.BriefReport();
    o.planner.joint_transits = false;
    o.planner.wait_for_step = false;
    const VerifiedPlan slow = PlanAndVerify(f.space, scene, o);
    ASSERT_TRUE(slow.verified) << slow.BriefReport();
    if (fast.plan.insertions != slow.plan.insertions) continue;
    with += fast.plan.makespan;
    without += slow.plan.makespan;
  }
  ASSERT_GT(without, 0.0);
  EXPECT_LT(with, 0.8 * without) << with << " s vs " << without << " s";
}

}  // namespace
}  // namespace bodyspace::plan
