#include <iostream>

#include "hw/calibrate_stage.h"
#include "io/stage.h"

int main(int argc, char** argv) {
  using namespace bodyspace;
  hw::CalibrateStageOptions o;
  bool verbose = false;
  return io::StageMain(
      argc, argv, "calibrate",
      "classical kinematic calibration of an arm from a tracker-measured babbling log -> "
      "calibrated URDF",
      [&](CLI::App& app) -> std::function<int()> {
        app.add_option("--cell", o.cell_path, "cell file (default: the built-in reference cell)");
        app.add_option("--log", o.log_path, "babble artifact or babble.csv measured by a tracker")
            ->required()
            ->transform(io::ArtifactInput());
        app.add_option("--arm", o.arm, "arm of the log (default: the one its artifact names)");
        app.add_option("--out", o.out_dir, "calibration artifact to write")->required();
        app.add_option("--max-evaluations", o.calibration.max_evaluations,
                       "residual evaluations of the Levenberg-Marquardt")
            ->capture_default_str();
        app.add_option("--max-samples", o.calibration.max_samples, "log samples the fit uses")
            ->capture_default_str();
        app.add_flag("--overwrite", o.overwrite, "replace an existing artifact");
        app.add_flag("-v,--verbose", verbose, "list the identified and the dropped parameters");
        return [&]() {
          const hw::CalibrationSummary summary = hw::RunCalibrateStage(o);
          std::cout << (verbose ? summary.FullReport() : summary.BriefReport() + "\n") << "wrote "
                    << o.out_dir << "\n";
          return 0;
        };
      });
}
