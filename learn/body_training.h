#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "io/babble_log.h"
#include "learn/body_evaluation.h"
#include "learn/body_model.h"
#include "learn/lm_solver.h"

namespace bodyspace::learn {

// LM settings tuned for the body model (trainlm damping, Marquardt scaling, early stopping).
LmOptions DefaultBodyLmOptions();

struct TrainBodyOptions {
  std::vector<int> hidden = {32, 41};  // tanh units per hidden layer (the paper's 32 and 41)
  BodyOutputs outputs = BodyOutputs::kTcpAndFlange;
  // Shares of the log held out (random split by `seed`); the rest trains. The validation part
  // drives early stopping and the choice among restarts; the test part is only reported.
  double validation_fraction = 0.1;
  double test_fraction = 0.1;
  // Independent trainings from different initial weights; the best on validation is kept
  // (the paper ran 5; two keep the default run near half an hour per arm).
  int restarts = 2;
  std::uint64_t seed = 1;  // split and initial weights
  // Per restart: epochs, damping, stopping rules. lm.time_budget_s is ignored; see below.
  LmOptions lm = DefaultBodyLmOptions();
  // Wall time for the whole training, all restarts (s); 0 = unlimited. Each restart gets an
  // equal share of what is left when it starts. The default bounds the full-accuracy run (about
  // 650 epochs per restart at 1.4 s for 8,000 samples x 6 outputs on 2 cores); a demo passes a
  // shorter one.
  double time_budget_s = 1800;
  int threads = 0;            // 0 = every core
  int block_residuals = 512;  // rows of J per rank update
  bool show_progress = true;  // io::Progress on stderr

  bool IsValid(std::string* error) const;
};

enum class TrainBodyStatus { kNotRun, kInvalidOptions, kInvalidData, kSuccess };
const char* ToString(TrainBodyStatus status);

struct TrainBodyRestart {
  std::uint64_t seed = 0;  // of the initial weights
  LmSummary lm;
  double validation_rmse_mm = -1;  // TCP+flange point RMSE on the validation split (network)
};

struct TrainBodySummary {
  TrainBodyStatus status = TrainBodyStatus::kNotRun;
  std::string message;
  int samples = 0;
  int train_samples = 0;
  int validation_samples = 0;
  int test_samples = 0;
  int num_parameters = 0;
  int num_residuals = 0;  // of the training problem
  std::vector<TrainBodyRestart> restarts;
  int best_restart = -1;
  // TCP errors (Euclidean, mm) of the returned model on each split.
  PointErrorStats train, validation, test;
  PointErrorStats test_flange;       // samples == 0 without a flange output
  Eigen::VectorXd test_distances_m;  // TCP, per test sample
  double output_scale = 0;           // m per network output unit (for the curves)
  double total_s = 0;

  bool ok() const { return status == TrainBodyStatus::kSuccess; }
  const LmSummary* best_lm() const;
  int TotalEpochs() const;
  double SecondsPerEpoch() const;
  std::string BriefReport() const;
  std::string FullReport() const;
  // The metrics recorded in the model artifact's manifest.
  nlohmann::json MetricsJson() const;
};

// Trains a body model on joint angles q (inputs x N, rad) and target points targets
// (outputs x N, m; the first three rows are the TCP). Output names label the targets.
TrainBodySummary TrainBodyModel(const TrainBodyOptions& options, const Eigen::MatrixXd& q,
                                const Eigen::MatrixXd& targets,
                                const std::vector<std::string>& output_names,
                                const std::string& arm, BodyModel* model);

// Trains on a babbling log: TCP (and flange) positions from joint angles.
TrainBodySummary RunTrainBody(const TrainBodyOptions& options, const io::BabbleLog& log,
                              const std::string& arm, BodyModel* model);

}  // namespace bodyspace::learn
