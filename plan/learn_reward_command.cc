#include <iostream>

#include "io/stage.h"
#include "plan/learn_reward_stage.h"

// Exit status: 0 every arm's field was learnt and written; 1 unreadable models, an existing
// artifact (without --overwrite) or a failed write; 2 bad flags.
int main(int argc, char** argv) {
  using namespace bodyspace;
  plan::LearnRewardStageOptions o;
  std::vector<std::string> kinds = {"scattered", "redundant"};
  bool no_figures = false, verbose = false;
  return io::StageMain(
      argc, argv, "learn-reward",
      "learn every arm's reward field from simulated assembly episodes, write <arm>/reward",
      [&](CLI::App& app) -> std::function<int()> {
        app.add_option("--cell", o.cell_path, "cell file (default: the built-in reference cell)");
        app.add_option("--models", o.models_dir, "MODELS_DIR with <arm>/body and <arm>/space")
            ->required();
        app.add_option("--out", o.out_dir,
                       "MODELS_DIR to receive <arm>/reward (default: the --models directory)");
        app.add_flag("--overwrite", o.overwrite, "replace existing <arm>/reward artifacts");
        app.add_option("--episodes", o.learning.episodes, "assembly episodes to learn from")
            ->capture_default_str();
        app.add_option("--kinds", kinds,
                       "layout kinds of the episodes, in turn (structured, scattered, redundant, "
                       "cooperation, two-types)")
            ->delimiter(',')
            ->capture_default_str();
        app.add_option("--first-seed", o.learning.first_seed,
                       "layout seed of the first episode (bench plan uses 1, 2, ...: keep clear)")
            ->capture_default_str();
        app.add_option("--layouts", o.learning.layouts,
                       "distinct layouts visited in turn (0: a new one every episode)")
            ->capture_default_str();
        app.add_option("--seed", o.learning.learning.seed, "seed of the learner's exploration")
            ->capture_default_str();
        app.add_option("--exploration", o.learning.learning.exploration,
                       "standard deviation of the log-reward perturbation")
            ->capture_default_str();
        app.add_option("--learning-rate", o.learning.learning.learning_rate,
                       "log-reward step per unit advantage")
            ->capture_default_str();
        app.add_flag("--no-figures", no_figures, "do not write the PNG figures");
        app.add_flag("-v,--verbose", verbose, "print the learning curve in windows");
        return [&]() {
          o.figures = !no_figures;
          o.learning.kinds.clear();
          for (const std::string& k : kinds)
            o.learning.kinds.push_back(datasets::LayoutKindFromString(k));
          const plan::RewardLearningResult r = plan::RunLearnRewardStage(o);
          std::cout << (verbose ? r.FullReport() : r.BriefReport() + "\n");
          std::cout << "wrote " << (o.out_dir.empty() ? o.models_dir : o.out_dir)
                    << "/<arm>/reward\n";
          return 0;
        };
      });
}
