#include "hw/interlock.h"

#include <gtest/gtest.h>

#include <cstdio>

#include "datasets/scene_generator.h"
#include "hw/sim_program_builder.h"
#include "hw/sim_schedule.h"
#include "hw/val3_export.h"
#include "io/error.h"
#include "io/val3_writer.h"
#include "tests/io/val3_check.h"

namespace bodyspace::hw {
namespace {

// Both arms visit every part they reach, 5 cm above its grasp point, at once and without any
// wait: in the shared band they meet, before or after each other depending only on timing.
bool BothArmsVisit(const Cell& cell, const io::Scene& scene, io::Program* program) {
  ProgramBuilder b(cell, scene);
  int visits = 0;
  for (const Arm& arm : cell.arms()) {
    for (const io::SceneObject& o : scene.objects) {
      const io::ObjectKind& kind = cell.catalogue().Get(o.kind);
      if (kind.IsStand()) continue;
      const auto reach = datasets::ReachOf(cell, o);
      if (std::find(reach.arms.begin(), reach.arms.end(), arm.name()) == reach.arms.end()) continue;
      try {
        b.MoveToTcp(arm.name(), datasets::GraspPoint(o, kind) + Eigen::Vector3d(0, 0, 0.05));
        ++visits;
      } catch (const Error&) {
      }
    }
    b.MoveTo(arm.name(), arm.home());
  }
  if (visits == 0) return false;
  *program = b.Build();
  return true;
}

TEST(Interlock, GuardsDelayAStepUntilThePeerStepHasEnded) {
  const Cell cell = Cell::Load();
  io::Scene scene;
  ProgramBuilder b(cell, scene);
  Joints q = cell.arms()[0].home();
  q[0] += 0.2;
  b.MoveTo(cell.arms()[0].name(), q);
  Joints r = cell.arms()[1].home();
  r[0] -= 0.1;
  b.MoveTo(cell.arms()[1].name(), r);
  io::Program p = b.Build();
  const double first_end = p.arms[0].steps[0].t_end;
  ASSERT_LT(p.arms[1].steps[0].t_start, first_end);
  p.arms[1].steps[0].after.push_back({p.arms[0].name, 0});
  const ExecutedSchedule s = ExecuteSchedule(p);
  ASSERT_TRUE(s.complete);
  EXPECT_DOUBLE_EQ(s.steps[1][0].start, first_end);
  // Twice slower: the guarded step moves with it.
  const ExecutedSchedule slow = ExecuteSchedule(p, {2.0, 1.0});
  EXPECT_DOUBLE_EQ(slow.steps[0][0].end, 2.0 * first_end);
  EXPECT_DOUBLE_EQ(slow.steps[1][0].start, 2.0 * first_end);
}

TEST(Interlock, GuardCycleIsADeadlock) {
  const Cell cell = Cell::Load();
  io::Scene scene;
  ProgramBuilder b(cell, scene);
  Joints q = cell.arms()[0].home();
  q[0] += 0.1;
  b.MoveTo(cell.arms()[0].name(), q);
  Joints r = cell.arms()[1].home();
  r[0] -= 0.1;
  b.MoveTo(cell.arms()[1].name(), r);
  io::Program p = b.Build();
  p.arms[0].steps[0].after.push_back({p.arms[1].name, 0});
  p.arms[1].steps[0].after.push_back({p.arms[0].name, 0});
  const ExecutedSchedule s = ExecuteSchedule(p);
  EXPECT_FALSE(s.complete);
  EXPECT_NE(s.message.find("deadlock"), std::string::npos) << s.message;
}

TEST(Interlock, InvalidOptionsAreNamed) {
  InterlockOptions o;
  o.margin = -1;
  std::string error;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("margin"), std::string::npos);
}

// The floors: over the 250 layouts of `bench plan --seeds 50` (five kinds, seeds
// 1..50), programs with their interlocks stay free of arm-arm violations when either arm runs
// twice slower than planned, while the same programs without interlocks collide; and every VAL3
// file written for them is well-formed XML with CS8 links.
TEST(Interlock, ProgramsStaySafeWithOneArmTwiceSlowerOnTheBenchLayouts) {
  const Cell cell = Cell::Load();
  int layouts = 0, with_conflicts = 0, added = 0, unsafe_without = 0, slowed_arm_arm = 0, runs = 0;
  int val3_files = 0, val3_links = 0, movel = 0;
  for (datasets::LayoutKind kind :
       {datasets::LayoutKind::kStructured, datasets::LayoutKind::kScattered,
        datasets::LayoutKind::kRedundant, datasets::LayoutKind::kCooperation,
        datasets::LayoutKind::kTwoTypes}) {
    for (unsigned seed = 1; seed <= 50; ++seed) {
      datasets::SceneOptions so;
      so.kind = kind;
      so.seed = seed;
      io::Scene scene;
      if (!datasets::GenerateScene(cell, so, &scene).success) continue;
      io::Program program;
      if (!BothArmsVisit(cell, scene, &program)) continue;
      ++layouts;
      SimOptions sim;
      sim.record_traces = false;
      const SlowedArmsResult before = SimulateSlowedArms(cell, scene, program, 2.0, sim);
      if (before.arm_arm_violations > 0) ++unsafe_without;
      InterlockOptions io;
      io.margin = sim.arm_arm_margin;
      InterlockSummary summary;
      const io::Program locked = AddInterlocks(cell, scene, program, io, &summary);
      if (summary.conflicts > summary.ordered) ++with_conflicts;
      added += summary.added;
      std::vector<std::string> unordered;
      EXPECT_TRUE(FullyInterlocked(cell, scene, locked, io, &unordered))
          << "seed " << seed << ": " << (unordered.empty() ? "" : unordered.front());
      const SimulationSummary nominal = Simulate(cell, scene, locked, sim);
      int nominal_arm_arm = 0;
      for (const auto& v : nominal.report.violations) {
        nominal_arm_arm += v.kind == io::ViolationKind::kArmArm;
      }
      EXPECT_EQ(nominal_arm_arm, 0) << "seed " << seed << ": " << nominal.message;
      const SlowedArmsResult after = SimulateSlowedArms(cell, scene, locked, 2.0, sim);
      runs += after.runs;
      slowed_arm_arm += after.arm_arm_violations;
      EXPECT_EQ(after.arm_arm_violations, 0)
          << "seed " << seed << ": " << (after.messages.empty() ? "" : after.messages.front());
      const io::Val3Options val3 = Val3OptionsFor(cell, locked);
      for (const io::ArmProgram& ap : locked.arms) {
        const auto files = io::Val3Application(locked, ap.name, val3);
        val3_files += static_cast<int>(files.size());
        movel += static_cast<int>(val3.arms.at(ap.name).linear_moves.size());
        testing::CheckVal3Files(files, &val3_links);
      }
    }
  }
  std::printf(
      "[ interlocks ] %d layouts, %d with unordered conflicts, %d interlocks added, %d "
      "unsafe at 2x without them; with them %d slowed runs, %d arm-arm violations; %d VAL3 "
      "files well-formed, %d CS8 links, %d movel\n",
      layouts, with_conflicts, added, unsafe_without, runs, slowed_arm_arm, val3_files, val3_links,
      movel);
  EXPECT_EQ(layouts, 250);
  EXPECT_EQ(slowed_arm_arm, 0);
  // The check bites: without interlocks these programs collide when an arm is slower.
  EXPECT_GT(unsafe_without, 0);
  EXPECT_GT(added, 0);
  EXPECT_EQ(val3_files, layouts * 2 * 8);
  EXPECT_EQ(val3_links, layouts * 2 * (1 + 1 + 16 + 16));
}

}  // namespace
}  // namespace bodyspace::hw
