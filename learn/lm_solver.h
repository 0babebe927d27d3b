#pragma once

#include <Eigen/Core>
#include <functional>
#include <string>
#include <vector>

#include "learn/lm_damping.h"
#include "learn/lm_problem.h"

namespace bodyspace::learn {

struct LmOptions {
  int max_epochs = 1000;        // linearisations (each followed by damping trials until a step)
  double time_budget_s = 0;     // s of wall time; 0 = unlimited
  double goal_mse = 0;          // stop when the training mean squared residual is <= this
  double min_gradient = 1e-10;  // stop when |gradient of the mean squared residual| <= this
  // Stop after this many consecutive epochs without a new best validation error (trainlm's
  // max_fail); 0 disables. The best-on-validation parameters are returned.
  int max_fail = 6;
  LmDampingOptions damping;
  // Marquardt (1963) scaling: damp with mu diag(J^T J) (clamped) instead of mu I, which makes
  // the step invariant to the parameters' scales.
  bool marquardt_scaling = true;
  double min_diagonal = 1e-6;  // clamp of diag(J^T J) in the Marquardt scaling
  double max_diagonal = 1e32;
  // Ridge penalty: minimise |e|^2 + l2_regularization |x|^2 (0 = off).
  double l2_regularization = 0;

  bool IsValid(std::string* error) const;
};

enum class LmStatus {
  kNotRun,
  kInvalidOptions,
  kMaxEpochs,
  kTimeBudget,
  kGoal,
  kMinGradient,
  kMuMax,
  kValidationStop,
  kNumericalFailure,  // non-finite error at the start
};
const char* ToString(LmStatus status);

struct LmEpochRecord {
  int epoch = 0;               // 1-based
  double train_mse = 0;        // mean squared residual after the epoch's step
  double validation_mse = -1;  // -1 without a validation problem
  double mu = 0;               // damping of the accepted step
  int trials = 0;              // damping trials this epoch (1 = first try accepted)
  double elapsed_s = 0;        // since the start of the run
  double linearize_s = 0;      // this epoch's share of LmSummary's timings
  double factorize_s = 0;
  double evaluate_s = 0;
};

struct LmSummary {
  LmStatus status = LmStatus::kNotRun;
  std::string message;
  int num_parameters = 0;
  int num_residuals = 0;
  int epochs = 0;
  int trials = 0;           // linear solves, accepted and rejected
  int rejected_trials = 0;  // of them
  double initial_mse = -1;
  double final_mse = -1;            // training, at the returned parameters
  double best_validation_mse = -1;  // at the returned parameters; -1 without validation
  int best_epoch = 0;               // epoch of the returned parameters (0 = the start)
  double linearize_s = 0;           // forming J^T J and J^T e
  double factorize_s = 0;           // Cholesky factorisations and solves
  double evaluate_s = 0;            // trial and validation errors
  double total_s = 0;
  std::vector<LmEpochRecord> history;

  bool IsSolutionUsable() const;
  double SecondsPerEpoch() const { return epochs > 0 ? total_s / epochs : 0; }
  std::string BriefReport() const;
  std::string FullReport() const;
};

// Called after each epoch (for progress display); returning false stops the run.
using LmCallback = std::function<bool(const LmEpochRecord&)>;

// Levenberg-Marquardt (Levenberg 1944, Marquardt 1963) on `problem` from *x. J^T J and J^T e are
// formed once per epoch; a rejected damping trial only re-factorises J^T J + mu D (Cholesky) and
// re-evaluates the error. With `validation` (may be null) the best-on-validation parameters are
// kept and returned (early stopping). *x holds the result.
LmSummary RunLm(const LmOptions& options, LmProblem* problem, LmProblem* validation,
                Eigen::VectorXd* x, const LmCallback& callback = nullptr);

}  // namespace bodyspace::learn
