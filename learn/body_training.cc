#include "learn/body_training.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iomanip>
#include <limits>
#include <memory>
#include <sstream>

#include "io/progress.h"
#include "learn/lm_threads.h"
#include "learn/mlp_least_squares.h"

namespace bodyspace::learn {

namespace {

using Clock = std::chrono::steady_clock;

double Seconds(Clock::time_point since) {
  return std::chrono::duration<double>(Clock::now() - since).count();
}

// SplitMix64 (Steele et al. 2014): decorrelated seeds for restarts from one user seed.
std::uint64_t MixSeed(std::uint64_t seed, std::uint64_t stream) {
  std::uint64_t z = seed + 0x9e3779b97f4a7c15ULL * (stream + 1);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

// Fisher-Yates with a fixed generator and reduction, so the split is the same on every
// standard library.
std::vector<int> Permutation(int n, std::uint64_t seed) {
  std::vector<int> p(n);
  for (int i = 0; i < n; ++i) p[i] = i;
  std::uint64_t state = MixSeed(seed, 0x5eed);
  for (int i = n - 1; i > 0; --i) {
    state = MixSeed(state, static_cast<std::uint64_t>(i));
    std::swap(p[i], p[static_cast<int>(state % static_cast<std::uint64_t>(i + 1))]);
  }
  return p;
}

Eigen::MatrixXd Columns(const Eigen::MatrixXd& m, const std::vector<int>& index, int begin,
                        int end) {
  Eigen::MatrixXd out(m.rows(), end - begin);
  for (int i = begin; i < end; ++i) out.col(i - begin) = m.col(index[i]);
  return out;
}

std::string Mm(double v) {
  std::ostringstream out;
  out << std::fixed << std::setprecision(v < 10 ? 3 : 1) << v;
  return out.str();
}

}  // namespace

LmOptions DefaultBodyLmOptions() {
  LmOptions lm;
  lm.max_epochs = 1000;
  lm.max_fail = 25;
  lm.marquardt_scaling = true;
  lm.min_gradient = 1e-12;
  return lm;
}

bool TrainBodyOptions::IsValid(std::string* error) const {
  std::ostringstream out;
  MlpShape shape;
  shape.hidden = hidden;
  if (!shape.IsValid(error)) return false;
  if (!(validation_fraction >= 0 && validation_fraction < 1)) {
    out << "TrainBodyOptions.validation_fraction = " << validation_fraction
        << ": must be in [0, 1)";
  } else if (!(test_fraction >= 0 && test_fraction < 1)) {
    out << "TrainBodyOptions.test_fraction = " << test_fraction << ": must be in [0, 1)";
  } else if (!(validation_fraction + test_fraction < 0.9)) {
    out << "TrainBodyOptions.validation_fraction + test_fraction = "
        << validation_fraction + test_fraction << ": must leave at least 10 % for training";
  } else if (restarts < 1) {
    out << "TrainBodyOptions.restarts = " << restarts << ": must be >= 1";
  } else if (!(time_budget_s >= 0) || !std::isfinite(time_budget_s)) {
    out << "TrainBodyOptions.time_budget_s = " << time_budget_s << ": must be finite and >= 0";
  } else if (threads < 0) {
    out << "TrainBodyOptions.threads = " << threads << ": must be >= 0";
  } else if (block_residuals < 1) {
    out << "TrainBodyOptions.block_residuals = " << block_residuals << ": must be >= 1";
  } else {
    return lm.IsValid(error);
  }
  if (error) *error = out.str();
  return false;
}

const char* ToString(TrainBodyStatus status) {
  switch (status) {
    case TrainBodyStatus::kNotRun:
      return "not-run";
    case TrainBodyStatus::kInvalidOptions:
      return "invalid-options";
    case TrainBodyStatus::kInvalidData:
      return "invalid-data";
    case TrainBodyStatus::kSuccess:
      return "success";
  }
  return "unknown";
}

const LmSummary* TrainBodySummary::best_lm() const {
  if (best_restart < 0 || best_restart >= static_cast<int>(restarts.size())) return nullptr;
  return &restarts[best_restart].lm;
}

int TrainBodySummary::TotalEpochs() const {
  int n = 0;
  for (const TrainBodyRestart& r : restarts) n += r.lm.epochs;
  return n;
}

double TrainBodySummary::SecondsPerEpoch() const {
  double s = 0;
  for (const TrainBodyRestart& r : restarts) s += r.lm.total_s;
  const int epochs = TotalEpochs();
  return epochs > 0 ? s / epochs : 0;
}

std::string TrainBodySummary::BriefReport() const {
  std::ostringstream out;
  out << "train-body: " << ToString(status);
  if (!ok()) return out.str() + ": " + message;
  const LmSummary* lm = best_lm();
  out << ", test TCP rmse " << Mm(test.rmse_mm) << " mm (p99 " << Mm(test.p99_mm) << ", max "
      << Mm(test.max_mm) << "), " << restarts.size() << " restarts, best " << best_restart + 1
      << " stopped on " << (lm ? ToString(lm->status) : "-") << " after " << (lm ? lm->epochs : 0)
      << " epochs, " << std::fixed << std::setprecision(3) << SecondsPerEpoch() << " s/epoch, "
      << std::setprecision(1) << total_s << " s";
  return out.str();
}

std::string TrainBodySummary::FullReport() const {
  std::ostringstream out;
  out << "Body model training: " << ToString(status) << (message.empty() ? "" : ": ") << message
      << "\n"
      << "  samples           " << samples << " (train " << train_samples << ", validation "
      << validation_samples << ", test " << test_samples << ")\n"
      << "  parameters        " << num_parameters << ", residuals " << num_residuals << "\n";
  for (size_t r = 0; r < restarts.size(); ++r) {
    const TrainBodyRestart& rs = restarts[r];
    out << "  restart " << r + 1 << (static_cast<int>(r) == best_restart ? " (best)" : "")
        << "     seed " << rs.seed << ", " << rs.lm.BriefReport() << ", validation "
        << Mm(rs.validation_rmse_mm) << " mm\n";
  }
  out << "  TCP train         " << train.BriefReport() << "\n"
      << "  TCP validation    " << validation.BriefReport() << "\n"
      << "  TCP test          " << test.BriefReport() << "\n";
  if (test_flange.samples > 0) out << "  flange test       " << test_flange.BriefReport() << "\n";
  out << std::fixed << std::setprecision(3) << "  time              " << total_s << " s, "
      << SecondsPerEpoch() << " s per epoch\n";
  if (const LmSummary* lm = best_lm()) out << lm->FullReport();
  return out.str();
}

nlohmann::json TrainBodySummary::MetricsJson() const {
  nlohmann::json j;
  j["status"] = ToString(status);
  j["samples"] = {{"total", samples},
                  {"train", train_samples},
                  {"validation", validation_samples},
                  {"test", test_samples}};
  j["parameters"] = num_parameters;
  j["train_tcp"] = train.ToJson();
  j["validation_tcp"] = validation.ToJson();
  j["test_tcp"] = test.ToJson();
  if (test_flange.samples > 0) j["test_flange"] = test_flange.ToJson();
  j["train_rmse_mm"] = train.rmse_mm;
  j["validation_rmse_mm"] = validation.rmse_mm;
  j["test_rmse_mm"] = test.rmse_mm;
  j["test_p95_mm"] = test.p95_mm;
  j["test_p99_mm"] = test.p99_mm;
  j["test_max_mm"] = test.max_mm;
  const LmSummary* lm = best_lm();
  j["epochs"] = lm ? lm->epochs : 0;
  j["total_epochs"] = TotalEpochs();
  j["seconds_per_epoch"] = SecondsPerEpoch();
  j["stop_reason"] = lm ? ToString(lm->status) : "none";
  j["best_restart"] = best_restart + 1;
  j["total_s"] = total_s;
  nlohmann::json runs = nlohmann::json::array();
  for (const TrainBodyRestart& r : restarts) {
    runs.push_back({{"seed", r.seed},
                    {"epochs", r.lm.epochs},
                    {"best_epoch", r.lm.best_epoch},
                    {"stop_reason", ToString(r.lm.status)},
                    {"validation_rmse_mm", r.validation_rmse_mm},
                    {"seconds", r.lm.total_s}});
  }
  j["restarts"] = runs;
  return j;
}

TrainBodySummary TrainBodyModel(const TrainBodyOptions& options, const Eigen::MatrixXd& q,
                                const Eigen::MatrixXd& targets,
                                const std::vector<std::string>& output_names,
                                const std::string& arm, BodyModel* model) {
  const Clock::time_point start = Clock::now();
  const ScopedEigenSingleThread eigen_single_thread;
  TrainBodySummary summary;
  std::string error;
  if (!options.IsValid(&error)) {
    summary.status = TrainBodyStatus::kInvalidOptions;
    summary.message = error;
    return summary;
  }
  const int n = static_cast<int>(q.cols());
  summary.samples = n;
  auto invalid = [&](const std::string& what) {
    summary.status = TrainBodyStatus::kInvalidData;
    summary.message = what;
    return summary;
  };
  if (targets.cols() != n) return invalid("joint and target sample counts differ");
  if (targets.rows() < 3 || static_cast<int>(output_names.size()) != targets.rows()) {
    return invalid("need at least 3 target rows (the TCP) and one name per row");
  }
  if (!q.allFinite() || !targets.allFinite()) return invalid("non-finite joint or target value");

  const std::vector<int> order = Permutation(n, options.seed);
  const int n_val = static_cast<int>(std::lround(n * options.validation_fraction));
  const int n_test = static_cast<int>(std::lround(n * options.test_fraction));
  const int n_train = n - n_val - n_test;
  if (n_train < 2) return invalid("too few samples to train: " + std::to_string(n));
  if (options.validation_fraction > 0 && n_val < 1) {
    return invalid("too few samples for a validation split: " + std::to_string(n));
  }
  summary.train_samples = n_train;
  summary.validation_samples = n_val;
  summary.test_samples = n_test;
  const Eigen::MatrixXd q_train = Columns(q, order, 0, n_train);
  const Eigen::MatrixXd t_train = Columns(targets, order, 0, n_train);
  const Eigen::MatrixXd q_val = Columns(q, order, n_train, n_train + n_val);
  const Eigen::MatrixXd t_val = Columns(targets, order, n_train, n_train + n_val);
  const Eigen::MatrixXd q_test = Columns(q, order, n_train + n_val, n);
  const Eigen::MatrixXd t_test = Columns(targets, order, n_train + n_val, n);

  // Inputs are z-scored per joint. Outputs get per-coordinate means but one common scale, so
  // the squared error LM minimises stays proportional to the squared Euclidean distance in m
  // (a per-coordinate scale would weight the tray's short z extent more than x and y).
  const Eigen::VectorXd in_offset = q_train.rowwise().mean();
  Eigen::VectorXd in_scale =
      ((q_train.colwise() - in_offset).rowwise().squaredNorm() / n_train).cwiseSqrt();
  for (Eigen::Index i = 0; i < in_scale.size(); ++i) {
    if (!(in_scale(i) > 1e-12)) in_scale(i) = 1.0;  // a joint that never moved
  }
  const Eigen::VectorXd out_offset = t_train.rowwise().mean();
  double variance = (t_train.colwise() - out_offset).squaredNorm() / (n_train * targets.rows());
  const double out_scale_value = variance > 1e-24 ? std::sqrt(variance) : 1.0;
  const Eigen::VectorXd out_scale = Eigen::VectorXd::Constant(targets.rows(), out_scale_value);
  summary.output_scale = out_scale_value;
  auto normalize_in = [&](const Eigen::MatrixXd& m) -> Eigen::MatrixXd {
    return ((m.colwise() - in_offset).array().colwise() / in_scale.array()).matrix();
  };
  auto normalize_out = [&](const Eigen::MatrixXd& m) -> Eigen::MatrixXd {
    return (m.colwise() - out_offset) / out_scale_value;
  };

  MlpShape shape;
  shape.inputs = static_cast<int>(q.rows());
  shape.hidden = options.hidden;
  shape.outputs = static_cast<int>(targets.rows());
  MlpLeastSquaresOptions ls;
  ls.threads = options.threads;
  ls.block_residuals = options.block_residuals;
  MlpLeastSquares train_problem(shape, normalize_in(q_train), normalize_out(t_train), ls);
  std::unique_ptr<MlpLeastSquares> val_problem;
  if (n_val > 0) {
    val_problem =
        std::make_unique<MlpLeastSquares>(shape, normalize_in(q_val), normalize_out(t_val), ls);
  }
  summary.num_parameters = train_problem.NumParameters();
  summary.num_residuals = train_problem.NumResiduals();
  // Network mse (per residual) -> RMSE of a 3-D point in mm.
  const double to_point_mm = std::sqrt(3.0) * out_scale_value * 1e3;

  std::unique_ptr<io::Progress> progress;
  constexpr int kProgressSteps = 1000;
  if (options.show_progress) {
    progress = std::make_unique<io::Progress>("train-body", kProgressSteps);
  }
  Mlp mlp(shape);
  Eigen::VectorXd best_parameters;
  double best_val = std::numeric_limits<double>::infinity();
  const int restarts = options.restarts;
  for (int r = 0; r < restarts; ++r) {
    TrainBodyRestart run;
    run.seed = MixSeed(options.seed, static_cast<std::uint64_t>(r) + 1);
    mlp.InitializeRandom(run.seed);
    Eigen::VectorXd x = mlp.GetParameters();
    LmOptions lm = options.lm;
    lm.time_budget_s = 0;
    const double restart_start = Seconds(start);
    if (options.time_budget_s > 0) {
      lm.time_budget_s = std::max(1e-3, (options.time_budget_s - restart_start) / (restarts - r));
    }
    auto callback = [&](const LmEpochRecord& rec) {
      if (progress) {
        double done = (r + static_cast<double>(rec.epoch) / std::max(1, lm.max_epochs)) / restarts;
        if (options.time_budget_s > 0) {
          done = std::max(done, Seconds(start) / options.time_budget_s);
        }
        std::ostringstream note;
        note << "restart " << r + 1 << "/" << restarts << " epoch " << rec.epoch << " rmse "
             << Mm(std::sqrt(rec.train_mse) * to_point_mm) << " mm";
        if (rec.validation_mse >= 0) {
          note << " val " << Mm(std::sqrt(rec.validation_mse) * to_point_mm) << " mm";
        }
        progress->Update(std::min<std::int64_t>(kProgressSteps - 1,
                                                static_cast<std::int64_t>(done * kProgressSteps)),
                         note.str());
      }
      return true;
    };
    run.lm = RunLm(lm, &train_problem, val_problem.get(), &x, callback);
    if (!run.lm.IsSolutionUsable()) {
      summary.restarts.push_back(run);
      continue;
    }
    const double val = val_problem ? run.lm.best_validation_mse : run.lm.final_mse;
    run.validation_rmse_mm = std::sqrt(val) * to_point_mm;
    summary.restarts.push_back(run);
    if (val < best_val) {
      best_val = val;
      best_parameters = x;
      summary.best_restart = r;
    }
  }
  if (summary.best_restart < 0) {
    summary.status = TrainBodyStatus::kInvalidData;
    summary.message = summary.restarts.empty() ? "no restart ran"
                                               : "LM failed: " + summary.restarts[0].lm.message;
    summary.total_s = Seconds(start);
    return summary;
  }
  mlp.SetParameters(best_parameters);
  *model = BodyModel(mlp, in_offset, in_scale, out_offset, out_scale, q_train.rowwise().minCoeff(),
                     q_train.rowwise().maxCoeff(), output_names, arm);

  auto tcp_distances = [&](const Eigen::MatrixXd& qs, const Eigen::MatrixXd& ts) {
    return PointDistances(model->PredictBatch(qs).topRows(3), ts.topRows(3));
  };
  summary.train = ComputeErrorStats(tcp_distances(q_train, t_train));
  summary.validation = ComputeErrorStats(tcp_distances(q_val, t_val));
  summary.test_distances_m = tcp_distances(q_test, t_test);
  summary.test = ComputeErrorStats(summary.test_distances_m);
  if (model->HasFlange() && n_test > 0) {
    summary.test_flange = ComputeErrorStats(
        PointDistances(model->PredictBatch(q_test).middleRows(3, 3), t_test.middleRows(3, 3)));
  }
  summary.status = TrainBodyStatus::kSuccess;
  summary.total_s = Seconds(start);
  if (progress) progress->Finish("test rmse " + Mm(summary.test.rmse_mm) + " mm");
  return summary;
}

TrainBodySummary RunTrainBody(const TrainBodyOptions& options, const io::BabbleLog& log,
                              const std::string& arm, BodyModel* model) {
  const int n = log.size();
  const int rows = NumBodyOutputs(options.outputs);
  Eigen::MatrixXd targets(rows, n);
  targets.topRows(3) = log.tcp.transpose();
  if (rows == 6) targets.bottomRows(3) = log.flange.transpose();
  return TrainBodyModel(options, log.q.transpose(), targets, BodyOutputNames(options.outputs), arm,
                        model);
}

}  // namespace bodyspace::learn
