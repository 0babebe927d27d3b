#include "learn/lm_solver.h"

#include <chrono>
#include <cmath>
#include <iomanip>
#include <limits>
#include <sstream>

#include "learn/blas.h"
#include "learn/lm_threads.h"

namespace bodyspace::learn {

namespace {

using Clock = std::chrono::steady_clock;

double Seconds(Clock::time_point since) {
  return std::chrono::duration<double>(Clock::now() - since).count();
}

}  // namespace

bool LmOptions::IsValid(std::string* error) const {
  std::ostringstream out;
  if (max_epochs < 0) {
    out << "LmOptions.max_epochs = " << max_epochs << ": must be >= 0";
  } else if (!(time_budget_s >= 0) || !std::isfinite(time_budget_s)) {
    out << "LmOptions.time_budget_s = " << time_budget_s << ": must be finite and >= 0";
  } else if (!(goal_mse >= 0)) {
    out << "LmOptions.goal_mse = " << goal_mse << ": must be >= 0";
  } else if (!(min_gradient >= 0)) {
    out << "LmOptions.min_gradient = " << min_gradient << ": must be >= 0";
  } else if (max_fail < 0) {
    out << "LmOptions.max_fail = " << max_fail << ": must be >= 0";
  } else if (!(min_diagonal > 0 && max_diagonal >= min_diagonal)) {
    out << "LmOptions.min_diagonal = " << min_diagonal << ", max_diagonal = " << max_diagonal
        << ": need 0 < min_diagonal <= max_diagonal";
  } else if (!(l2_regularization >= 0) || !std::isfinite(l2_regularization)) {
    out << "LmOptions.l2_regularization = " << l2_regularization << ": must be finite and >= 0";
  } else {
    return damping.IsValid(error);
  }
  if (error) *error = out.str();
  return false;
}

const char* ToString(LmStatus status) {
  switch (status) {
    case LmStatus::kNotRun:
      return "not-run";
    case LmStatus::kInvalidOptions:
      return "invalid-options";
    case LmStatus::kMaxEpochs:
      return "max-epochs";
    case LmStatus::kTimeBudget:
      return "time-budget";
    case LmStatus::kGoal:
      return "goal";
    case LmStatus::kMinGradient:
      return "min-gradient";
    case LmStatus::kMuMax:
      return "mu-max";
    case LmStatus::kValidationStop:
      return "validation-stop";
    case LmStatus::kNumericalFailure:
      return "numerical-failure";
  }
  return "unknown";
}

bool LmSummary::IsSolutionUsable() const {
  return status != LmStatus::kNotRun && status != LmStatus::kInvalidOptions &&
         status != LmStatus::kNumericalFailure;
}

std::string LmSummary::BriefReport() const {
  std::ostringstream out;
  out << "LM: " << ToString(status) << ", " << epochs << " epochs, " << trials << " trials, mse "
      << initial_mse << " -> " << final_mse;
  if (best_validation_mse >= 0) out << ", validation " << best_validation_mse;
  out << ", " << std::fixed << std::setprecision(3) << SecondsPerEpoch() << " s/epoch";
  return out.str();
}

std::string LmSummary::FullReport() const {
  std::ostringstream out;
  out << "Levenberg-Marquardt\n"
      << "  parameters        " << num_parameters << "\n"
      << "  residuals         " << num_residuals << "\n"
      << "  status            " << ToString(status) << (message.empty() ? "" : ": ") << message
      << "\n"
      << "  epochs            " << epochs << " (best at " << best_epoch << ")\n"
      << "  trials            " << trials << " (" << rejected_trials << " rejected)\n"
      << "  training mse      " << initial_mse << " -> " << final_mse << "\n";
  if (best_validation_mse >= 0) out << "  validation mse    " << best_validation_mse << "\n";
  out << std::fixed << std::setprecision(3) << "  time              " << total_s << " s ("
      << linearize_s << " linearize, " << factorize_s << " factorize, " << evaluate_s
      << " evaluate)\n"
      << "  per epoch         " << SecondsPerEpoch() << " s\n";
  return out.str();
}

LmSummary RunLm(const LmOptions& options, LmProblem* problem, LmProblem* validation,
                Eigen::VectorXd* x, const LmCallback& callback) {
  LmSummary summary;
  const Clock::time_point start = Clock::now();
  const ScopedEigenSingleThread eigen_single_thread;
  summary.num_parameters = problem->NumParameters();
  summary.num_residuals = problem->NumResiduals();
  std::string error;
  if (!options.IsValid(&error)) {
    summary.status = LmStatus::kInvalidOptions;
    summary.message = error;
    return summary;
  }
  const int n = problem->NumParameters();
  const double m = problem->NumResiduals();
  const double lambda = options.l2_regularization;
  const double val_m = validation ? validation->NumResiduals() : 1;
  // The objective: squared error plus the ridge term.
  auto objective = [&](const Eigen::VectorXd& p, double squared_error) {
    return squared_error + (lambda > 0 ? lambda * p.squaredNorm() : 0.0);
  };

  std::unique_ptr<LmDamping> damping = LmDamping::Create(options.damping);
  Eigen::MatrixXd jtj(n, n), a(n, n);
  Eigen::VectorXd jte(n), diagonal(n), step(n), trial(n);

  Clock::time_point t = Clock::now();
  double squared_error = problem->SquaredError(*x);
  summary.evaluate_s += Seconds(t);
  summary.initial_mse = summary.final_mse = squared_error / m;
  if (!std::isfinite(squared_error)) {
    summary.status = LmStatus::kNumericalFailure;
    summary.message = "the squared error at the start is not finite";
    summary.total_s = Seconds(start);
    return summary;
  }
  Eigen::VectorXd best = *x;
  if (validation) {
    t = Clock::now();
    summary.best_validation_mse = validation->SquaredError(*x) / val_m;
    summary.evaluate_s += Seconds(t);
  }
  int fails = 0;
  double epoch_s = 0;  // duration of the last epoch, to stop before overrunning the budget

  while (true) {
    if (summary.epochs >= options.max_epochs) {
      summary.status = LmStatus::kMaxEpochs;
      break;
    }
    if (options.goal_mse > 0 && squared_error / m <= options.goal_mse) {
      summary.status = LmStatus::kGoal;
      break;
    }
    if (options.time_budget_s > 0 && Seconds(start) + epoch_s > options.time_budget_s) {
      summary.status = LmStatus::kTimeBudget;
      break;
    }
    const Clock::time_point epoch_start = Clock::now();
    LmEpochRecord record;
    // Adds the time since t to the run's and the epoch's account.
    auto charge = [&t](double* run_total, double* epoch_total) {
      const double s = Seconds(t);
      *run_total += s;
      *epoch_total += s;
    };
    t = Clock::now();
    squared_error = problem->Linearize(*x, &jtj, &jte);
    charge(&summary.linearize_s, &record.linearize_s);
    if (lambda > 0) {
      jtj.diagonal().array() += lambda;
      jte += lambda * *x;
    }
    const double gradient = 2 * jte.norm() / m;
    if (gradient <= options.min_gradient) {
      summary.status = LmStatus::kMinGradient;
      break;
    }
    const double current = objective(*x, squared_error);
    if (options.marquardt_scaling) {
      diagonal = jtj.diagonal().cwiseMax(options.min_diagonal).cwiseMin(options.max_diagonal);
    } else {
      diagonal.setOnes();
    }
    bool accepted = false;
    double accepted_error = 0;
    int trials = 0;
    double mu = damping->mu();
    while (!accepted) {
      if (damping->Exhausted()) break;
      mu = damping->mu();
      ++trials;
      ++summary.trials;
      t = Clock::now();
      a.triangularView<Eigen::Lower>() = jtj;
      a.diagonal() += mu * diagonal;
      // Cholesky of the lower triangle in place (learn/blas.h: LAPACK's dpotrf from OpenBLAS
      // where available, Eigen's blocked LLT otherwise), then two triangular solves.
      const bool factorized = CholeskyLowerInPlace(n, a.data(), n);
      double rho = -std::numeric_limits<double>::infinity();
      double trial_error = 0;
      if (factorized) {
        step = -jte;
        CholeskySolveInPlace(n, a.data(), n, step.data());
        charge(&summary.factorize_s, &record.factorize_s);
        trial = *x + step;
        t = Clock::now();
        trial_error = problem->SquaredError(trial);
        charge(&summary.evaluate_s, &record.evaluate_s);
        // Predicted decrease of the quadratic model: h^T (mu D h - g) (Madsen et al. 2004).
        const double predicted = step.dot(mu * diagonal.cwiseProduct(step) - jte);
        const double actual = current - objective(trial, trial_error);
        if (std::isfinite(trial_error) && predicted > 0) rho = actual / predicted;
      } else {
        charge(&summary.factorize_s, &record.factorize_s);
      }
      accepted = damping->Update(rho);
      if (accepted) {
        accepted_error = trial_error;
      } else {
        ++summary.rejected_trials;
      }
    }
    if (!accepted) {
      summary.status = LmStatus::kMuMax;
      summary.message = "damping exceeded mu_max = " + std::to_string(options.damping.mu_max);
      break;
    }
    x->swap(trial);
    squared_error = accepted_error;
    ++summary.epochs;
    record.epoch = summary.epochs;
    record.mu = mu;
    record.trials = trials;
    record.train_mse = squared_error / m;
    bool improved = true;
    if (validation) {
      t = Clock::now();
      record.validation_mse = validation->SquaredError(*x) / val_m;
      charge(&summary.evaluate_s, &record.evaluate_s);
      improved = record.validation_mse < summary.best_validation_mse;
    }
    if (improved) {
      best = *x;
      summary.best_epoch = summary.epochs;
      summary.final_mse = record.train_mse;
      if (validation) summary.best_validation_mse = record.validation_mse;
      fails = 0;
    } else {
      ++fails;
    }
    record.elapsed_s = Seconds(start);
    summary.history.push_back(record);
    epoch_s = Seconds(epoch_start);
    if (callback && !callback(record)) {
      summary.status = LmStatus::kTimeBudget;
      summary.message = "stopped by the caller";
      break;
    }
    if (validation && options.max_fail > 0 && fails >= options.max_fail) {
      summary.status = LmStatus::kValidationStop;
      summary.message = std::to_string(fails) + " epochs without a better validation error";
      break;
    }
  }
  *x = best;
  summary.total_s = Seconds(start);
  return summary;
}

}  // namespace bodyspace::learn
