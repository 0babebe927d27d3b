#include "io/replay_page.h"

#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "io/atomic_file.h"
#include "io/error.h"
#include "io/three_js.h"
#include "tests/io/test_dir.h"

namespace bodyspace::io {
namespace {

// Two arms of one capsule each, 1 s at 20 Hz, coming within 30 mm of each other.
ReplayData TwoArms() {
  ReplayData d;
  d.title = "two arms";
  d.source = "test";
  d.makespan = 1.0;
  d.rate = 20.0;
  for (const char* name : {"left", "right"}) {
    ReplayArm a;
    a.name = name;
    a.colour = "#123456";
    a.capsule_names = {"forearm"};
    a.radii = {0.05};
    d.arms.push_back(a);
  }
  for (int k = 0; k <= 20; ++k) {
    ReplayFrame f;
    f.time = k / 20.0;
    const double gap = 0.5 - 0.37 * f.time;  // axis distance
    f.arms = {{{Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0, 0, 0.5), 0.05}},
              {{Eigen::Vector3d(gap, 0, 0), Eigen::Vector3d(gap, 0, 0.5), 0.05}}};
    f.held = {std::nullopt,
              ReplaySegment{Eigen::Vector3d(gap, 0, 0), Eigen::Vector3d(gap, 0, -0.05), 0.007}};
    ReplayApproach a;
    a.distance = gap - 0.1;
    a.time = f.time;
    a.link_a = a.link_b = "forearm";
    a.point_a = Eigen::Vector3d(0.05, 0, 0.2);
    a.point_b = Eigen::Vector3d(gap - 0.05, 0, 0.2);
    f.approach = a;
    d.frames.push_back(f);
  }
  d.min_approach = d.frames.back().approach;
  ReplaySolid tray;
  tray.id = tray.role = "tray";
  tray.size = Eigen::Vector3d(0.7, 0.8, 0.05);
  d.solids.push_back(tray);
  // A label that would end the data's <script> if it were written as it is.
  d.events.push_back({1, "grasp", 0.2, 0.4, "</script><b>fuse1"});
  d.notes = {"a note"};
  d.violations.push_back(
      {0.9, 0.95, Eigen::Vector3d(0.06, 0, 0.2), "left forearm and right forearm 3.0 mm apart"});
  return d;
}

TEST(ReplayPage, EmbedsDataThatReadsBack) {
  const bodyspace::testing::TestDir dir;
  const std::filesystem::path path = dir.path() / "replay.html";
  WriteReplayPage(path, TwoArms());
  const std::string html = ReadFile(path);
  const nlohmann::json j = ReplayJsonFromPage(html);
  EXPECT_EQ(j["format"], kReplayFormat);
  ASSERT_EQ(j["arms"].size(), 2u);
  EXPECT_EQ(j["arms"][1]["name"], "right");
  ASSERT_EQ(j["frames"].size(), 21u);
  EXPECT_DOUBLE_EQ(j["frames"][20]["t"].get<double>(), 1.0);
  // One capsule: six numbers per arm, rounded to 0.1 mm.
  ASSERT_EQ(j["frames"][20]["arms"][1].size(), 6u);
  EXPECT_NEAR(j["frames"][20]["arms"][1][0].get<double>(), 0.13, 1e-9);
  EXPECT_TRUE(j["frames"][0]["held"][0].is_null());
  EXPECT_EQ(j["frames"][0]["held"][1].size(), 7u);
  EXPECT_NEAR(j["min_approach"]["d"].get<double>(), 0.03, 1e-9);
  ASSERT_EQ(j["events"].size(), 1u);
  EXPECT_EQ(j["events"][0]["label"], "</script><b>fuse1");
  EXPECT_EQ(j["solids"][0]["role"], "tray");
  EXPECT_FALSE(j["solids"][0].contains("to"));  // shown throughout
  ASSERT_EQ(j["violations"].size(), 1u);
  EXPECT_DOUBLE_EQ(j["violations"][0]["t0"].get<double>(), 0.9);
  EXPECT_NEAR(j["violations"][0]["p"][0].get<double>(), 0.06, 1e-9);
}

// The text before every http(s):// address of `html` that reads like a load: src=, href=,
// url(, import or fetch( in front of it.
std::vector<std::string> Loads(const std::string& html) {
  std::vector<std::string> loads;
  for (std::size_t at = html.find("http"); at != std::string::npos;
       at = html.find("http", at + 1)) {
    if (html.compare(at, 7, "http://") != 0 && html.compare(at, 8, "https://") != 0) continue;
    std::string before = html.substr(at >= 12 ? at - 12 : 0, at >= 12 ? 12 : at);
    std::erase_if(before, [](char c) { return c == '"' || c == '\'' || c == ' ' || c == '`'; });
    for (const char* verb : {"src=", "href=", "url(", "import", "import(", "from", "fetch("}) {
      const std::string v = verb;
      if (before.size() >= v.size() && before.compare(before.size() - v.size(), v.size(), v) == 0) {
        loads.push_back(html.substr(at >= 12 ? at - 12 : 0, 60));
      }
    }
  }
  return loads;
}

TEST(ReplayPage, LoadsNothingFromTheNetwork) {
  std::string html = ReplayPageHtml(TwoArms());
  EXPECT_TRUE(Loads(html).empty()) << Loads(html).front();
  EXPECT_EQ(html.find("<link"), std::string::npos);
  // Outside the inlined library the page names no address at all.
  const std::string three = ThreeJsSource();
  if (!three.empty()) html.erase(html.find(three), three.size());
  EXPECT_EQ(html.find("http:"), std::string::npos);
  EXPECT_EQ(html.find("https:"), std::string::npos);
  EXPECT_EQ(html.find("src="), std::string::npos);
  // The check itself finds a load.
  EXPECT_EQ(Loads("<script src=\"https://cdn.example/three.js\">").size(), 1u);
}

TEST(ReplayPage, InlinesThreeJsWhenTheBuildHadIt) {
  const std::string html = ReplayPageHtml(TwoArms());
  if (ThreeJsVersion().empty()) {
    EXPECT_NE(html.find("three.js was not available"), std::string::npos);
    GTEST_SKIP() << "built without three.js: " << ThreeJsUnavailableReason();
  }
  EXPECT_EQ(ThreeJsVersion(), "0.158.0");
  EXPECT_GT(ThreeJsSource().size(), 300000u);
  EXPECT_NE(html.find(ThreeJsSource()), std::string::npos);
  EXPECT_EQ(ReplayJsonFromPage(html)["three_js"], "0.158.0");
  // The library, the data and the page's script: a 1 s page stays near the library's size.
  EXPECT_LT(html.size(), ThreeJsSource().size() + 100000);
}

// The page's script runs in a real browser: headless Chromium prints the DOM after the script
// built the controls and drew the first frame.
TEST(ReplayPage, RunsInHeadlessChromium) {
  std::string browser;
  for (const char* candidate : {"/usr/bin/chromium", "/usr/bin/chromium-browser"}) {
    if (std::filesystem::exists(candidate)) browser = candidate;
  }
  if (browser.empty()) GTEST_SKIP() << "no chromium binary";
  const bodyspace::testing::TestDir dir;
  const std::filesystem::path path = dir.path() / "replay.html";
  WriteReplayPage(path, TwoArms());
  const std::string cmd =
      "timeout 60 " + browser +
      " --headless --no-sandbox --disable-gpu --no-first-run --disable-extensions "
      "--user-data-dir=" +
      (dir.path() / "profile").string() + " --dump-dom file://" + path.string() + " 2>/dev/null";
  std::unique_ptr<FILE, int (*)(FILE*)> pipe(popen(cmd.c_str(), "r"), pclose);
  ASSERT_NE(pipe, nullptr);
  std::string dom;
  std::array<char, 4096> buffer;
  while (const std::size_t n = fread(buffer.data(), 1, buffer.size(), pipe.get())) {
    dom.append(buffer.data(), n);
  }
  EXPECT_NE(dom.find("data-replay-mode=\""), std::string::npos) << dom.substr(0, 2000);
  EXPECT_NE(dom.find("0.00 / 1.00 s"), std::string::npos);
  EXPECT_NE(dom.find("closest approach 400.0 mm"), std::string::npos);
  EXPECT_NE(dom.find("id=\"slider\""), std::string::npos);
  // The simulator's violation is listed with its time and marked on its own timeline row.
  EXPECT_NE(dom.find("violation at t = 0.90 s: left forearm and right forearm 3.0 mm apart"),
            std::string::npos);
  EXPECT_NE(dom.find("class=\"mark violation\""), std::string::npos);
}

TEST(ReplayPage, APageWithoutDataIsAnError) {
  EXPECT_THROW(ReplayJsonFromPage("<html></html>"), Error);
  EXPECT_THROW(ReplayJsonFromPage(std::string(kReplayDataBegin) + "{\"a\": " + kReplayDataEnd),
               Error);
}

}  // namespace
}  // namespace bodyspace::io
