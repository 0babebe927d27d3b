// Benchmarks of the body model (issue 3): the cost of one Levenberg-Marquardt epoch against one
// syrk of the problem's full Jacobian, LM against Ceres Solver to a validation RMSE, and the
// accuracy floors on 10,000-sample babbling logs of both arms.
//
//   bodyspace-bench-body-model                         every section
//   bodyspace-bench-body-model --section=epoch|ceres|accuracy|micro
//   options: --threads=N --ceres-target-mm=X --accuracy-budget=S --samples=N
//
// Numbers are printed, never asserted: the floors are for people to read (and CI to log).

#include <benchmark/benchmark.h>
#include <omp.h>

#include <Eigen/Cholesky>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <string>

#include "learn/body_training.h"
#include "learn/lm_solver.h"
#include "learn/mlp.h"
#include "learn/mlp_least_squares.h"
#include "tests/learn/body_fixture.h"

namespace {

using namespace bodyspace;
using Clock = std::chrono::steady_clock;

double Seconds(Clock::time_point since) {
  return std::chrono::duration<double>(Clock::now() - since).count();
}

struct Flags {
  std::string section = "all";
  int threads = 0;
  double ceres_target_mm = 20;
  double accuracy_budget_s = 0;  // 0: TrainBodyOptions' default
  int samples = 10000;
};
Flags g_flags;
const char* g_argv0 = "";

using Problem = testing::NetworkData;
Problem MakeProblem(int samples, int validation, int outputs, unsigned seed) {
  return testing::MakeNetworkData(samples, validation, outputs, seed);
}

learn::MlpShape PaperShape(int outputs) {
  learn::MlpShape shape;
  shape.outputs = outputs;
  return shape;
}

// One syrk of an m x n matrix, the reference of the epoch floor: Eigen's rankUpdate of the whole
// stored matrix (what a textbook LM does; single-threaded in Eigen), and the same split over
// the threads by rows (a stricter reference: the best one can do with the matrix stored).
struct SyrkTimes {
  double eigen_s = 0, threaded_s = 0;
};

SyrkTimes TimeSyrk(int m, int n, int threads) {
  Eigen::MatrixXd j = Eigen::MatrixXd::Random(m, n);
  SyrkTimes times;
  {
    Eigen::MatrixXd a = Eigen::MatrixXd::Zero(n, n);
    const Clock::time_point t = Clock::now();
    a.selfadjointView<Eigen::Lower>().rankUpdate(j.transpose());
    times.eigen_s = Seconds(t);
    benchmark::DoNotOptimize(a.data());
  }
  {
    std::vector<Eigen::MatrixXd> acc(threads, Eigen::MatrixXd::Zero(n, n));
    const Clock::time_point t = Clock::now();
#pragma omp parallel num_threads(threads)
    {
      const int k = omp_get_thread_num();
      const int begin = m * k / threads, end = m * (k + 1) / threads;
      acc[k].selfadjointView<Eigen::Lower>().rankUpdate(
          j.middleRows(begin, end - begin).transpose());
    }
    for (int k = 1; k < threads; ++k) acc[0] += acc[k];
    times.threaded_s = Seconds(t);
    benchmark::DoNotOptimize(acc[0].data());
  }
  return times;
}

void EpochSection() {
  const int threads = g_flags.threads > 0 ? g_flags.threads : omp_get_max_threads();
  std::printf("== epoch vs syrk (%d threads, %d samples) ==\n", threads, g_flags.samples);
  for (int outputs : {3, 6}) {
    const Problem p = MakeProblem(g_flags.samples, 1000, outputs, 7);
    learn::MlpLeastSquaresOptions lso;
    lso.threads = threads;
    learn::MlpLeastSquares problem(PaperShape(outputs), p.x, p.t, lso);
    learn::Mlp mlp(PaperShape(outputs));
    mlp.InitializeRandom(3);
    Eigen::VectorXd x = mlp.GetParameters();
    // A real run: 12 epochs from a fresh start, the first two as warm-up, so the damping trials
    // are those of typical epochs (more rejections early, fewer later).
    learn::LmOptions lm;
    lm.max_epochs = 2;
    lm.max_fail = 0;
    learn::RunLm(lm, &problem, nullptr, &x);
    lm.max_epochs = 10;
    const learn::LmSummary s = learn::RunLm(lm, &problem, nullptr, &x);
    const double epoch = s.SecondsPerEpoch();
    const int m = problem.NumResiduals(), n = problem.NumParameters();
    const SyrkTimes actual = TimeSyrk(m, n, threads);
    std::printf(
        "outputs %d: %d x %d, epoch %.3f s (linearize %.3f, factorize %.3f, evaluate "
        "%.3f per epoch; %.2f trials/epoch)\n",
        outputs, m, n, epoch, s.linearize_s / s.epochs, s.factorize_s / s.epochs,
        s.evaluate_s / s.epochs, static_cast<double>(s.trials) / s.epochs);
    std::printf("  syrk %d x %d: Eigen %.3f s, %d-thread %.3f s\n", m, n, actual.eigen_s, threads,
                actual.threaded_s);
    std::printf(
        "  RATIO epoch / syrk(Eigen) = %.3f (floor <= 1.25); epoch / syrk(%d-thread) = %.3f\n",
        epoch / actual.eigen_s, threads, epoch / actual.threaded_s);
    if (n != 1703) {
      const SyrkTimes stated = TimeSyrk(m, 1703, threads);
      std::printf("  syrk %d x 1703 (the issue's size): Eigen %.3f s -> epoch / syrk = %.3f\n", m,
                  stated.eigen_s, epoch / stated.eigen_s);
    }
    std::fflush(stdout);
  }
}

void CeresSection() {
  const int threads = g_flags.threads > 0 ? g_flags.threads : omp_get_max_threads();
  const int outputs = 3;
  const Problem p = MakeProblem(g_flags.samples, 1000, outputs, 11);
  const double to_mm = std::sqrt(3.0) * p.scale * 1e3;
  const double target_mse = std::pow(g_flags.ceres_target_mm / to_mm, 2);
  std::printf(
      "== LM vs Ceres to validation point RMSE %.2f mm (%d samples, %d outputs, %d "
      "threads) ==\n",
      g_flags.ceres_target_mm, g_flags.samples, outputs, threads);
  learn::MlpLeastSquaresOptions lso;
  lso.threads = threads;
  learn::MlpLeastSquares train(PaperShape(outputs), p.x, p.t, lso);
  learn::MlpLeastSquares val(PaperShape(outputs), p.x_val, p.t_val, lso);
  learn::Mlp mlp(PaperShape(outputs));
  mlp.InitializeRandom(5);
  const Eigen::VectorXd start = mlp.GetParameters();

  Eigen::VectorXd x = start;
  learn::LmOptions lm;
  lm.max_epochs = 2000;
  lm.max_fail = 0;
  const Clock::time_point t0 = Clock::now();
  const learn::LmSummary ours =
      learn::RunLm(lm, &train, &val, &x,
                   [&](const learn::LmEpochRecord& r) { return r.validation_mse > target_mse; });
  const double ours_s = Seconds(t0);
  std::printf("bodyspace LM: %.2f s, %d epochs, %d trials, validation %.3f mm\n", ours_s,
              ours.epochs, ours.trials, std::sqrt(ours.history.back().validation_mse) * to_mm);
  // Ceres runs in its own process (bodyspace-bench-body-model-ceres, beside this binary): the
  // Debian library is built for generic x86-64, and linking it into code built with
  // -march=native mixes Eigen's 16- and 64-byte alignment assumptions (an ODR clash).
  std::string helper = g_argv0;
  const size_t slash = helper.rfind('/');
  helper = (slash == std::string::npos ? std::string() : helper.substr(0, slash + 1)) +
           "bodyspace-bench-body-model-ceres";
  char command[1024];
  std::snprintf(command, sizeof(command), "%s --samples=%d --threads=%d --target-mm=%g 2>&1",
                helper.c_str(), g_flags.samples, threads, g_flags.ceres_target_mm);
  FILE* pipe = popen(command, "r");
  double ceres_s = -1;
  if (pipe) {
    char line[1024];
    while (std::fgets(line, sizeof(line), pipe)) {
      std::fputs(line, stdout);
      std::sscanf(line, "CERES_SECONDS %lf", &ceres_s);
    }
    pclose(pipe);
  }
  if (ceres_s > 0) {
    std::printf("RATIO Ceres / bodyspace time to %.2f mm = %.2f (floor >= 3)\n",
                g_flags.ceres_target_mm, ceres_s / ours_s);
  } else {
    std::printf("no Ceres result (is libceres-dev installed and %s built?)\n", helper.c_str());
  }
  std::fflush(stdout);
}

void AccuracySection() {
  std::printf("== accuracy floors: held-out TCP error, %d-sample uniform babbling logs ==\n",
              g_flags.samples);
  for (const testing::ArmGeometry& arm : {testing::Tx90l(), testing::Rx130b()}) {
    const io::BabbleLog log = testing::UniformBabble(arm, g_flags.samples, 2024);
    learn::TrainBodyOptions o;
    o.threads = g_flags.threads;
    if (g_flags.accuracy_budget_s > 0) o.time_budget_s = g_flags.accuracy_budget_s;
    learn::BodyModel model;
    const Clock::time_point t = Clock::now();
    const learn::TrainBodySummary s = learn::RunTrainBody(o, log, arm.name, &model);
    std::printf(
        "%s: %s\n  wall %.1f s; test rmse %.3f mm (floor <= 1.0), p99 %.3f mm (floor <= 5),"
        " max %.3f mm; train rmse %.3f mm\n",
        arm.name, s.BriefReport().c_str(), Seconds(t), s.test.rmse_mm, s.test.p99_mm, s.test.max_mm,
        s.train.rmse_mm);
    std::fflush(stdout);
  }
}

// Micro-benchmarks of the planner-facing calls.
void BM_PredictWithJacobianBatch(benchmark::State& state) {
  learn::Mlp mlp(PaperShape(6));
  mlp.InitializeRandom(1);
  const Eigen::MatrixXd x = Eigen::MatrixXd::Random(6, state.range(0));
  Eigen::MatrixXd y, j;
  for (auto _ : state) {
    mlp.ForwardWithInputJacobians(x, &y, &j);
    benchmark::DoNotOptimize(j.data());
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
}
BENCHMARK(BM_PredictWithJacobianBatch)->Arg(1)->Arg(64)->Arg(1000);

void BM_Linearize(benchmark::State& state) {
  const Problem p = MakeProblem(10000, 10, static_cast<int>(state.range(0)), 3);
  learn::MlpLeastSquaresOptions lso;
  lso.threads = g_flags.threads;
  learn::MlpLeastSquares problem(PaperShape(static_cast<int>(state.range(0))), p.x, p.t, lso);
  learn::Mlp mlp(PaperShape(static_cast<int>(state.range(0))));
  mlp.InitializeRandom(1);
  const Eigen::VectorXd x = mlp.GetParameters();
  Eigen::MatrixXd jtj;
  Eigen::VectorXd jte;
  for (auto _ : state) benchmark::DoNotOptimize(problem.Linearize(x, &jtj, &jte));
}
BENCHMARK(BM_Linearize)->Arg(3)->Arg(6)->Unit(benchmark::kMillisecond)->Iterations(3);

}  // namespace

int main(int argc, char** argv) {
  g_argv0 = argv[0];
  std::vector<char*> rest = {argv[0]};
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&](const char* key) -> const char* {
      const size_t n = std::strlen(key);
      return a.compare(0, n, key) == 0 ? argv[i] + n : nullptr;
    };
    if (const char* v = value("--section=")) {
      g_flags.section = v;
    } else if (const char* v = value("--threads=")) {
      g_flags.threads = std::atoi(v);
    } else if (const char* v = value("--ceres-target-mm=")) {
      g_flags.ceres_target_mm = std::atof(v);
    } else if (const char* v = value("--accuracy-budget=")) {
      g_flags.accuracy_budget_s = std::atof(v);
    } else if (const char* v = value("--samples=")) {
      g_flags.samples = std::atoi(v);
    } else {
      rest.push_back(argv[i]);
    }
  }
  const std::string& s = g_flags.section;
  if (s == "all" || s == "epoch") EpochSection();
  if (s == "all" || s == "ceres") CeresSection();
  if (s == "all" || s == "accuracy") AccuracySection();
  if (s == "all" || s == "micro") {
    int n = static_cast<int>(rest.size());
    benchmark::Initialize(&n, rest.data());
    benchmark::RunSpecifiedBenchmarks();
  }
  return 0;
}
