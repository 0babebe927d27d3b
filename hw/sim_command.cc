#include <iostream>

#include "hw/sim_stage.h"
#include "io/error.h"
#include "io/stage.h"

// Exit status: 0 safe and correct; 3 the program is unsafe, incorrect or cannot run (one line on
// stderr names the first violation); 1 unreadable input or a failed write; 2 bad flags.
int main(int argc, char** argv) {
  using namespace bodyspace;
  hw::SimStageOptions o;
  bool no_figures = false, no_replay = false, verbose = false, ignore_digest = false;
  std::vector<std::string> slow;
  return io::StageMain(
      argc, argv, "sim", "execute a robot program on the true kinematics and check it",
      [&](CLI::App& app) -> std::function<int()> {
        app.add_option("--cell", o.cell_path, "cell file (default: the built-in reference cell)");
        app.add_option("--scene", o.scene_path, "scene file (bodyspace.scene/1)")
            ->required()
            ->transform(io::ArtifactInput());
        app.add_option("--program", o.program_path, "program file (bodyspace.program/1)")
            ->required()
            ->transform(io::ArtifactInput());
        app.add_option("--out", o.out_dir, "report directory to create")->required();
        app.add_flag("--overwrite", o.overwrite, "replace an existing report directory");
        app.add_option("--margin", o.sim.arm_arm_margin, "clearance between arms (m)")
            ->capture_default_str();
        app.add_option("--object-margin", o.sim.arm_object_margin,
                       "clearance between arms and objects (m)")
            ->capture_default_str();
        app.add_option("--table-margin", o.sim.arm_table_margin,
                       "clearance between arms and the table (m)")
            ->capture_default_str();
        app.add_option("--speed-limit", o.sim.speed_limit_fraction,
                       "fraction of the rated joint speeds a program may use, (0, 1]")
            ->capture_default_str();
        app.add_flag("--no-figures", no_figures, "do not write the PNG figures nor replay.html");
        app.add_flag("--no-replay", no_replay, "do not write replay.html (the execution in 3D)");
        app.add_option("--planned-on", o.planned_scene_path,
                       "scene the program was planned on (a detected one): the true --scene is "
                       "run under its object ids, matched by kind and position")
            ->transform(io::ArtifactInput());
        app.add_option("--match-distance", o.match_distance,
                       "largest distance of a true object from its planned-on match (m)")
            ->capture_default_str();
        app.add_flag("--ignore-scene-digest", ignore_digest,
                     "accept a program planned for another scene");
        app.add_option("--slow", slow,
                       "ARM=FACTOR: run ARM FACTOR times slower than planned, e.g. tx90l=2 "
                       "(the interlocks, not the timing, must keep the arms apart; repeatable)");
        app.add_flag("-v,--verbose", verbose, "print the full report");
        return [&]() {
          o.figures = !no_figures;
          o.replay = !no_replay;
          o.sim.check_scene_digest = !ignore_digest;
          for (const std::string& s : slow) {
            const std::size_t eq = s.find('=');
            double factor = 0.0;
            try {
              factor = eq == std::string::npos ? 0.0 : std::stod(s.substr(eq + 1));
            } catch (const std::exception&) {
            }
            if (eq == std::string::npos || !(factor > 0.0)) {
              throw Error("--slow " + s + ": expected ARM=FACTOR, e.g. tx90l=2");
            }
            o.sim.arm_time_scale[s.substr(0, eq)] = factor;
          }
          const hw::SimulationSummary summary = hw::RunSimStage(o);
          std::cout << (verbose ? summary.FullReport() : summary.BriefReport() + "\n") << "wrote "
                    << o.out_dir << "\n";
          if (summary.ok()) return 0;
          std::cerr << "bodyspace sim: " << io::SimVerdictName(summary.report.verdict) << ": "
                    << summary.message << "\n";
          return 3;
        };
      });
}
