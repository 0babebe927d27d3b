#include "hw/replay.h"

#include <gtest/gtest.h>

#include <filesystem>

#include "hw/sim.h"
#include "hw/sim_program_builder.h"
#include "hw/sim_stage.h"
#include "hw/world.h"
#include "io/atomic_file.h"
#include "io/cell.h"
#include "io/program.h"
#include "io/scene.h"
#include "io/sim_report.h"
#include "tests/io/test_dir.h"

namespace bodyspace::hw {
namespace {

const Cell& TestCell() {
  static const Cell cell = Cell::Load();
  return cell;
}

io::Scene TestScene() {
  io::Scene scene;
  io::SceneObject fuse;
  fuse.id = "fuse1";
  fuse.kind = "fuse-14x51";
  fuse.position = Eigen::Vector3d(0.22, -0.16, 0.0);
  io::SceneObject stand;
  stand.id = "stand1";
  stand.kind = "stand-3x14";
  stand.position = Eigen::Vector3d(0.05, -0.18, 0.0);
  scene.objects = {fuse, stand};
  return scene;
}

// The rx130b inserts fuse1 into stand1/h2 while the tx90l goes into the shared band and
// back, then waits for the rx130b to finish.
io::Program TwoArmProgram() {
  const io::Scene scene = TestScene();
  const io::Catalogue& catalogue = TestCell().catalogue();
  const io::ObjectKind& fuse_kind = catalogue.Get("fuse-14x51");
  const Eigen::Vector3d grasp = GraspPointOf(*scene.Find("fuse1"), fuse_kind);
  const io::HoleInWorld hole = io::HolesOf(*scene.Find("stand1"), catalogue.Get("stand-3x14"))[1];
  const Eigen::Vector3d insert = InsertionPointOf(hole, fuse_kind);
  const Eigen::Vector3d up(0, 0, 0.08);
  ProgramBuilder b(TestCell(), scene);
  b.MoveToTcp("rx130b", grasp + up);
  b.MoveLineTo("rx130b", grasp);
  b.Grasp("rx130b", "fuse1", grasp);
  b.MoveLineTo("rx130b", grasp + up);
  b.MoveToTcp("rx130b", insert + up);
  b.MoveLineTo("rx130b", insert);
  b.Release("rx130b", "fuse1", hole.name, insert);
  const int last = b.MoveLineTo("rx130b", insert + up);
  b.MoveToTcp("tx90l", Eigen::Vector3d(0.08, 0.2, 0.15));
  b.MoveTo("tx90l", TestCell().arm("tx90l").home());
  b.WaitFor("tx90l", "rx130b", last);
  return b.Build();
}

TEST(Replay, SamplesBothArmsOverTheExecutedTimeline) {
  const io::Program program = TwoArmProgram();
  const io::ReplayData d = SampleReplay(TestCell().true_arms(), TestCell(), TestScene(), program);
  ASSERT_EQ(d.arms.size(), 2u);
  EXPECT_EQ(d.arms[0].name, "rx130b");
  EXPECT_NE(d.arms[0].colour, d.arms[1].colour);
  EXPECT_NEAR(d.makespan, program.Makespan(), 1e-9);
  // 20 Hz from 0 to the makespan, the last frame at the makespan.
  ASSERT_GE(d.frames.size(), 2u);
  EXPECT_EQ(d.frames.size(), static_cast<std::size_t>(std::ceil(d.makespan * 20 - 1e-9)) + 1);
  EXPECT_DOUBLE_EQ(d.frames.front().time, 0.0);
  EXPECT_NEAR(d.frames.back().time, d.makespan, 1e-9);
  EXPECT_NEAR(d.frames[1].time, 0.05, 1e-9);
  for (const io::ReplayFrame& f : d.frames) {
    ASSERT_EQ(f.arms.size(), 2u);
    EXPECT_EQ(f.arms[1].size(), d.arms[1].radii.size());
    ASSERT_TRUE(f.approach.has_value());
    // The line's ends are as far apart as the stated distance.
    EXPECT_NEAR((f.approach->point_b - f.approach->point_a).norm(), std::abs(f.approach->distance),
                1e-9);
  }
  // Events: a grasp and a release of the rx130b, a wait of the tx90l.
  ASSERT_EQ(d.events.size(), 3u);
  EXPECT_EQ(d.events[0].type, "grasp");
  EXPECT_EQ(d.events[0].label, "fuse1");
  EXPECT_EQ(d.events[1].type, "release");
  EXPECT_EQ(d.events[1].label, "fuse1 -> stand1/h2");
  EXPECT_EQ(d.events[2].type, "wait");
  EXPECT_EQ(d.events[2].arm, 1);
  // fuse1 rests on the tray until the grasp, is held until the release, then rests in the hole.
  std::vector<const io::ReplaySolid*> spans;
  for (const io::ReplaySolid& s : d.solids) {
    if (s.id == "fuse1") spans.push_back(&s);
  }
  ASSERT_EQ(spans.size(), 2u);
  EXPECT_NEAR(spans[0]->t_to, d.events[0].start, 1e-9);
  EXPECT_NEAR(spans[1]->t_from, d.events[1].start, 1e-9);
  EXPECT_GT(spans[1]->position.z(), 0.0);  // on the hole's floor, inside the stand
  bool held = false;
  for (const io::ReplayFrame& f : d.frames) held = held || f.held[0].has_value();
  EXPECT_TRUE(held);
}

TEST(Replay, ClosestApproachIsTheSimulatorsMinArmClearance) {
  const io::Program program = TwoArmProgram();
  const SimulationSummary s = Simulate(TestCell(), TestScene(), program);
  ASSERT_TRUE(s.ok()) << s.FullReport();
  ASSERT_TRUE(s.report.min_arm_clearance.measured);
  const io::ReplayData d = SampleReplay(TestCell().true_arms(), TestCell(), TestScene(), program);
  ASSERT_TRUE(d.min_approach.has_value());
  EXPECT_NEAR(d.min_approach->distance, s.report.min_arm_clearance.distance, 1e-4);
  EXPECT_NEAR(d.min_approach->time, s.report.min_arm_clearance.time, 0.05);
  // No frame comes closer than the overall minimum.
  for (const io::ReplayFrame& f : d.frames) {
    EXPECT_GE(f.approach->distance, d.min_approach->distance - 1e-12);
  }
}

TEST(Replay, SimStageWritesThePageNextToItsFigures) {
  const bodyspace::testing::TestDir dir;
  io::WriteScene(dir / "scene.json", TestScene());
  io::WriteProgram(dir / "program.json", TwoArmProgram());
  SimStageOptions o;  // on the reference cell
  o.scene_path = dir / "scene.json";
  o.program_path = dir / "program.json";
  o.out_dir = dir / "sim";
  const SimulationSummary s = RunSimStage(o);
  ASSERT_TRUE(s.ok()) << s.FullReport();
  const std::string html = io::ReadFile(std::filesystem::path(o.out_dir) / "replay.html");
  const nlohmann::json j = io::ReplayJsonFromPage(html);
  EXPECT_EQ(j["source"], "sim");
  ASSERT_EQ(j["arms"].size(), 2u);
  EXPECT_NEAR(j["frames"].back()["t"].get<double>(), s.report.makespan, 1e-3);
  EXPECT_NEAR(j["min_approach"]["d"].get<double>(), s.report.min_arm_clearance.distance, 2e-4);
  EXPECT_EQ(j["events"].size(), 3u);

  o.out_dir = dir / "sim_no_replay";
  o.replay = false;
  RunSimStage(o);
  EXPECT_TRUE(std::filesystem::exists(std::filesystem::path(o.out_dir) / "gantt.png"));
  EXPECT_FALSE(std::filesystem::exists(std::filesystem::path(o.out_dir) / "replay.html"));
}

}  // namespace
}  // namespace bodyspace::hw
