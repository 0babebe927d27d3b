#include <iostream>
#include <string>

#include "io/stage.h"
#include "learn/body_stage.h"

int main(int argc, char** argv) {
  using namespace bodyspace;
  std::string model, log;
  bool json = false;
  return io::StageMain(
      argc, argv, "eval-body",
      "evaluate a body model on a babbling log: TCP RMSE, 95th percentile and maximum error",
      [&](CLI::App& app) -> std::function<int()> {
        app.add_option("--model", model, "body-model artifact directory (or body_model.txt)")
            ->required()
            ->transform(io::ArtifactInput());
        app.add_option("--log", log, "babble artifact directory or babble.csv")
            ->required()
            ->transform(io::ArtifactInput());
        app.add_flag("--json", json, "print one JSON object instead of a line of text");
        return [&]() {
          const learn::BodyEvaluation e = learn::RunEvalBodyStage(model, log);
          if (json) {
            std::cout << e.ToJson().dump() << "\n";
          } else {
            std::cout << "eval-body: " << e.BriefReport() << "\n";
          }
          return 0;
        };
      });
}
