#include <iostream>

#include "hw/deploy.h"
#include "io/error.h"
#include "io/stage.h"

int main(int argc, char** argv) {
  using namespace bodyspace;
  hw::DeployOptions o;
  double speed_percent = 0.0;
  std::string gripper, part_present, step_outputs;
  std::vector<std::string> peers;
  // Outlive the setup: the run function reads them.
  CLI::Option* speed = nullptr;
  CLI::Option* gripper_flag = nullptr;
  CLI::Option* part_flag = nullptr;
  CLI::Option* steps_flag = nullptr;
  return io::StageMain(
      argc, argv, "deploy",
      "lay out one arm's VAL3 application from a plan as a controller's usr/usrapp/ holds it",
      [&](CLI::App& app) -> std::function<int()> {
        app.add_option("--plan", o.plan_dir, "plan artifact directory")
            ->required()
            ->transform(io::ArtifactInput());
        app.add_option("--arm", o.arm, "arm whose application to lay out")->required();
        app.add_option("--to", o.to_dir, "directory standing for usr/usrapp/ (gets <App>/)")
            ->required();
        app.add_option("--cell", o.cell_path,
                       "cell file (default: the plan's cell input, else the reference cell)");
        speed = app.add_option("--speed-percent", speed_percent,
                               "mdesc speed in % (default: the plan's speed override)");
        gripper_flag = app.add_option("--gripper-output", gripper,
                                      "the gripper valve's output, e.g. BasicIO-1\\%Q0 "
                                      "(default: the cell file's controller_io)");
        part_flag = app.add_option("--part-present-input", part_present,
                                   "the part-present sensor's input, e.g. BasicIO-1\\%I0");
        steps_flag = app.add_option("--step-outputs", step_outputs,
                                    "BOARD:FIRST of the 16 step-counter outputs, e.g. BasicIO-2:0");
        app.add_option("--peer-inputs", peers,
                       "ARM=BOARD:FIRST: where ARM's step counter comes in (repeatable)");
        app.add_flag("--overwrite", o.overwrite, "replace an existing application folder");
        return [&]() {
          if (speed->count() > 0) o.speed_percent = speed_percent;
          if (gripper_flag->count() > 0) o.gripper_output = gripper;
          if (part_flag->count() > 0) o.part_present_input = part_present;
          if (steps_flag->count() > 0) {
            o.step_outputs = io::ParseIoBlock(step_outputs);
            if (!o.step_outputs) {
              throw Error("--step-outputs " + step_outputs + ": expected BOARD:FIRST");
            }
          }
          for (const std::string& p : peers) {
            const std::size_t eq = p.find('=');
            const auto block =
                eq == std::string::npos ? std::nullopt : io::ParseIoBlock(p.substr(eq + 1));
            if (!block) throw Error("--peer-inputs " + p + ": expected ARM=BOARD:FIRST");
            o.peer_inputs[p.substr(0, eq)] = *block;
          }
          const hw::DeploySummary s = hw::RunDeploy(o);
          std::cout << s.BriefReport() << "\n\n" << s.TransferSteps();
          return 0;
        };
      });
}
