#include <iostream>

#include "datasets/babble_stage.h"
#include "io/stage.h"

int main(int argc, char** argv) {
  using namespace bodyspace;
  datasets::BabbleStageOptions o;
  double cone_deg = 30.0;
  std::vector<double> min_xy, max_xy;
  std::string driver = "simulation";
  int port = 0, state_port = 0;
  return io::StageMain(
      argc, argv, "babble",
      "motor babbling of one arm (simulated, a real arm, or an imported log) -> babble artifact",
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
        app.add_option("--tracker-noise", o.babble.tracker.noise,
                       "tracker: sigma (m) of Gaussian noise per axis on the measured tool points")
            ->capture_default_str();
        app.add_option("--tracker-frame-shift", o.babble.tracker.frame_shift,
                       "tracker: sigma (m) of its registration error to the world frame")
            ->capture_default_str();
        app.add_option("--tracker-frame-turn", o.babble.tracker.frame_turn,
                       "tracker: sigma (rad) of its registration error's rotation, per axis")
            ->capture_default_str();
        app.add_option("--tracker-lost", o.babble.tracker.lost_share,
                       "tracker: share of samples it loses")
            ->capture_default_str();
        app.add_option("--encoder-resolution", o.babble.tracker.encoder_resolution,
                       "record joints quantised to this many rad per count (0: exact)")
            ->capture_default_str();
        app.add_option("--min-z", o.babble.volume.min_z,
                       "babbling volume bottom (m above the tray)")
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
        app.add_option("--out", o.out_dir,
                       "artifact directory to write (required but for --dry-run)");
        app.add_flag("--overwrite", o.overwrite, "replace an existing artifact");
        // A real arm behind its controller (notebooks_docs/real_arms.md).
        app.add_option("--driver", driver,
                       "who moves the arm: simulation, or simple-message (a "
                       "Staubli controller running the ROS-I VAL3 driver)")
            ->check(CLI::IsMember({"simulation", "simple-message"}))
            ->capture_default_str();
        app.add_option("--host", o.simple_message.host, "controller address (simple-message)");
        app.add_option("--port", port, "motion port (default 11000)");
        app.add_option("--state-port", state_port, "state port (default: motion port + 2)");
        app.add_option("--connect-timeout", o.simple_message.connect_timeout,
                       "s to connect to each port")
            ->capture_default_str();
        app.add_option("--reply-timeout", o.simple_message.reply_timeout,
                       "s the controller has to answer a trajectory point")
            ->capture_default_str();
        app.add_option("--state-timeout", o.simple_message.state_timeout,
                       "s without a joint state before the controller counts as lost")
            ->capture_default_str();
        app.add_flag("--feedback-time", o.simple_message.feedback_time,
                     "time the samples by JOINT_FEEDBACK's float time field instead of on receipt");
        app.add_option("--max-speed-override", o.real.max_speed_override,
                       "cap on --speed-override for a real arm")
            ->capture_default_str();
        app.add_option("--keep-out-margin", o.real.keep_out_margin,
                       "m between the links and the cell's keep-out boxes")
            ->capture_default_str();
        app.add_option("--other-arm-margin", o.real.other_arm_margin,
                       "m between the links and the other arms at home")
            ->capture_default_str();
        app.add_flag("--dry-run", o.dry_run,
                     "print the points a real run would send (planned from home); send nothing");
        app.add_option(
            "--tracker", o.tracker_csv,
            "external tracker CSV (t,x,y,z; UNIX-clock s, m) replacing the kinematic TCP");
        app.add_option("--tracker-max-gap", o.tracker_max_gap,
                       "s between the tracker samples around a log sample")
            ->capture_default_str();
        return [&]() {
          o.driver = driver == "simple-message" ? datasets::BabbleDriver::kSimpleMessage
                                                : datasets::BabbleDriver::kSimulation;
          if (port > 0) o.simple_message.motion_port = port;
          o.simple_message.state_port =
              state_port > 0 ? state_port : o.simple_message.motion_port + 2;
          o.babble.volume.cone = cone_deg * M_PI / 180.0;
          if (!min_xy.empty()) o.babble.volume.min_xy = Eigen::Vector2d(min_xy[0], min_xy[1]);
          if (!max_xy.empty()) o.babble.volume.max_xy = Eigen::Vector2d(max_xy[0], max_xy[1]);
          const auto summary = datasets::RunBabbleStage(o);
          if (o.dry_run) return summary.IsSuccess() ? 0 : 1;
          std::cout << summary.BriefReport() << "\n";
          if (!summary.IsSuccess()) {
            // The partial log is valid and kept; the run still failed.
            std::cerr << "bodyspace babble: error: " << summary.BriefReport() << "\n"
                      << "kept the " << summary.samples << " samples recorded in " << o.out_dir
                      << " (manifest metrics: complete = false)\n";
            return 1;
          }
          std::cout << "wrote " << o.out_dir << "\n";
          return 0;
        };
      });
}
