#include <iostream>

#include "io/deploy.h"
#include "io/stage.h"

int main(int argc, char** argv) {
  using namespace bodyspace;
  io::DeployOptions o;
  double speed_percent = 0.0;
  CLI::Option* speed = nullptr;  // outlives the setup: the run function reads it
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
        speed = app.add_option("--speed-percent", speed_percent,
                               "mdesc speed in % (default: the plan's speed override)");
        app.add_flag("--overwrite", o.overwrite, "replace an existing application folder");
        return [&]() {
          if (speed->count() > 0) o.speed_percent = speed_percent;
          const io::DeploySummary s = io::RunDeploy(o);
          std::cout << s.BriefReport() << "\n\n" << s.TransferSteps();
          return 0;
        };
      });
}
