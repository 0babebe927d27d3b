// Planner benchmark over random layouts of every kind, with seeds the tests
// do not use (tests: 101-106, 201-203; here 10000 + i):
//  - share of written programs that pass the cell simulator (floor 100 %);
//  - layouts whose inserted parts equal the reachable maximum (floor >= 99 %); the maximum is
//    judged with the TRUE kinematics: per fuse kind, min(fuses some arm reaches, free holes of
//    that kind some arm reaches), counting a fuse that only one arm reaches and a hole only
//    another reaches as placeable (relocation through the shared workspace). Reaching means a
//    vertical gripper at the point and at the lowest approach point above it (the planner's
//    minimum approach height, 45 mm: a fuse must be lifted out of the fingers' way and enter
//    a hole from above its opening);
//  - planning time (floor 1 s, aim 0.2 s for six fuses and two stands, one core), makespan,
//    waits and relocations per kind;
//  - planning time against the number of parts: random layouts of N fuses and N / 3
//    three-hole stands for every N of --sweep (6, 12, 24, 48 by default), --sweep-seeds each.
//   bodyspace-bench-plan [--models MODELS_DIR] [--layouts 200] [--sweep 6,12,24,48]
//                        [--sweep-seeds 3] [--out plan_bench.json]
// Without --models the small models of the planner tests are used (trained once, cached).
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdio>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>

#include "datasets/scene_generator.h"
#include "hw/reachability.h"
#include "hw/world.h"
#include "io/atomic_file.h"
#include "plan/verified_planning.h"
#include "tests/bench/bench_stats.h"
#include "tests/plan/plan_fixture.h"

using namespace bodyspace;

namespace {

using bench::Percentile;

bool ArmReaches(const hw::Arm& arm, const Eigen::Vector3d& point, double approach) {
  return hw::SolveTopDownIk(arm, point).success &&
         hw::SolveTopDownIk(arm, point + Eigen::Vector3d(0, 0, approach)).success;
}

int ReachableMaximum(const hw::Cell& cell, const io::Scene& scene, double approach) {
  const io::Catalogue& cat = cell.catalogue();
  std::map<std::string, int> fuses, holes;
  for (const io::SceneObject& o : scene.objects) {
    const io::ObjectKind& k = cat.Get(o.kind);
    if (k.IsStand()) {
      const io::ObjectKind& part = cat.Get(k.accepts);
      for (const io::HoleInWorld& h : io::HolesOf(o, k)) {
        if (h.filled) continue;
        for (const hw::Arm& arm : cell.arms()) {
          if (ArmReaches(arm, hw::InsertionPointOf(h, part), approach)) {
            ++holes[k.accepts];
            break;
          }
        }
      }
    } else {
      for (const hw::Arm& arm : cell.arms()) {
        if (ArmReaches(arm, hw::GraspPointOf(o, k), approach)) {
          ++fuses[o.kind];
          break;
        }
      }
    }
  }
  int total = 0;
  for (const auto& [kind, n] : fuses) total += std::min(n, holes[kind]);
  return total;
}

}  // namespace

int main(int argc, char** argv) {
  std::string models, out = "plan_bench.json", cell_path = io::ReferenceCellPath();
  int layouts = 200;
  CLI::App app("planner benchmark");
  app.add_option("--models", models, "models directory (<arm>/body, <arm>/space)");
  app.add_option("--cell", cell_path, "cell file");
  app.add_option("--layouts", layouts, "random layouts (kinds round robin)");
  std::vector<int> sweep = {6, 12, 24, 48};
  int sweep_seeds = 3;
  app.add_option("--sweep", sweep, "fuse counts of the planning-time sweep (0: none)")
      ->delimiter(',');
  app.add_option("--sweep-seeds", sweep_seeds, "random layouts per fuse count");
  app.add_option("--out", out, "JSON result file");
  CLI11_PARSE(app, argc, argv);
  try {
    const hw::Cell cell = hw::Cell::Load(cell_path);
    const auto arm_models =
        models.empty() ? plan::testing::CellModels(cell) : plan::LoadArmModels(cell, models);
    const plan::PlanningSpace space(cell, arm_models);
    const std::vector<datasets::LayoutKind> kinds = {
        datasets::LayoutKind::kStructured, datasets::LayoutKind::kScattered,
        datasets::LayoutKind::kRedundant, datasets::LayoutKind::kCooperation,
        datasets::LayoutKind::kTwoTypes};
    struct Stats {
      int layouts = 0, written = 0, passed = 0, at_max = 0, relocations = 0, waits = 0;
      std::vector<double> plan_s, total_s, makespan, wait_s;
    };
    std::map<std::string, Stats> per_kind;
    Stats all;
    nlohmann::json rows = nlohmann::json::array();
    for (int i = 0; i < layouts; ++i) {
      datasets::SceneOptions so;
      so.kind = kinds[i % kinds.size()];
      so.seed = 10000 + i;
      io::Scene scene;
      if (!datasets::GenerateScene(cell, so, &scene).success) continue;
      const int maximum = ReachableMaximum(cell, scene, hw::kMinApproachHeight);
      const plan::VerifiedPlan v = plan::PlanAndVerify(space, scene);
      // An independent check of what would be written.
      const bool passes = v.verified && hw::Simulate(cell, scene, v.plan.program).ok();
      const int inserted = v.verified ? v.verification.report.parts_inserted : 0;
      for (Stats* s : {&per_kind[datasets::ToString(so.kind)], &all}) {
        ++s->layouts;
        s->written += v.verified;
        s->passed += passes;
        s->at_max += inserted >= maximum;
        s->relocations += v.plan.relocations;
        s->waits += v.plan.waits;
        s->plan_s.push_back(v.plan.planning_time);
        s->total_s.push_back(v.total_time);
        if (v.verified) s->makespan.push_back(v.plan.makespan);
        s->wait_s.push_back(v.plan.wait_time);
      }
      rows.push_back({{"kind", datasets::ToString(so.kind)},
                      {"seed", so.seed},
                      {"verified", v.verified},
                      {"inserted", inserted},
                      {"maximum", maximum},
                      {"attempts", v.attempts.size()},
                      {"planning_s", v.plan.planning_time},
                      {"total_s", v.total_time},
                      {"makespan_s", v.plan.makespan},
                      {"waits", v.plan.waits},
                      {"relocations", v.plan.relocations}});
      std::fprintf(stderr, "\r%d/%d", i + 1, layouts);
    }
    std::fprintf(stderr, "\n");
    auto summary = [](const Stats& s) {
      auto mean = [](const std::vector<double>& v) {
        double t = 0;
        for (double x : v) t += x;
        return v.empty() ? NAN : t / v.size();
      };
      return nlohmann::json{
          {"layouts", s.layouts},
          {"programs_written", s.written},
          {"written_passing_sim_pct", s.written ? 100.0 * s.passed / s.written : NAN},
          {"at_reachable_max_pct", s.layouts ? 100.0 * s.at_max / s.layouts : NAN},
          {"planning_s",
           {{"median", Percentile(s.plan_s, 0.5)},
            {"p99", Percentile(s.plan_s, 0.99)},
            {"max", Percentile(s.plan_s, 1.0)}}},
          {"plan_and_verify_s",
           {{"median", Percentile(s.total_s, 0.5)}, {"max", Percentile(s.total_s, 1.0)}}},
          {"makespan_s_mean", mean(s.makespan)},
          {"waits_mean", s.layouts ? double(s.waits) / s.layouts : NAN},
          {"wait_s_mean", mean(s.wait_s)},
          {"relocations_mean", s.layouts ? double(s.relocations) / s.layouts : NAN}};
    };
    nlohmann::json result = {
        {"all", summary(all)}, {"per_kind", nlohmann::json::object()}, {"layouts", rows}};
    std::printf("%-12s %7s %8s %9s %9s %9s %9s %7s %7s\n", "kind", "layouts", "pass%", "at-max%",
                "plan med", "plan max", "makespan", "waits", "reloc");
    auto print = [](const std::string& name, const nlohmann::json& s) {
      std::printf("%-12s %7d %8.1f %9.1f %8.3fs %8.3fs %8.1fs %7.2f %7.2f\n", name.c_str(),
                  s["layouts"].get<int>(), s["written_passing_sim_pct"].get<double>(),
                  s["at_reachable_max_pct"].get<double>(), s["planning_s"]["median"].get<double>(),
                  s["planning_s"]["max"].get<double>(), s["makespan_s_mean"].get<double>(),
                  s["waits_mean"].get<double>(), s["relocations_mean"].get<double>());
    };
    for (const auto& [kind, s] : per_kind) {
      result["per_kind"][kind] = summary(s);
      print(kind, result["per_kind"][kind]);
    }
    print("all", result["all"]);
    // Planning time against size: the event loop plans every sub-task against every placed
    // one, so time grows faster than the number of parts.
    nlohmann::json sweep_rows = nlohmann::json::array();
    if (!(sweep.size() == 1 && sweep[0] == 0) && sweep_seeds > 0) {
      std::printf("\n%-6s %7s %9s %9s %9s %9s %9s\n", "fuses", "layouts", "inserted", "pass%",
                  "plan med", "plan max", "makespan");
    }
    for (int n : sweep) {
      if (n <= 0 || sweep_seeds <= 0) continue;
      std::vector<double> plan_s, makespan;
      int generated = 0, passed = 0, inserted = 0, maximum = 0;
      // 48 fuses and 16 stands crowd the tray: the generator gives up on some seeds.
      for (int k = 0; k < 10 * sweep_seeds && generated < sweep_seeds; ++k) {
        datasets::SceneOptions so;
        so.kind = datasets::LayoutKind::kRandom;
        so.seed = 20000 + 100 * n + k;
        so.counts = {{"fuse-14x51", n}, {"stand-3x14", (n + 2) / 3}};
        io::Scene scene;
        if (!datasets::GenerateScene(cell, so, &scene).success) continue;
        ++generated;
        maximum += ReachableMaximum(cell, scene, hw::kMinApproachHeight);
        const plan::VerifiedPlan v = plan::PlanAndVerify(space, scene);
        passed += v.verified && hw::Simulate(cell, scene, v.plan.program).ok();
        inserted += v.verified ? v.verification.report.parts_inserted : 0;
        plan_s.push_back(v.plan.planning_time);
        if (v.verified) makespan.push_back(v.plan.makespan);
      }
      const nlohmann::json row = {
          {"fuses", n},
          {"layouts", generated},
          {"inserted", inserted},
          {"reachable_maximum", maximum},
          {"written_passing_sim_pct", generated ? 100.0 * passed / generated : NAN},
          {"planning_s", {{"median", Percentile(plan_s, 0.5)}, {"max", Percentile(plan_s, 1.0)}}},
          {"makespan_s_median", Percentile(makespan, 0.5)}};
      std::printf("%-6d %7d %5d/%-3d %9.1f %8.3fs %8.3fs %8.1fs\n", n, generated, inserted, maximum,
                  row["written_passing_sim_pct"].get<double>(),
                  row["planning_s"]["median"].get<double>(), row["planning_s"]["max"].get<double>(),
                  row["makespan_s_median"].get<double>());
      sweep_rows.push_back(row);
    }
    result["planning_time_vs_parts"] = sweep_rows;
    io::WriteFileAtomic(out, result.dump(2) + "\n");
    std::cout << "wrote " << out << "\n";
  } catch (const std::exception& e) {
    std::cerr << "bodyspace-bench-plan: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
