#include "io/regress.h"

#include <gtest/gtest.h>

#include <set>

#include "io/atomic_file.h"
#include "io/error.h"
#include "io/json_flatten.h"
#include "io/manifest.h"
#include "tests/io/test_dir.h"

namespace bodyspace::io {
namespace {
namespace fs = std::filesystem;
using nlohmann::json;
using testing::TestDir;

TEST(Regress, PinnedProfilesCoverThePipelineForEveryArm) {
  const RegressProfile quick = PinnedProfile("quick");
  std::set<std::string> stages;
  for (const auto& s : quick.steps) stages.insert(s.stage);
  for (const char* stage :
       {"babble", "train-body", "train-space", "scene", "render", "perceive", "plan", "sim"}) {
    EXPECT_TRUE(stages.count(stage)) << stage;
  }
  int babbles = 0;
  for (const auto& s : quick.steps) babbles += s.stage == "babble";
  EXPECT_EQ(babbles, 4);  // both arms of the reference cell, a log for each model
  EXPECT_GT(PinnedProfile("full").steps.size(), quick.steps.size());
  EXPECT_THROW(PinnedProfile("slow"), Error);
}

TEST(Regress, MetricsComeFromManifestsReportsAndScenesWithoutTimings) {
  TestDir dir;
  RegressProfile p;
  p.name = "quick";
  p.steps = {{"train-body/tx90l", "train-body", {}, "model", ""},
             {"perceive/scattered", "perceive", {}, "detected.json", "truth.json"}};
  {
    ArtifactWriter w(dir.path() / "model", "body-model", false);
    WriteFileAtomic(w.PathFor("report.json"), R"({"verdict": "ok"})");
    w.manifest().metrics = {
        {"test", {{"rmse_mm", 0.4}}}, {"epochs", 120},
        {"seconds_per_epoch", 1.5},   {"training_time_s", 300.0},
        {"total_s", 301.0},           {"curve", json::array({1, 2, 3, 4, 5, 6, 7, 8, 9, 10})}};
    w.Commit();
  }
  const std::string truth = R"({"format": "bodyspace.scene/1", "frame": "world", "objects": [
      {"id": "fuse1", "kind": "fuse-14x51", "position": [0.1, 0.1, 0.0], "yaw": 0.0},
      {"id": "fuse2", "kind": "fuse-14x51", "position": [0.3, 0.1, 0.0], "yaw": 0.0}]})";
  const std::string detected = R"({"format": "bodyspace.scene/1", "frame": "world", "objects": [
      {"id": "d1", "kind": "fuse-14x51", "position": [0.101, 0.1, 0.0], "yaw": 0.0,
       "confidence": 0.9}]})";
  WriteFileAtomic(dir.path() / "truth.json", truth);
  WriteFileAtomic(dir.path() / "detected.json", detected);
  const auto m = CollectMetrics(p, dir.path());
  EXPECT_DOUBLE_EQ(m.at("train-body/tx90l.test.rmse_mm").get<double>(), 0.4);
  EXPECT_EQ(m.at("train-body/tx90l.epochs"), 120);
  EXPECT_EQ(m.at("train-body/tx90l/report.verdict"), "ok");
  EXPECT_FALSE(m.count("train-body/tx90l.seconds_per_epoch"));
  EXPECT_FALSE(m.count("train-body/tx90l.training_time_s"));
  EXPECT_FALSE(m.count("train-body/tx90l.total_s"));
  EXPECT_FALSE(m.count("train-body/tx90l.curve[0]"));
  EXPECT_EQ(m.at("perceive/scattered.matched"), 1);
  EXPECT_EQ(m.at("perceive/scattered.missed"), 1);
  EXPECT_EQ(m.at("perceive/scattered.kind_correct"), 1);
  EXPECT_NEAR(m.at("perceive/scattered.position_error_median_mm").get<double>(), 1.0, 1e-6);
}

TEST(Regress, ValuesBeyondTheirToleranceFailAndDigestsAreOnlyReported) {
  Baseline b;
  b.profile = "quick";
  b.entries["a.rmse_mm"] = {0.40, 0.0, 0.25, false, false, false};
  b.entries["a.neurons"] = {480, 0.0, 0.05, false, false, false};
  b.entries["sim/verdict"] = {"ok", 0.0, 0.0, false, false, false};
  b.entries["plan/program.json#sha256"] = {"abc", 0.0, 0.0, true, false, false};
  b.entries["gone"] = {1, 0.0, 0.0, false, false, false};
  std::map<std::string, json> now = {{"a.rmse_mm", 0.55},
                                     {"a.neurons", 470},
                                     {"sim/verdict", "ok"},
                                     {"plan/program.json#sha256", "abd"},
                                     {"brand.new", 3}};
  RegressSummary s;
  Compare(b, now, false, true, &s);
  EXPECT_EQ(s.compared, 5);
  EXPECT_EQ(s.failed, 2);  // rmse moved 37 % (tolerance 25 %), and "gone" is missing
  EXPECT_TRUE(s.rows.at(0).failed && s.rows.at(1).failed);
  bool saw_new = false;
  for (const auto& r : s.rows) {
    if (r.key == "a.neurons") {
      EXPECT_FALSE(r.failed);
    }
    if (r.key == "plan/program.json#sha256") {
      EXPECT_EQ(r.change, "changed");
    }
    if (r.key == "brand.new") saw_new = r.change == "new";
  }
  EXPECT_TRUE(saw_new);
  EXPECT_NE(s.FullReport().find("REGRESSED"), std::string::npos);
  EXPECT_EQ(s.FullReport().find("sim/verdict"), std::string::npos);  // unchanged: no line
  EXPECT_NE(s.FullReport().find("a.neurons"), std::string::npos);    // moved within tolerance
  RegressSummary strict;
  Compare(b, now, true, true, &strict);
  EXPECT_EQ(strict.failed, 3);
  now["sim/verdict"] = "collision";
  RegressSummary verdict;
  Compare(b, now, false, true, &verdict);
  EXPECT_EQ(verdict.failed, 3);
}

TEST(Regress, BaselineRoundTripsAndBadFilesFailClearly) {
  TestDir dir;
  Baseline b;
  b.profile = "full";
  b.entries["x"] = {1.5, 0.01, 0.1, false, false, false};
  b.entries["d"] = {"ff", 0.0, 0.0, true, false, false};
  b.entries["c"] = {0.2, 0.001, 0.25, false, true, false};
  b.entries["n"] = {90, 2.0, 0.25, false, false, true};
  WriteBaseline(dir / "b.json", b);
  const Baseline r = ReadBaseline(dir / "b.json");
  EXPECT_EQ(r.profile, "full");
  EXPECT_DOUBLE_EQ(r.entries.at("x").rel, 0.1);
  EXPECT_TRUE(r.entries.at("d").digest);
  EXPECT_TRUE(r.entries.at("c").floor);
  EXPECT_FALSE(r.entries.at("c").effort);
  EXPECT_TRUE(r.entries.at("n").effort);
  EXPECT_FALSE(r.entries.at("x").floor || r.entries.at("x").effort);
  auto fails = [&](const std::string& text, const std::string& needle) {
    WriteFileAtomic(dir / "bad.json", text);
    try {
      ReadBaseline(dir / "bad.json");
      ADD_FAILURE() << "accepted: " << text;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  fails(R"({"format": "other/1", "profile": "quick", "entries": {}})", "bad.json");
  fails(R"({"format": "bodyspace.regress-baseline/1", "profile": "slow", "entries": {}})",
        "profile");
  fails(R"({"format": "bodyspace.regress-baseline/1", "profile": "quick",
            "entries": {"k": {"value": 1, "rel": -1}}})",
        "entries.k");
  fails(R"({"format": "bodyspace.regress-baseline/1", "profile": "quick",
            "entries": {"k": {"tolerance": 1}}})",
        "value");
  fails(R"({"format": "bodyspace.regress-baseline/1", "profile": "quick",
            "entries": {"k": {"value": 1, "floor": "yes"}}})",
        "entries.k: floor must be true or false");
  // Both escaped as nlohmann exceptions (out_of_range 403, type_error 302), not Errors.
  fails(R"({"format": "bodyspace.regress-baseline/1", "profile": "quick"})",
        "bad.json: entries: must be an object");
  fails(R"({"format": "bodyspace.regress-baseline/1", "profile": "quick",
            "entries": {"k": {"value": "abc", "digest": "yes"}}})",
        "bad.json: entries.k: digest must be true or false");
}

// A plan that keeps the arms further apart is not a regression, one that brings them closer
// beyond the tolerance is; how much a solver searched is reported, and fails only when strict.
TEST(Regress, ClearancesMayOnlyFallWithinTheirToleranceAndSolverEffortIsReported) {
  const BaselineEntry clearance =
      DefaultEntry("sim/redundant/report.min_arm_clearance.distance", 0.0685);
  EXPECT_TRUE(clearance.floor);
  EXPECT_FALSE(clearance.effort);
  const BaselineEntry reaches = DefaultEntry("plan/redundant/report.pmp_reaches", 180);
  EXPECT_TRUE(reaches.effort);
  EXPECT_FALSE(reaches.floor);
  EXPECT_TRUE(DefaultEntry("calibrate/rx130b/report.evaluations", 4).effort);
  EXPECT_FALSE(DefaultEntry("plan/redundant/report.insertions", 6).effort);
  EXPECT_FALSE(DefaultEntry("sim/redundant/report.makespan", 20.0).floor);
  Baseline b;
  b.profile = "full";
  b.entries["sim/redundant/report.min_arm_clearance.distance"] = clearance;
  b.entries["plan/redundant/report.pmp_reaches"] = reaches;
  auto failed = [&](double clearance_now, int reaches_now, bool strict) {
    RegressSummary s;
    Compare(b,
            {{"sim/redundant/report.min_arm_clearance.distance", clearance_now},
             {"plan/redundant/report.pmp_reaches", reaches_now}},
            strict, false, &s);
    return s.failed;
  };
  EXPECT_EQ(failed(0.195, 180, false), 0);  // further apart
  EXPECT_EQ(failed(0.060, 180, false), 0);  // closer, within 25 %
  EXPECT_EQ(failed(0.040, 180, false), 1);  // closer beyond it
  EXPECT_EQ(failed(0.0685, 130, false), 0);
  EXPECT_EQ(failed(0.0685, 130, true), 1);
  EXPECT_EQ(failed(0.0685, 181, true), 0);  // within its tolerance even when strict
}

TEST(Regress, AMissingStageOrBaselineIsAClearError) {
  TestDir dir;
  RegressOptions o;
  o.baseline = dir.path() / "none.json";
  o.work_dir = dir.path() / "run";
  o.bin_dir = dir.path() / "bin";
  try {
    RunRegress(o);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("--update"), std::string::npos) << e.what();
  }
  o.update = true;
  try {
    RunRegress(o);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("is not built"), std::string::npos) << e.what();
  }
  std::string why;
  o.profile = "slow";
  EXPECT_FALSE(o.IsValid(&why));
}

TEST(JsonFlatten, NamesLeavesByPathAndKeepsLongArraysWhole) {
  const json j = {{"a", {{"b", 1}, {"c", json::array({1, 2})}}},
                  {"curve", json::array({1, 2, 3, 4, 5, 6, 7, 8, 9})},
                  {"none", nullptr},
                  {"empty", json::object()}};
  const auto flat = FlattenJson(j);
  EXPECT_EQ(flat.at("a.b"), 1);
  EXPECT_EQ(flat.at("a.c[1]"), 2);
  EXPECT_TRUE(flat.at("curve").is_array());  // 9 > 8 elements: one leaf
  EXPECT_TRUE(flat.at("none").is_null());
  EXPECT_FALSE(flat.count("empty"));
  EXPECT_EQ(flat.size(), 5u);
  EXPECT_EQ(FlattenJson(j, "step").count("step.a.b"), 1u);
  EXPECT_EQ(FlattenJson(json::array({1, 2, 3}), "x", 2).at("x").size(), 3u);
}

TEST(Regress, DefaultTolerancesAreExactForOutcomesAndLooseForLearntModels) {
  auto entry = [](const std::string& k, const json& v) { return DefaultEntry(k, v); };
  for (const auto& [k, v] : std::vector<std::pair<std::string, json>>{
           {"sim/cooperation/report.assemblies_completed", 1},
           {"plan/scattered-detected/report.simulator.parts_inserted", 6},
           {"plan/cooperation.relocations", 3},
           {"sim/cooperation/report.verdict", "ok"},
           {"scene/redundant.fuses", 4},
           {"perceive/scattered.matched", 8},
           {"babble/tx90l.samples", 4000}}) {
    const BaselineEntry e = entry(k, v);
    EXPECT_EQ(e.abs, 0.0) << k;
    EXPECT_EQ(e.rel, 0.0) << k;
    EXPECT_FALSE(e.digest) << k;
  }
  const BaselineEntry rmse = entry("train-body/tx90l.test_rmse_mm", 2.5);
  EXPECT_DOUBLE_EQ(rmse.rel, 0.5);
  EXPECT_EQ(entry("train-body/tx90l.parameters", 1829).rel, 0.0);
  EXPECT_DOUBLE_EQ(entry("train-space/rx130b.neurons", 470).rel, 0.05);
  EXPECT_DOUBLE_EQ(entry("train-space/rx130b.quantisation_error_m", 0.017).rel, 0.25);
  EXPECT_DOUBLE_EQ(entry("plan/cooperation.makespan_s", 200.0).rel, 0.25);
  EXPECT_TRUE(entry("plan/cooperation/program.json#sha256", "ab").digest);
  EXPECT_TRUE(entry("sim/cooperation/report.scene_sha256", "ab").digest);
  // A training that got twice as bad fails; one that moved by a third passes.
  Baseline b;
  b.profile = "quick";
  b.entries["train-body/tx90l.test_rmse_mm"] = rmse;
  RegressSummary worse, moved;
  Compare(b, {{"train-body/tx90l.test_rmse_mm", 5.0}}, false, false, &worse);
  Compare(b, {{"train-body/tx90l.test_rmse_mm", 3.3}}, false, false, &moved);
  EXPECT_EQ(worse.failed, 1);
  EXPECT_EQ(moved.failed, 0);
}

TEST(Regress, ReportsGiveTheirTotalsNotTheirMessagesOrItemLists) {
  TestDir dir;
  RegressProfile p;
  p.name = "quick";
  p.steps = {{"sim/coop", "sim", {}, "sim", ""}};
  {
    ArtifactWriter w(dir.path() / "sim", "sim-report", false);
    WriteFileAtomic(w.PathFor("report.json"), R"({"verdict": "ok", "message": "took 1.2 s",
        "assemblies_completed": 1, "options": {"margin": 0.01},
        "stands": [{"stand": "stand1", "complete": true}],
        "min_arm_clearance": {"distance": 0.2}})");
    w.Commit();
  }
  const auto m = CollectMetrics(p, dir.path());
  EXPECT_EQ(m.at("sim/coop/report.verdict"), "ok");
  EXPECT_EQ(m.at("sim/coop/report.assemblies_completed"), 1);
  EXPECT_DOUBLE_EQ(m.at("sim/coop/report.min_arm_clearance.distance").get<double>(), 0.2);
  EXPECT_FALSE(m.count("sim/coop/report.message"));
  EXPECT_FALSE(m.count("sim/coop/report.options.margin"));
  EXPECT_FALSE(m.count("sim/coop/report.stands[0].complete"));
}

TEST(Regress, TheSimulatorsUnsafeExitIsAnOutcomeNotAFailureToRun) {
  const RegressProfile quick = PinnedProfile("quick");
  int sims = 0;
  for (const auto& s : quick.steps) {
    if (s.stage != "sim") {
      EXPECT_EQ(s.accepted_status, std::vector<int>{0}) << s.name;
      continue;
    }
    ++sims;
    EXPECT_NE(std::find(s.accepted_status.begin(), s.accepted_status.end(), 3),
              s.accepted_status.end());
  }
  EXPECT_GE(sims, 2);  // the parallel (detected) and the cooperative layout
}

TEST(Regress, AWorkDirectoryThatIsNotItsOwnIsNeverReplaced) {
  TestDir dir;
  WriteFileAtomic(dir.path() / "mine" / "precious.txt", "keep me");
  RegressOptions o;
  o.baseline = dir.path() / "b.json";
  o.update = true;
  o.work_dir = dir.path() / "mine";
  o.bin_dir = dir.path() / "bin";
  try {
    RunRegress(o);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("not a regress work directory"), std::string::npos)
        << e.what();
  }
  EXPECT_TRUE(fs::exists(dir.path() / "mine" / "precious.txt"));
}

TEST(Regress, CommittedBaselinesReadAndMatchTheirProfiles) {
  for (const std::string profile : {"quick", "full"}) {
    const fs::path path =
        fs::path(BODYSPACE_TEST_SOURCE_DIR) / "tests" / "regress" / (profile + ".json");
    const Baseline b = ReadBaseline(path.string());
    EXPECT_EQ(b.profile, profile);
    std::set<std::string> steps;
    for (const auto& s : PinnedProfile(profile).steps) steps.insert(s.name);
    int verdicts = 0, assemblies = 0;
    for (const auto& [key, e] : b.entries) {
      // Every key belongs to a step of the profile ("<step>.metric" or "<step>/report...").
      bool known = false;
      for (const auto& s : steps) {
        known = known || key.rfind(s + ".", 0) == 0 || key.rfind(s + "/", 0) == 0;
      }
      EXPECT_TRUE(known) << profile << ": " << key;
      // What a metric is (a clearance, solver effort) follows from its name, as --update says.
      const BaselineEntry by_name = DefaultEntry(key, e.value);
      EXPECT_EQ(e.floor, by_name.floor) << key;
      EXPECT_EQ(e.effort, by_name.effort) << key;
      if (key.find("report.verdict") != std::string::npos) {
        ++verdicts;
        EXPECT_TRUE(e.value.is_string());
      }
      if (key.find("assemblies_completed") != std::string::npos) {
        ++assemblies;
        EXPECT_EQ(e.abs, 0.0) << key;
        EXPECT_EQ(e.rel, 0.0) << key;
      }
      EXPECT_FALSE(key.find("time") != std::string::npos &&
                   key.find("makespan") == std::string::npos)
          << key;
    }
    EXPECT_GE(verdicts, 2) << profile;
    EXPECT_GE(assemblies, 2) << profile;
  }
}

}  // namespace
}  // namespace bodyspace::io
