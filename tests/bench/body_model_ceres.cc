// The Ceres Solver side of the body-model benchmark (run by bodyspace-bench-body-model): the
// same MLP training problem, data, initial weights and analytic Jacobian (learn::Mlp), solved by
// Ceres' Levenberg-Marquardt with DENSE_NORMAL_CHOLESKY until the validation point RMSE reaches
// the target. Prints "CERES_SECONDS <s>". Built for generic x86-64 like Debian's libceres, so
// Eigen's alignment assumptions agree with the library's.

#include <ceres/ceres.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <string>
#include <vector>

#include "learn/mlp.h"
#include "tests/learn/body_fixture.h"

namespace {

using namespace bodyspace;

// One residual block per chunk of samples; one parameter block of all weights.
class MlpChunkCost : public ceres::CostFunction {
 public:
  MlpChunkCost(const learn::MlpShape& shape, const Eigen::MatrixXd* x, const Eigen::MatrixXd* t,
               int begin, int count)
      : shape_(shape), x_(x), t_(t), begin_(begin), count_(count) {
    set_num_residuals(count * shape.outputs);
    mutable_parameter_block_sizes()->push_back(shape.NumParameters());
  }
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    learn::Mlp mlp(shape_);
    const int n = shape_.NumParameters();
    mlp.SetParameters(Eigen::Map<const Eigen::VectorXd>(parameters[0], n));
    const int k = shape_.outputs;
    Eigen::Map<Eigen::MatrixXd>(residuals, k, count_) =
        mlp.Forward(x_->middleCols(begin_, count_)) - t_->middleCols(begin_, count_);
    if (jacobians && jacobians[0]) {
      using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
      Eigen::Map<RowMajor> jac(jacobians[0], k * count_, n);
      for (int s = 0; s < count_; ++s) {
        jac.middleRows(s * k, k) = mlp.ParameterJacobian(x_->col(begin_ + s));
      }
    }
    return true;
  }

 private:
  learn::MlpShape shape_;
  const Eigen::MatrixXd* x_;
  const Eigen::MatrixXd* t_;
  int begin_, count_;
};

class StopAtValidation : public ceres::IterationCallback {
 public:
  StopAtValidation(const learn::MlpShape& shape, const testing::NetworkData* d, const double* x,
                   double target_mse)
      : shape_(shape), d_(d), x_(x), target_mse_(target_mse) {}
  ceres::CallbackReturnType operator()(const ceres::IterationSummary& summary) override {
    if (!summary.step_is_successful) return ceres::SOLVER_CONTINUE;
    learn::Mlp mlp(shape_);
    mlp.SetParameters(Eigen::Map<const Eigen::VectorXd>(x_, shape_.NumParameters()));
    last_mse = (mlp.Forward(d_->x_val) - d_->t_val).squaredNorm() / d_->t_val.size();
    return last_mse <= target_mse_ ? ceres::SOLVER_TERMINATE_SUCCESSFULLY : ceres::SOLVER_CONTINUE;
  }
  double last_mse = -1;

 private:
  learn::MlpShape shape_;
  const testing::NetworkData* d_;
  const double* x_;
  double target_mse_;
};

}  // namespace

int main(int argc, char** argv) {
  int samples = 10000, threads = 2, outputs = 3;
  double target_mm = 20;
  std::string dense = "eigen";
  double mu0 = 1e-3;
  for (int i = 1; i < argc; ++i) {
    if (!std::strncmp(argv[i], "--dense=", 8)) dense = argv[i] + 8;
    if (!std::strncmp(argv[i], "--mu0=", 6)) mu0 = std::atof(argv[i] + 6);
    if (!std::strncmp(argv[i], "--samples=", 10)) samples = std::atoi(argv[i] + 10);
    if (!std::strncmp(argv[i], "--threads=", 10)) threads = std::atoi(argv[i] + 10);
    if (!std::strncmp(argv[i], "--target-mm=", 12)) target_mm = std::atof(argv[i] + 12);
  }
  // Same data, seed and initial weights as the bodyspace side of the benchmark.
  const testing::NetworkData d = testing::MakeNetworkData(samples, 1000, outputs, 11);
  learn::MlpShape shape;
  shape.outputs = outputs;
  learn::Mlp mlp(shape);
  mlp.InitializeRandom(5);
  const Eigen::VectorXd start = mlp.GetParameters();
  const double to_mm = std::sqrt(3.0) * d.scale * 1e3;
  const double target_mse = std::pow(target_mm / to_mm, 2);

  std::vector<double> params(start.data(), start.data() + start.size());
  ceres::Problem problem;
  constexpr int kChunk = 50;
  for (int b = 0; b < d.x.cols(); b += kChunk) {
    const int count = std::min<int>(kChunk, static_cast<int>(d.x.cols()) - b);
    problem.AddResidualBlock(new MlpChunkCost(shape, &d.x, &d.t, b, count), nullptr, params.data());
  }
  ceres::Solver::Options so;
  so.linear_solver_type = ceres::DENSE_NORMAL_CHOLESKY;
  so.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  // EIGEN (the default): Ceres' Eigen, as Debian compiled it (baseline x86-64, SSE2), both for
  // forming J^T J and for its Cholesky. LAPACK: the Cholesky by the system LAPACK (with
  // libopenblas installed, OpenBLAS's), J^T J still by Eigen's rankUpdate inside libceres.
  so.dense_linear_algebra_library_type = dense == "lapack" ? ceres::LAPACK : ceres::EIGEN;
  so.num_threads = threads;
  so.max_num_iterations = 2000;
  so.initial_trust_region_radius = 1 / mu0;  // Ceres' radius is 1 / mu
  so.function_tolerance = 0;
  so.gradient_tolerance = 0;
  so.parameter_tolerance = 0;
  so.update_state_every_iteration = true;
  so.logging_type = ceres::SILENT;
  StopAtValidation stop(shape, &d, params.data(), target_mse);
  so.callbacks.push_back(&stop);
  std::printf(
      "Ceres %s configuration: LEVENBERG_MARQUARDT, DENSE_NORMAL_CHOLESKY, dense library %s, "
      "num_threads %d (residual and Jacobian evaluation; J^T J and its Cholesky run on one "
      "thread), initial_trust_region_radius %g, %d residual blocks of %d samples, one "
      "parameter block of %d, analytic Jacobian (learn::Mlp::ParameterJacobian), tolerances "
      "0, stop by a callback at validation %.2f mm\n",
      CERES_VERSION_STRING, dense == "lapack" ? "LAPACK" : "EIGEN", so.num_threads,
      so.initial_trust_region_radius, problem.NumResidualBlocks(), kChunk, shape.NumParameters(),
      target_mm);
  ceres::Solver::Summary cs;
  auto process_cpu_s = [] {
    timespec cpu{};
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &cpu);
    return static_cast<double>(cpu.tv_sec) + 1e-9 * static_cast<double>(cpu.tv_nsec);
  };
  const double cpu0 = process_cpu_s();
  const auto t0 = std::chrono::steady_clock::now();
  ceres::Solve(so, &problem, &cs);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf(
      "Ceres %s DENSE_NORMAL_CHOLESKY LM: %.2f s, %d iterations (%d successful), "
      "validation %.3f mm, %s\n",
      CERES_VERSION_STRING, seconds, static_cast<int>(cs.iterations.size()) - 1,
      cs.num_successful_steps, std::sqrt(std::max(0.0, stop.last_mse)) * to_mm, cs.message.c_str());
  std::printf("  Ceres time: jacobian evaluation %.2f s, linear solver %.2f s\n",
              cs.jacobian_evaluation_time_in_seconds, cs.linear_solver_time_in_seconds);
  const double cpu_s = process_cpu_s() - cpu0;  // of the solve only, like `seconds`
  std::printf("CERES_SECONDS %.6f\n", seconds);
  std::printf("CERES_CPU_SECONDS %.6f\n", cpu_s);
  return stop.last_mse >= 0 && stop.last_mse <= target_mse ? 0 : 1;
}
