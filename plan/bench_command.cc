#include <filesystem>
#include <iostream>
#include <sstream>
#include <stdexcept>

#include "datasets/scene_generator.h"
#include "io/json_fields.h"
#include "io/stage.h"
#include "plan/plan_bench.h"

// `bodyspace bench plan`: the planner benchmark (neural, engineered, exact on the
// same scenes), whole or one shard of its layouts; `bench merge`: shards into the whole bench;
// `bench compare`: two benches' results beyond timing. Exit status: 0 written (compare: the
// same); 1 unreadable input, a failed write (compare: they differ); 2 bad flags or shards that
// do not make one bench.
int main(int argc, char** argv) {
  using namespace bodyspace;
  plan::PlanBenchOptions o;
  std::string kinds = "all";
  bool no_figures = false, no_exact = false, no_field = false, no_own_optimum = false;
  std::string scenes = "detected";
  std::string hand_over = "least-activity";
  std::string engineered_kinematics = "exact";
  std::vector<std::string> calibrations;
  std::string shard;
  plan::PlanBenchMergeOptions merge_options;
  std::vector<std::string> compared;
  return io::StageMain(
      argc, argv, "bench",
      "benchmarks: 'plan' runs the neural, engineered and exact planners on the same scenes "
      "(whole or a shard; 'merge' joins shards, 'compare' checks two runs agree)",
      [&](CLI::App& app) -> std::function<int()> {
        app.require_subcommand(1);
        CLI::App* plan = app.add_subcommand(
            "plan", "neural vs engineered vs exact on every layout kind and seed");
        plan->fallthrough();  // --store and the other common flags after the subcommand
        plan->add_option("--kinds", kinds,
                         "comma-separated layout kinds, or 'all' (structured, scattered, "
                         "redundant, cooperation, two-types)")
            ->capture_default_str();
        plan->add_option("--seeds", o.seeds, "seeds per kind")->capture_default_str();
        plan->add_option("--first-seed", o.first_seed, "first seed")->capture_default_str();
        plan->add_option("--models", o.models_dir,
                         "MODELS_DIR with <arm>/body and <arm>/space (without: no neural runs)");
        plan->add_option("--cell", o.cell_path, "cell file (default: the built-in reference cell)");
        plan->add_option("--out", o.out_dir, "bench directory to create")->required();
        plan->add_flag("--overwrite", o.overwrite, "replace an existing bench directory");
        plan->add_option("--exact-time-limit", o.exact.time_limit,
                         "seconds of branch and bound per scene before it reports a timeout")
            ->capture_default_str();
        plan->add_option("--exact-max-parts", o.exact.max_parts,
                         "largest layout (fuses) the exact reference is run on")
            ->capture_default_str();
        plan->add_flag("--no-exact", no_exact, "do not run the exact reference");
        plan->add_flag("--learnt-reward", o.learnt_reward,
                       "also plan with the learnt reward fields of MODELS_DIR/<arm>/reward "
                       "(strategy 'learnt', from `bodyspace learn-reward`) against the default");
        plan->add_option("--scenes", scenes,
                         "detected: plan on the scene perceived from a simulated camera frame "
                         "and judge on the true layout; true: plan on the true layout")
            ->check(CLI::IsMember({"detected", "true"}))
            ->capture_default_str();
        plan->add_option("--detection-margin", o.detection_margin,
                         "m added to the simulator's object margins when verifying on a "
                         "detected scene, for objects without their own pose bound")
            ->capture_default_str();
        plan->add_option("--frames", o.frames,
                         "detected scenes: depth frames rendered per layout and fused")
            ->capture_default_str();
        plan->add_option("--engineered-kinematics", engineered_kinematics,
                         "what the engineered and exact rows solve on: exact (the simulated arms "
                         "as built, the reference), nominal (the descriptions) or calibrated "
                         "(with --calibration ARM=DIR)")
            ->check(CLI::IsMember({"nominal", "calibrated", "exact"}))
            ->capture_default_str();
        plan->add_option("--calibration", calibrations,
                         "ARM=DIR: an arm's calibration artifact, for calibrated kinematics");
        plan->add_flag("--no-figures", no_figures, "do not write the box plots");
        plan->add_flag("--no-field", no_field,
                       "do not also run the neural planner with the paper's assignment by reward "
                       "field alone (strategy 'field', the look-ahead's baseline)");
        plan->add_option("--hand-over", hand_over,
                         "where the neural planners put a relocated part down: aim-line (near "
                         "the way from the part to its hole) or least-activity (the paper's "
                         "least activated neuron of the shared region)")
            ->check(CLI::IsMember({"aim-line", "least-activity"}))
            ->capture_default_str();
        plan->add_flag("--no-own-optimum", no_own_optimum,
                       "do not search the look-ahead's model for its optimum (the cell's own)");
        plan->add_option("--scaling", o.scaling_fuses,
                         "FUSES,...: also time planning on random layouts of this many fuses")
            ->delimiter(',');
        plan->add_option("--scaling-seeds", o.scaling_seeds, "layouts per --scaling size")
            ->capture_default_str();
        plan->add_option("--shard", shard,
                         "I/N: only shard I of N (1-based) of the layouts, every N-th from the "
                         "I-th; `bench merge` joins the N shards into the whole bench");
        CLI::App* merge = app.add_subcommand(
            "merge", "the shards of one bench (bench plan --shard I/N) into the whole bench");
        merge->fallthrough();
        merge->add_option("SHARD", merge_options.shard_dirs, "shard directories, every I once")
            ->required();
        merge->add_option("--out", merge_options.out_dir, "bench directory to create")->required();
        merge->add_flag("--overwrite", merge_options.overwrite,
                        "replace an existing bench directory");
        merge->add_flag("--no-figures", no_figures, "do not write the box plots");
        CLI::App* compare = app.add_subcommand(
            "compare", "two benches' results.json, timings apart, digit for digit; exit 1 if not");
        compare->fallthrough();
        compare->add_option("BENCH", compared, "two bench directories")->required()->expected(2);
        return [&, merge, compare]() {
          if (merge->parsed()) {
            merge_options.figures = !no_figures;
            const plan::PlanBenchSummary s = plan::MergePlanBench(merge_options);
            if (s.status != plan::PlanBenchStatus::kSuccess) {
              std::cerr << "bodyspace bench merge: " << s.message << "\n";
              return 2;
            }
            std::cout << s.BriefReport() << "\n"
                      << s.FullReport() << "wrote " << merge_options.out_dir << "\n";
            return 0;
          }
          if (compare->parsed()) {
            auto results = [](const std::string& dir) {
              return io::ReadJsonFile((std::filesystem::path(dir) / "results.json").string());
            };
            const nlohmann::json a = results(compared[0]), b = results(compared[1]);
            const std::vector<std::string> diff = plan::CompareBenchResults(a, b);
            for (std::size_t i = 0; i < diff.size() && i < 20; ++i) std::cout << diff[i] << "\n";
            if (!diff.empty()) {
              std::cout << diff.size() << " value(s) differ between " << compared[0] << " and "
                        << compared[1] << "\n";
              return 1;
            }
            std::cout << "the same to the last digit (timings apart): " << a["runs"].size()
                      << " runs of " << compared[0] << " and " << compared[1] << "\n";
            return 0;
          }
          if (!shard.empty()) {
            const std::size_t slash = shard.find('/');
            try {
              if (slash == std::string::npos) throw std::invalid_argument(shard);
              std::size_t used = 0;
              o.shard_index = std::stoi(shard.substr(0, slash), &used);
              if (used != slash) throw std::invalid_argument(shard);
              o.shard_count = std::stoi(shard.substr(slash + 1), &used);
              if (used != shard.size() - slash - 1) throw std::invalid_argument(shard);
            } catch (const std::exception&) {
              std::cerr << "bodyspace bench plan: --shard: expected I/N (e.g. 3/10), got '" << shard
                        << "'\n";
              return 2;
            }
            if (o.shard_index < 1) {
              std::cerr << "bodyspace bench plan: --shard: I must be >= 1, got " << shard << "\n";
              return 2;
            }
          }
          o.figures = !no_figures;
          o.engineered.planner.cell.kinematics =
              plan::EngineeredKinematicsFromString(engineered_kinematics);
          o.engineered.planner.cell.calibrated_urdfs =
              plan::CalibratedUrdfsFromArguments(calibrations);
          o.exact.cell.kinematics = o.engineered.planner.cell.kinematics;
          o.exact.cell.calibrated_urdfs = o.engineered.planner.cell.calibrated_urdfs;
          o.run_exact = !no_exact;
          o.field_too = !no_field;
          o.own_optimum = !no_own_optimum;
          o.neural.planner.hand_over = plan::HandOverFromString(hand_over);
          o.detected_scenes = scenes == "detected";
          if (kinds != "all") {
            o.kinds.clear();
            std::stringstream list(kinds);
            for (std::string k; std::getline(list, k, ',');) {
              o.kinds.push_back(datasets::LayoutKindFromString(k));
            }
          }
          const plan::PlanBenchSummary s = plan::RunPlanBench(o);
          if (s.status != plan::PlanBenchStatus::kSuccess) {
            std::cerr << "bodyspace bench plan: " << s.message << "\n";
            return 2;
          }
          std::cout << s.BriefReport() << "\n" << s.FullReport() << "wrote " << o.out_dir << "\n";
          return 0;
        };
      });
}
