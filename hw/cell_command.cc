#include <iostream>

#include "hw/cell_stage.h"
#include "io/stage.h"

int main(int argc, char** argv) {
  using namespace bodyspace;
  hw::CellStageOptions o;
  std::string profile = "uncalibrated";
  bool no_compliance = false;
  return io::StageMain(
      argc, argv, "cell",
      "draw a cell's arms as built (--perturb) and report their error against the description",
      [&](CLI::App& app) -> std::function<int()> {
        app.add_option("--cell", o.cell_path, "cell file (default: the built-in reference cell)");
        app.add_flag(
            "--perturb", o.perturb,
            "draw every arm's deviations from its description and write the cell to --out");
        app.add_option("--profile", profile, "uncalibrated | calibrated | exact")
            ->capture_default_str();
        app.add_option("--seed", o.perturb_options.seed, "seed of the draw")->capture_default_str();
        app.add_flag("--no-compliance", no_compliance,
                     "rigid joints (no deflection under gravity)");
        app.add_option("--out", o.out_path, "cell file to write (with --perturb)");
        app.add_option("--samples", o.report_samples,
                       "tray configurations the error report is measured on")
            ->capture_default_str();
        app.add_flag("--overwrite", o.overwrite, "replace an existing cell file");
        app.add_option("--figures", o.figures_dir,
                       "draw each arm's collision meshes with their fitted capsules here");
        return [&]() {
          o.perturb_options.profile = hw::DeviationProfileFromString(profile);
          o.perturb_options.compliance = !no_compliance;
          const hw::CellStageSummary summary = hw::RunCellStage(o);
          std::cout << summary.FullReport();
          return 0;
        };
      });
}
