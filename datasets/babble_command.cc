#include <iostream>

#include "datasets/babble_stage.h"
#include "io/stage.h"

int main(int argc, char** argv) {
  using namespace bodyspace;
  datasets::BabbleStageOptions o;
  double cone_deg = 30.0;
  std::vector<double> min_xy, max_xy;
  return io::StageMain(
      argc, argv, "babble",
      "motor babbling of one arm (simulated cell or an imported real log) -> babble artifact",
      [&](CLI::App& app) -> std::function<int()> {
        app.add_option("--cell", o.cell_path, "cell file (default: the built-in reference cell)");
        app.add_option("--arm", o.babble.arm, "arm to babble, by its name in the cell")->required();
        app.add_option("--samples", o.babble.samples, "kept samples to record")
            ->capture_default_str();
        app.add_option("--seed", o.babble.seed, "random seed")->capture_default_str();
        app.add_option("--rate", o.babble.sample_rate, "sampling rate (Hz)")->capture_default_str();
        app.add_option("--speed-override", o.babble.speed_override,
                       "fraction of the joint velocity limits")
            ->capture_default_str();
        app.add_option("--tracking-noise", o.babble.tracking_noise,
                       "sigma (m) of Gaussian noise on the recorded tool points")
            ->capture_default_str();
        app.add_option("--min-z", o.babble.volume.min_z, "babbling volume bottom (m above the tray)")
            ->capture_default_str();
        app.add_option("--max-z", o.babble.volume.max_z, "babbling volume top (m above the tray)")
            ->capture_default_str();
        app.add_option("--min-xy", min_xy, "babbling volume x, y minimum (m; default: the tray)")
            ->expected(2);
        app.add_option("--max-xy", max_xy, "babbling volume x, y maximum (m; default: the tray)")
            ->expected(2);
        app.add_option("--cone", cone_deg, "gripper axis cone around vertical (deg)")
            ->capture_default_str();
        app.add_option("--import", o.import_csv,
                       "validate and import a recorded log (babble.csv columns) instead");
        app.add_option("--out", o.out_dir, "artifact directory to write")->required();
        app.add_flag("--overwrite", o.overwrite, "replace an existing artifact");
        return [&]() {
          o.babble.volume.cone = cone_deg * M_PI / 180.0;
          if (!min_xy.empty()) o.babble.volume.min_xy = Eigen::Vector2d(min_xy[0], min_xy[1]);
          if (!max_xy.empty()) o.babble.volume.max_xy = Eigen::Vector2d(max_xy[0], max_xy[1]);
          const auto summary = datasets::RunBabbleStage(o);
          std::cout << summary.BriefReport() << "\n" << "wrote " << o.out_dir << "\n";
          return 0;
        };
      });
}
