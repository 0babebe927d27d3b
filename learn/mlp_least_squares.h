#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "learn/lm_problem.h"
#include "learn/mlp.h"

namespace bodyspace::learn {

struct MlpLeastSquaresOptions {
  int threads = 0;  // worker threads; 0 = every core OpenMP offers
  // Residual rows of the Jacobian per symmetric rank update. Large enough for the rank update to
  // run near peak, small enough that a block stays in cache-friendly memory (nh x rows doubles).
  int block_residuals = 512;
  // Treat the linear output layer apart: its rows of J are [a; 1] in output k's slot and zero
  // elsewhere, so its part of J^T J is I_K (x) (A^T A) plus a thin cross term, and only the
  // hidden layers' parameters go through the rank update.
  bool exploit_output_structure = true;
  // Fewer threads for small problems: at most one per this many flop of J^T J (residuals x
  // parameters^2); 0 = always `threads`.
  double min_flop_per_thread = 2e8;

  bool IsValid(std::string* error) const;
};

// The training problem of a multilayer perceptron: residuals e = net(x_s) - t_s for every sample
// s and output k (num_samples * outputs residuals), parameters in Mlp's order.
//
// Linearize() never stores the Jacobian. The samples are split into one contiguous range per
// thread (a fixed partition); each thread walks its range in blocks, computes the block's
// Jacobian rows analytically (one back-propagation per output), and adds them to its own J^T J
// with a symmetric rank update (a syrk; learn/blas.h: OpenBLAS where available, on the calling
// thread only, else Eigen's rankUpdate). The threads' matrices are then summed in thread order,
// so the result is deterministic for a given thread count.
class MlpLeastSquares : public LmProblem {
 public:
  // inputs: inputs x N, targets: outputs x N, both already scaled as the net sees them.
  MlpLeastSquares(const MlpShape& shape, Eigen::MatrixXd inputs, Eigen::MatrixXd targets,
                  const MlpLeastSquaresOptions& options = {});

  int NumParameters() const override { return mlp_.NumParameters(); }
  int NumResiduals() const override { return static_cast<int>(targets_.size()); }
  int num_samples() const { return static_cast<int>(targets_.cols()); }
  int threads() const { return threads_; }

  double SquaredError(const Eigen::VectorXd& x) override;
  double Linearize(const Eigen::VectorXd& x, Eigen::MatrixXd* jtj_lower,
                   Eigen::VectorXd* jte) override;

  // Residuals (outputs x N) at x.
  Eigen::MatrixXd Residuals(const Eigen::VectorXd& x);

 private:
  struct Workspace;
  // Adds samples [begin, end) to jtj (lower) and jte; returns their squared error.
  double AccumulateRange(int begin, int end, Workspace* ws, Eigen::MatrixXd* jtj,
                         Eigen::VectorXd* jte) const;

  Mlp mlp_;
  Eigen::MatrixXd inputs_;
  Eigen::MatrixXd targets_;
  MlpLeastSquaresOptions options_;
  int threads_ = 1;
  std::vector<int> range_begin_;             // per thread, plus the end
  std::vector<Eigen::MatrixXd> thread_jtj_;  // accumulators of threads 1..T-1
  std::vector<Eigen::VectorXd> thread_jte_;
};

}  // namespace bodyspace::learn
