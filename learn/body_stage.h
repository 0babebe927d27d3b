#pragma once

#include <string>

#include "learn/body_evaluation.h"
#include "learn/body_training.h"

namespace bodyspace::learn {

// `bodyspace train-body`: a "babble" artifact in, a "body-model" artifact out (body_model.txt,
// training_curve.png, error_histogram.png, manifest.json with the metrics).
struct TrainBodyStageOptions {
  std::string log_dir;     // babble artifact directory (babble.csv + manifest.json)
  std::string out_dir;     // artifact directory to create
  bool overwrite = false;  // replace an existing artifact
  TrainBodyOptions train;

  bool IsValid(std::string* error) const;
};

// Throws Error on bad input (log, options) or when the artifact cannot be written.
TrainBodySummary RunTrainBodyStage(const TrainBodyStageOptions& options);

using io::ReadBabbleInput;

// `bodyspace eval-body`: a body model evaluated on any babbling log.
BodyEvaluation RunEvalBodyStage(const std::string& model_path, const std::string& log_path);

// The figures of the model artifact.
void SaveTrainingCurvePng(const TrainBodySummary& summary, const std::string& path);
void SaveErrorHistogramPng(const Eigen::VectorXd& distances_m, const std::string& title,
                           const std::string& path);

}  // namespace bodyspace::learn
