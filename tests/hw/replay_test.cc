#include "hw/replay.h"

#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <memory>

#include "hw/sim.h"
#include "hw/sim_program_builder.h"
#include "hw/sim_schedule.h"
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

TEST(Replay, ALongProgramIsSampledSlowerToStayWithinThePageBudget) {
  const io::Program program = TwoArmProgram();
  const io::ReplayData full =
      SampleReplay(TestCell().true_arms(), TestCell(), TestScene(), program);
  EXPECT_DOUBLE_EQ(full.rate, 20.0);
  ReplayOptions tight;
  tight.max_frame_bytes = 0.3 * io::ReplayToJson(full)["frames"].dump().size();
  const io::ReplayData d =
      SampleReplay(TestCell().true_arms(), TestCell(), TestScene(), program, tight);
  EXPECT_LT(d.rate, 20.0);
  EXPECT_LT(d.frames.size(), full.frames.size());
  EXPECT_NEAR(d.frames.back().time, d.makespan, 1e-9);
  // The estimate holds the budget to within a fifth.
  EXPECT_LT(io::ReplayToJson(d)["frames"].dump().size(), 1.2 * tight.max_frame_bytes);
}

std::string Chromium() {
  for (const char* candidate : {"/usr/bin/chromium", "/usr/bin/chromium-browser"}) {
    if (std::filesystem::exists(candidate)) return candidate;
  }
  return "";
}

std::string RunChromium(const std::string& browser, const std::filesystem::path& profile,
                        const std::string& args) {
  const std::string cmd = "timeout 90 " + browser +
                          " --headless --no-sandbox --disable-gpu --no-first-run "
                          "--disable-extensions --user-data-dir=" +
                          profile.string() + " " + args + " 2>/dev/null";
  std::unique_ptr<FILE, int (*)(FILE*)> pipe(popen(cmd.c_str(), "r"), pclose);
  std::string out;
  if (!pipe) return out;
  std::array<char, 4096> buffer;
  while (const std::size_t n = fread(buffer.data(), 1, buffer.size(), pipe.get())) {
    out.append(buffer.data(), n);
  }
  return out;
}

// The text of the last <pre id="..."> in a DOM dump (the page's own, after its script).
std::string PreText(const std::string& dom, const std::string& id) {
  const std::string open = "<pre id=\"" + id + "\">";
  const std::size_t from = dom.rfind(open);
  if (from == std::string::npos) return "<missing>";
  const std::size_t begin = from + open.size();
  return dom.substr(begin, dom.find("</pre>", begin) - begin);
}

// What a person checks in a browser, through the page's own hook: the TCP the view draws at
// three times is where the program's arms put it, and the page logs no error.
TEST(Replay, TheTcpDrawnInHeadlessChromiumIsTheProgramsAndThePageLogsNoError) {
  const std::string browser = Chromium();
  if (browser.empty()) GTEST_SKIP() << "no chromium binary";
  const io::Program program = TwoArmProgram();
  const std::vector<Arm>& arms = TestCell().true_arms();
  const io::ReplayData d = SampleReplay(arms, TestCell(), TestScene(), program);
  const bodyspace::testing::TestDir dir;
  const std::filesystem::path page = dir / "replay.html";
  io::WriteReplayPage(page, d);
  // Frame times (20 Hz), early, in the middle and late.
  std::vector<double> times;
  for (const double share : {0.1, 0.5, 0.9})
    times.push_back(std::round(share * d.makespan * 20) / 20);
  std::string probe;
  for (const double t : times) probe += (probe.empty() ? "" : ",") + std::to_string(t);
  const std::string dom = RunChromium(
      browser, dir / "profile", "--dump-dom 'file://" + page.string() + "#probe=" + probe + "'");
  ASSERT_NE(dom.find("data-replay-mode"), std::string::npos) << dom.substr(0, 1000);
  EXPECT_EQ(PreText(dom, "errors"), "");
  const nlohmann::json drawn = nlohmann::json::parse(PreText(dom, "probe"));
  ASSERT_EQ(drawn.size(), times.size());
  const ExecutedSchedule schedule = ExecuteSchedule(program);
  for (std::size_t a = 0; a < arms.size(); ++a) {
    JointTrack track = ExecutedTrack(program, schedule, program.ArmIndex(arms[a].name()));
    for (std::size_t k = 0; k < times.size(); ++k) {
      const Eigen::Vector3d expected = arms[a].TcpInWorld(track.At(times[k]));
      const nlohmann::json& p = drawn[k]["tcp"][a];
      ASSERT_TRUE(p.is_array()) << drawn.dump();
      const Eigen::Vector3d got(p[0].get<double>(), p[1].get<double>(), p[2].get<double>());
      // The page carries lengths to 0.1 mm.
      EXPECT_LT((got - expected).norm(), 1e-4) << arms[a].name() << " at t = " << times[k];
    }
  }
  // And a screenshot, as a person would look at it.
  const std::filesystem::path png = dir / "replay.png";
  RunChromium(browser, dir / "profile2",
              "--window-size=1280,900 --screenshot=" + png.string() + " 'file://" + page.string() +
                  "#t=" + std::to_string(times[1]) + "'");
  ASSERT_TRUE(std::filesystem::exists(png));
  EXPECT_GT(std::filesystem::file_size(png), 10000u);
}

}  // namespace
}  // namespace bodyspace::hw
