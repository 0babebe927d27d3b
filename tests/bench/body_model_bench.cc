// Benchmarks of the body model: the cost of one Levenberg-Marquardt epoch against one
// syrk of the problem's full Jacobian, LM against Ceres Solver to a validation RMSE, and the
// accuracy floors on 10,000-sample babbling logs of both arms.
//
//   bodyspace-bench-body-model                         every section
//   bodyspace-bench-body-model --section=epoch|ceres|accuracy|micro (or a list: epoch,ceres)
//   options: --threads=N --ceres-target-mm=X --ceres-dense=eigen|lapack --accuracy-budget=S
//            --samples=N --block=ROWS --syrk-repeats=N --outputs=3|6 (epoch section)
//            --mu0=X --damping=trainlm|nielsen --skip-ceres (ceres section)
//
// Numbers are printed, never asserted: the floors are for people to read (and CI to log).

#include <benchmark/benchmark.h>
#include <omp.h>

#ifdef BODYSPACE_HAVE_OPENBLAS
#include <cblas.h>
#endif

#include <Eigen/Cholesky>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>

#include "io/isa_world.h"
#include "learn/blas.h"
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

// CPU time of the whole process (all threads), s. On a machine shared with other work, wall
// time / CPU time shows how much of the cores a measurement got.
double ProcessCpuSeconds() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

struct Flags {
  std::string section = "all";
  int threads = 0;
  double ceres_target_mm = 20;
  std::string ceres_dense = "eigen";
  bool skip_ceres = false;          // ceres section: bodyspace's side only
  double mu0 = 1e-3;                // initial damping of both solvers (Ceres: radius 1 / mu0)
  std::string damping = "trainlm";  // bodyspace's damping update: trainlm|nielsen  // Ceres'
                                    // dense_linear_algebra_library_type: eigen|lapack
  double accuracy_budget_s = 0;     // 0: TrainBodyOptions' default
  int samples = 10000;
  int block_residuals = 0;  // 0: MlpLeastSquaresOptions' default
  int outputs = 0;          // epoch section: 3 or 6 only; 0 = both
  int syrk_repeats = 2;     // each syrk reference is timed this often; the fastest counts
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

// One syrk of an m x n matrix, the reference of the epoch floor, by every route this machine
// offers, so that the floor is measured against the fastest: Eigen's rankUpdate of the whole
// stored matrix (what a textbook LM does; single-threaded in Eigen), the
// same split over the threads by rows with the kernel learn/ uses (learn/blas.h), and, with
// OpenBLAS, its own multi-threaded dsyrk of the whole stored matrix.
struct SyrkTimes {
  // Wall time of each route (the fastest of --syrk-repeats runs, Eigen's once), and the process
  // CPU time of the fastest route's run. -1: not measured.
  double eigen_s = 0, split_s = 0, openblas_s = -1;
  double split_cpu_s = 0, openblas_cpu_s = -1;
  double Fastest() const {
    double best = std::min(eigen_s, split_s);
    if (openblas_s > 0) best = std::min(best, openblas_s);
    return best;
  }
  double FastestCpu() const {
    return openblas_s > 0 && openblas_s < split_s ? openblas_cpu_s : split_cpu_s;
  }
  const char* FastestName() const {
    if (openblas_s > 0 && openblas_s <= std::min(eigen_s, split_s)) return "OpenBLAS threaded";
    return split_s <= eigen_s ? "split" : "Eigen";
  }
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
  // Rows of J are columns of J^T: each thread updates with its own m / threads rows, stored
  // transposed (n x rows) as learn/ stores its blocks.
  const Eigen::MatrixXd jt = j.transpose();
  times.split_s = 1e30;
  for (int repeat = 0; repeat < g_flags.syrk_repeats; ++repeat) {
    std::vector<Eigen::MatrixXd> acc(threads, Eigen::MatrixXd::Zero(n, n));
    const double cpu = ProcessCpuSeconds();
    const Clock::time_point t = Clock::now();
#pragma omp parallel num_threads(threads)
    {
      const int k = omp_get_thread_num();
      const int begin = m * k / threads, end = m * (k + 1) / threads;
      learn::SyrkLowerAdd(n, end - begin, jt.data() + static_cast<Eigen::Index>(begin) * n, n,
                          acc[k].data(), n);
    }
    for (int k = 1; k < threads; ++k) acc[0] += acc[k];
    const double wall = Seconds(t);
    if (wall < times.split_s) {
      times.split_s = wall;
      times.split_cpu_s = ProcessCpuSeconds() - cpu;
    }
    benchmark::DoNotOptimize(acc[0].data());
  }
#ifdef BODYSPACE_HAVE_OPENBLAS
  // OpenBLAS's own threads (the OpenMP variant sizes its team by omp_get_max_threads()).
  const int previous = omp_get_max_threads();
  openblas_set_num_threads(threads);
  for (int repeat = 0; repeat < g_flags.syrk_repeats; ++repeat) {
    Eigen::MatrixXd a = Eigen::MatrixXd::Zero(n, n);
    const double cpu = ProcessCpuSeconds();
    const Clock::time_point t = Clock::now();
    cblas_dsyrk(CblasColMajor, CblasLower, CblasTrans, n, m, 1.0, j.data(), m, 0.0, a.data(), n);
    const double wall = Seconds(t);
    if (times.openblas_s < 0 || wall < times.openblas_s) {
      times.openblas_s = wall;
      times.openblas_cpu_s = ProcessCpuSeconds() - cpu;
    }
    benchmark::DoNotOptimize(a.data());
  }
  // Back to what learn/blas.h expects: one thread for the pthreads variant, the previous
  // OpenMP default for the OpenMP variant (where openblas_set_num_threads sets it).
  openblas_set_num_threads(openblas_get_parallel() == 1 ? 1 : previous);
  omp_set_num_threads(previous);
#endif
  return times;
}

std::string Load() {
  double load[3] = {-1, -1, -1};
  if (getloadavg(load, 3) < 0) return "load unknown";
  char text[96];
  std::snprintf(text, sizeof(text), "load average %.2f %.2f %.2f", load[0], load[1], load[2]);
  return text;
}

// The machine's double-precision peak, estimated as cores x clock x FLOPs per cycle for the
// widest ISA the CPU reports, assuming two FMA pipes at full vector width (AVX-512 32, AVX2 +
// FMA 16, AVX 8, SSE2 4 FLOPs per cycle and core) and the clock /proc/cpuinfo states (a VM's
// nominal clock; boost would raise the real peak).
struct Peak {
  double gflops = 0, ghz = 0;
  int cores = 0, flops_per_cycle = 0;
  std::string isa = "unknown";
};
Peak EstimatePeak(int cores) {
  Peak p;
  p.cores = cores;
  std::ifstream in("/proc/cpuinfo");
  std::string line, flags;
  while (std::getline(in, line)) {
    if (p.ghz == 0 && line.rfind("cpu MHz", 0) == 0) {
      p.ghz = std::atof(line.substr(line.find(':') + 1).c_str()) * 1e-3;
    }
    if (flags.empty() && line.rfind("flags", 0) == 0) flags = line + " ";
  }
  auto has = [&](const char* flag) {
    return flags.find(" " + std::string(flag) + " ") != std::string::npos;
  };
  if (has("avx512f")) {
    p.isa = "AVX-512", p.flops_per_cycle = 32;
  } else if (has("avx2") && has("fma")) {
    p.isa = "AVX2+FMA", p.flops_per_cycle = 16;
  } else if (has("avx")) {
    p.isa = "AVX", p.flops_per_cycle = 8;
  } else {
    p.isa = "SSE2", p.flops_per_cycle = 4;
  }
  p.gflops = cores * p.ghz * p.flops_per_cycle;
  return p;
}

void EpochSection() {
  const int threads = g_flags.threads > 0 ? g_flags.threads : omp_get_max_threads();
  std::printf("== epoch vs syrk (%d threads, %d samples; %s) ==\n", threads, g_flags.samples,
              Load().c_str());
  std::printf("learn/ dense kernels: %s; learn/ compiled for %d-bit vectors\n",
              learn::DenseKernelsName().c_str(), BODYSPACE_VECTOR_BITS);
  const Peak peak = EstimatePeak(threads);
  std::printf(
      "peak (assumed): %d cores x %.2f GHz (/proc/cpuinfo) x %d FLOP/cycle (%s, two FMA pipes "
      "at full width) = %.1f GFLOP/s double precision\n",
      peak.cores, peak.ghz, peak.flops_per_cycle, peak.isa.c_str(), peak.gflops);
  for (int outputs : {3, 6}) {
    if (g_flags.outputs > 0 && outputs != g_flags.outputs) continue;
    const Problem p = MakeProblem(g_flags.samples, 1000, outputs, 7);
    learn::MlpLeastSquaresOptions lso;
    lso.threads = threads;
    if (g_flags.block_residuals > 0) lso.block_residuals = g_flags.block_residuals;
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
    const double cpu0 = ProcessCpuSeconds();
    const learn::LmSummary s = learn::RunLm(lm, &problem, nullptr, &x);
    const double epoch = s.SecondsPerEpoch();
    const double epoch_cpu = (ProcessCpuSeconds() - cpu0) / std::max(1, s.epochs);
    const int m = problem.NumResiduals(), n = problem.NumParameters();
    const SyrkTimes actual = TimeSyrk(m, n, threads);
    std::printf(
        "outputs %d: %d x %d, epoch %.3f s (linearize %.3f, factorize %.3f, evaluate "
        "%.3f per epoch; %.2f trials/epoch)\n",
        outputs, m, n, epoch, s.linearize_s / s.epochs, s.factorize_s / s.epochs,
        s.evaluate_s / s.epochs, static_cast<double>(s.trials) / s.epochs);
    std::printf("  syrk %d x %d: Eigen %.3f s, %d-thread split %.3f s", m, n, actual.eigen_s,
                threads, actual.split_s);
    if (actual.openblas_s > 0) {
      std::printf(", OpenBLAS %d-thread %.3f s", threads, actual.openblas_s);
    }
    std::printf(
        "\n  RATIO epoch / fastest syrk (%s) = %.3f (wall; the floor is on CPU time, below); epoch "
        "/ Eigen = %.3f\n",
        actual.FastestName(), epoch / actual.Fastest(), epoch / actual.eigen_s);
    // Threads waiting at a barrier spin, so CPU time counts them as busy: the share is an upper
    // bound of the cores the measurement really had.
    std::printf(
        "  CPU time: epoch %.3f s, fastest syrk %.3f s -> RATIO %.3f (floor <= 1.1; CPU / (wall x "
        "threads): "
        "epoch %.2f, syrk %.2f)\n",
        epoch_cpu, actual.FastestCpu(), epoch_cpu / actual.FastestCpu(),
        epoch_cpu / (epoch * threads), actual.FastestCpu() / (actual.Fastest() * threads));
    // Linearize counted as the J^T J it forms, m n (n + 1) FLOPs (the syrk reference's count;
    // the output layer's block structure lets linearize do fewer, so this overstates its FLOPs
    // and states what the epoch floor compares).
    const double jtj_gflop = static_cast<double>(m) * n * (n + 1) * 1e-9;
    const double linearize_s = s.linearize_s / s.epochs;
    std::printf(
        "  GFLOP/s (J^T J-equivalent, %.1f GFLOP): linearize %.1f = %.0f%% of peak; fastest syrk "
        "%.1f = %.0f%% of peak\n",
        jtj_gflop, jtj_gflop / linearize_s, 100.0 * jtj_gflop / linearize_s / peak.gflops,
        jtj_gflop / actual.Fastest(), 100.0 * jtj_gflop / actual.Fastest() / peak.gflops);
    if (n != 1703) {
      const SyrkTimes stated = TimeSyrk(m, 1703, threads);
      std::printf(
          "  syrk %d x 1703 (the issue's size): fastest (%s) %.3f s -> epoch / syrk = %.3f\n", m,
          stated.FastestName(), stated.Fastest(), epoch / stated.Fastest());
    }
    std::printf("  (%s)\n", Load().c_str());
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
  if (g_flags.block_residuals > 0) lso.block_residuals = g_flags.block_residuals;
  learn::MlpLeastSquares train(PaperShape(outputs), p.x, p.t, lso);
  learn::MlpLeastSquares val(PaperShape(outputs), p.x_val, p.t_val, lso);
  learn::Mlp mlp(PaperShape(outputs));
  mlp.InitializeRandom(5);
  const Eigen::VectorXd start = mlp.GetParameters();

  Eigen::VectorXd x = start;
  learn::LmOptions lm;
  lm.max_epochs = 2000;
  lm.max_fail = 0;
  lm.damping.initial_mu = g_flags.mu0;
  if (!learn::ParseLmDampingKind(g_flags.damping, &lm.damping.kind)) {
    std::printf("--damping=%s: not trainlm or nielsen\n", g_flags.damping.c_str());
    return;
  }
  const double cpu0 = ProcessCpuSeconds();
  const Clock::time_point t0 = Clock::now();
  const learn::LmSummary ours =
      learn::RunLm(lm, &train, &val, &x,
                   [&](const learn::LmEpochRecord& r) { return r.validation_mse > target_mse; });
  const double ours_s = Seconds(t0);
  const double ours_cpu_s = ProcessCpuSeconds() - cpu0;
  std::printf(
      "bodyspace LM (%s; %s damping, mu0 %g, Marquardt scaling): %.2f s, %d epochs, %d "
      "trials, validation %.3f mm\n",
      learn::DenseKernelsName().c_str(), g_flags.damping.c_str(), g_flags.mu0, ours_s, ours.epochs,
      ours.trials, std::sqrt(ours.history.back().validation_mse) * to_mm);
  // Epoch 1's "other" includes the initial training and validation errors.
  std::printf("  per epoch (the time between two epoch records):\n");
  double previous_s = 0;
  for (const learn::LmEpochRecord& r : ours.history) {
    std::printf(
        "    epoch %2d: %.3f s = linearize %.3f + factorize %.3f + evaluate %.3f + other %.3f; "
        "%d trials, validation %.2f mm\n",
        r.epoch, r.elapsed_s - previous_s, r.linearize_s, r.factorize_s, r.evaluate_s,
        r.elapsed_s - previous_s - r.linearize_s - r.factorize_s - r.evaluate_s, r.trials,
        std::sqrt(r.validation_mse) * to_mm);
    previous_s = r.elapsed_s;
  }
  std::printf("  CPU %.2f s (CPU / (wall x %d threads) %.2f; %s)\n", ours_cpu_s, threads,
              ours_cpu_s / (ours_s * threads), Load().c_str());
  // Ceres runs in its own process (bodyspace-bench-body-model-ceres, beside this binary): the
  // Debian library is built for generic x86-64, and linking it into code built with
  // -march=native mixes Eigen's 16- and 64-byte alignment assumptions (an ODR clash).
  if (g_flags.skip_ceres) return;
  std::string helper = g_argv0;
  const size_t slash = helper.rfind('/');
  helper = (slash == std::string::npos ? std::string() : helper.substr(0, slash + 1)) +
           "bodyspace-bench-body-model-ceres";
  char command[1024];
  std::snprintf(command, sizeof(command),
                "%s --samples=%d --threads=%d --target-mm=%g --dense=%s --mu0=%g 2>&1",
                helper.c_str(), g_flags.samples, threads, g_flags.ceres_target_mm,
                g_flags.ceres_dense.c_str(), g_flags.mu0);
  FILE* pipe = popen(command, "r");
  double ceres_s = -1, ceres_cpu_s = -1;
  if (pipe) {
    char line[1024];
    while (std::fgets(line, sizeof(line), pipe)) {
      std::fputs(line, stdout);
      std::sscanf(line, "CERES_SECONDS %lf", &ceres_s);
      std::sscanf(line, "CERES_CPU_SECONDS %lf", &ceres_cpu_s);
    }
    pclose(pipe);
  }
  if (ceres_s > 0) {
    std::printf("RATIO Ceres / bodyspace time to %.2f mm = %.2f (wall; %s)\n",
                g_flags.ceres_target_mm, ceres_s / ours_s, Load().c_str());
    // Ceres forms J^T J and factorises on one thread, bodyspace on all of them: the CPU ratio is
    // the work ratio, the wall ratio what a user waits.
    if (ceres_cpu_s > 0) {
      std::printf("  CPU time: Ceres %.2f s, bodyspace %.2f s -> RATIO %.2f (floor >= 4)\n",
                  ceres_cpu_s, ours_cpu_s, ceres_cpu_s / ours_cpu_s);
    }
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
    } else if (a == "--skip-ceres") {
      g_flags.skip_ceres = true;
    } else if (const char* v = value("--mu0=")) {
      g_flags.mu0 = std::atof(v);
    } else if (const char* v = value("--damping=")) {
      g_flags.damping = v;
    } else if (const char* v = value("--ceres-dense=")) {
      g_flags.ceres_dense = v;
    } else if (const char* v = value("--accuracy-budget=")) {
      g_flags.accuracy_budget_s = std::atof(v);
    } else if (const char* v = value("--block=")) {
      g_flags.block_residuals = std::atoi(v);
    } else if (const char* v = value("--outputs=")) {
      g_flags.outputs = std::atoi(v);
    } else if (const char* v = value("--syrk-repeats=")) {
      g_flags.syrk_repeats = std::max(1, std::atoi(v));
    } else if (const char* v = value("--samples=")) {
      g_flags.samples = std::atoi(v);
    } else {
      rest.push_back(argv[i]);
    }
  }
  // --section takes one name or a comma-separated list ("epoch,ceres").
  const std::string sections = "," + g_flags.section + ",";
  auto wanted = [&](const char* name) {
    return g_flags.section == "all" ||
           sections.find("," + std::string(name) + ",") != std::string::npos;
  };
  if (wanted("epoch")) EpochSection();
  if (wanted("ceres")) CeresSection();
  if (wanted("accuracy")) AccuracySection();
  if (wanted("micro")) {
    int n = static_cast<int>(rest.size());
    benchmark::Initialize(&n, rest.data());
    benchmark::RunSpecifiedBenchmarks();
  }
  return 0;
}
