#include <iostream>
#include <string>

#include "io/error.h"
#include "io/stage.h"
#include "learn/space_stage.h"

int main(int argc, char** argv) {
  using namespace bodyspace;
  learn::TrainSpaceStageOptions o;
  std::string strategy = learn::ToString(o.train.gng.strategy);
  std::string edge_rule = learn::ToString(o.train.gng.paper.edge_rule);
  std::string order = learn::ToString(o.train.order);
  bool no_figures = false;
  bool full_report = false;
  return io::StageMain(
      argc, argv, "train-space",
      "learn an arm's peripersonal space map (growing neural gas) from its babbling points",
      [&](CLI::App& app) -> std::function<int()> {
        app.add_option("--cloud", o.cloud_path,
                       "TCP points in time order: a PCD file or a babble artifact directory")
            ->required()
            ->transform(io::ArtifactInput());
        app.add_option("--out", o.out_dir, "space-map artifact directory to write")->required();
        app.add_option("--strategy", strategy, "growth rule: paper or fritzke")
            ->capture_default_str();
        app.add_option("--max-height", o.train.max_height,
                       "keep points up to this height above the tray (m)")
            ->capture_default_str();
        app.add_option("--seed", o.train.gng.seed, "seed of the initial neurons and hold-out")
            ->capture_default_str();
        app.add_option("--sigma-e", o.train.gng.paper.sigma_e,
                       "paper strategy: width of the error kernel (m); 0: from the babbled volume")
            ->capture_default_str();
        app.add_option("--edge-rule", edge_rule,
                       "paper strategy: best-and-second, successive-winners or both")
            ->capture_default_str();
        app.add_option("--max-neurons", o.train.gng.fritzke.max_neurons,
                       "fritzke strategy: size at which insertion stops")
            ->capture_default_str();
        app.add_option("--lambda", o.train.gng.fritzke.lambda,
                       "fritzke strategy: signals between insertions")
            ->capture_default_str();
        app.add_option("--order", order, "signal order: auto, time or shuffled")
            ->capture_default_str();
        app.add_option("--interpolation-step", o.train.interpolation_step,
                       "signals along each movement every this many m (0: samples only)")
            ->capture_default_str();
        app.add_option("--holdout-fraction", o.train.holdout_fraction,
                       "share of the points held out to measure coverage")
            ->capture_default_str();
        app.add_option("--max-epochs", o.train.max_epochs, "most passes over the points")
            ->capture_default_str();
        app.add_option("--arm", o.arm, "arm of the points (default: the babble artifact's)");
        app.add_option("--cell", o.cell_path, "cell file placing the arm (default: reference)");
        app.add_option("--overlay", o.overlay_map,
                       "another arm's space-map artifact: adds the shared-workspace and reward "
                       "figures")
            ->transform(io::ArtifactInput());
        app.add_flag("--no-figures", no_figures, "skip the PNG figures");
        app.add_flag("--overwrite", o.overwrite, "replace an existing artifact");
        app.add_flag("--full-report", full_report, "print the full training report");
        return [&]() {
          if (!learn::ParseGngStrategy(strategy, &o.train.gng.strategy)) {
            throw Error("--strategy: \"" + strategy + "\" is not paper or fritzke");
          }
          if (!learn::ParseGngEdgeRule(edge_rule, &o.train.gng.paper.edge_rule)) {
            throw Error("--edge-rule: \"" + edge_rule +
                        "\" is not best-and-second, successive-winners or both");
          }
          if (!learn::ParseSignalOrder(order, &o.train.order)) {
            throw Error("--order: \"" + order + "\" is not auto, time or shuffled");
          }
          o.figures = !no_figures;
          const learn::SpaceTrainingSummary summary = learn::RunTrainSpaceStage(o);
          std::cout << (full_report ? summary.FullReport() : summary.BriefReport() + "\n")
                    << "wrote " << o.out_dir << "\n";
          return 0;
        };
      });
}
