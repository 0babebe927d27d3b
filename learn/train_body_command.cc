#include <iostream>
#include <string>

#include "io/error.h"
#include "io/stage.h"
#include "learn/body_stage.h"

int main(int argc, char** argv) {
  using namespace bodyspace;
  learn::TrainBodyStageOptions o;
  std::string outputs = learn::ToString(o.train.outputs);
  std::string damping = learn::ToString(o.train.lm.damping.kind);
  bool no_marquardt = false;
  bool full_report = false;
  return io::StageMain(
      argc, argv, "train-body",
      "learn an arm's body model (MLP + Levenberg-Marquardt) from a babble artifact",
      [&](CLI::App& app) -> std::function<int()> {
        app.add_option("--log", o.log_dir, "babble artifact directory")
            ->required()
            ->transform(io::ArtifactInput());
        app.add_option("--out", o.out_dir, "body-model artifact directory to write")->required();
        app.add_option("--epochs", o.train.lm.max_epochs, "maximum LM epochs per restart")
            ->capture_default_str();
        app.add_option("--restarts", o.train.restarts,
                       "trainings from different initial weights; the best on validation is kept")
            ->capture_default_str();
        app.add_option("--seed", o.train.seed, "seed of the data split and initial weights")
            ->capture_default_str();
        app.add_option("--outputs", outputs, "predicted points: tcp or tcp+flange")
            ->capture_default_str();
        app.add_option("--time-budget", o.train.time_budget_s,
                       "wall time for all restarts (s); 0 = unlimited")
            ->capture_default_str();
        app.add_option("--threads", o.train.threads, "worker threads; 0 = every core")
            ->capture_default_str();
        app.add_option("--hidden", o.train.hidden, "tanh units per hidden layer")
            ->capture_default_str();
        app.add_option("--max-fail", o.train.lm.max_fail,
                       "epochs without a better validation error before stopping; 0 = never")
            ->capture_default_str();
        app.add_option("--damping", damping, "damping update: trainlm or nielsen")
            ->capture_default_str();
        app.add_flag("--no-marquardt-scaling", no_marquardt, "damp with mu I, not mu diag(J^T J)");
        app.add_option("--l2", o.train.lm.l2_regularization, "ridge penalty on the weights")
            ->capture_default_str();
        app.add_option("--validation-fraction", o.train.validation_fraction,
                       "share of the log held out for early stopping")
            ->capture_default_str();
        app.add_option("--test-fraction", o.train.test_fraction,
                       "share of the log held out for the reported test error")
            ->capture_default_str();
        app.add_flag("--overwrite", o.overwrite, "replace an existing artifact");
        app.add_flag("--full-report", full_report, "print the full training report");
        return [&]() {
          if (!learn::ParseBodyOutputs(outputs, &o.train.outputs)) {
            throw Error("--outputs: '" + outputs + "' is not tcp or tcp+flange");
          }
          if (!learn::ParseLmDampingKind(damping, &o.train.lm.damping.kind)) {
            throw Error("--damping: '" + damping + "' is not trainlm or nielsen");
          }
          o.train.lm.marquardt_scaling = !no_marquardt;
          const learn::TrainBodySummary summary = learn::RunTrainBodyStage(o);
          if (full_report) std::cout << summary.FullReport();
          std::cout << summary.BriefReport() << "\nwrote " << o.out_dir << "\n";
          return 0;
        };
      });
}
