#include <iostream>
#include <sstream>

#include "datasets/scene_generator.h"
#include "io/stage.h"
#include "plan/plan_bench.h"

// `bodyspace bench plan`: the planner benchmark (neural, engineered, exact on the
// same scenes). Exit status: 0 written; 1 unreadable input or a failed write; 2 bad flags.
int main(int argc, char** argv) {
  using namespace bodyspace;
  plan::PlanBenchOptions o;
  std::string kinds = "all";
  bool no_figures = false, no_exact = false, no_field = false, no_own_optimum = false;
  std::string scenes = "detected";
  std::string hand_over = "least-activity";
  std::string engineered_kinematics = "exact";
  std::vector<std::string> calibrations;
  return io::StageMain(
      argc, argv, "bench",
      "benchmarks: 'plan' runs the neural, engineered and exact planners on the same scenes",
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
        return [&]() {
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
