#include "learn/mlp_least_squares.h"

#include <omp.h>

#include <algorithm>
#include <cassert>

#include "learn/blas.h"

namespace bodyspace::learn {

bool MlpLeastSquaresOptions::IsValid(std::string* error) const {
  if (threads < 0) {
    if (error)
      *error = "MlpLeastSquaresOptions.threads = " + std::to_string(threads) + ": must be >= 0";
    return false;
  }
  if (!(min_flop_per_thread >= 0)) {
    if (error) {
      *error =
          "MlpLeastSquaresOptions.min_flop_per_thread = " + std::to_string(min_flop_per_thread) +
          ": must be >= 0";
    }
    return false;
  }
  if (block_residuals < 1) {
    if (error) {
      *error = "MlpLeastSquaresOptions.block_residuals = " + std::to_string(block_residuals) +
               ": must be >= 1";
    }
    return false;
  }
  return true;
}

struct MlpLeastSquares::Workspace {
  MlpActivations act;
  std::vector<Eigen::MatrixXd> deltas;  // per hidden layer: units x (K * B), column k * B + s
  Eigen::MatrixXd g;                    // Jacobian rows as columns: params x (K * B)
  Eigen::MatrixXd abar;                 // [last hidden activations; 1]: (H + 1) x B
  Eigen::VectorXd e;                    // residuals, index k * B + s
};

MlpLeastSquares::MlpLeastSquares(const MlpShape& shape, Eigen::MatrixXd inputs,
                                 Eigen::MatrixXd targets, const MlpLeastSquaresOptions& options)
    : mlp_(shape), inputs_(std::move(inputs)), targets_(std::move(targets)), options_(options) {
  assert(options.IsValid(nullptr));
  assert(inputs_.rows() == shape.inputs && targets_.rows() == shape.outputs);
  assert(inputs_.cols() == targets_.cols());
  threads_ = options.threads > 0 ? options.threads : omp_get_max_threads();
  const int n = num_samples();
  // Small problems (tests, toy arms) run on one thread: a parallel region costs more than their
  // whole rank update, and far more when the machine is oversubscribed. The choice depends only
  // on the problem's size, so results stay deterministic for a given thread count.
  const double flop = static_cast<double>(NumResiduals()) * NumParameters() * NumParameters();
  const int by_size = options.min_flop_per_thread > 0
                          ? static_cast<int>(std::min(1e6, flop / options.min_flop_per_thread)) + 1
                          : threads_;
  threads_ = std::max(1, std::min({threads_, n, by_size}));
  for (int t = 0; t <= threads_; ++t) {
    range_begin_.push_back(static_cast<int>(static_cast<long long>(n) * t / threads_));
  }
  thread_jtj_.resize(threads_);
  thread_jte_.resize(threads_);
}

Eigen::MatrixXd MlpLeastSquares::Residuals(const Eigen::VectorXd& x) {
  mlp_.SetParameters(x);
  return mlp_.Forward(inputs_) - targets_;
}

double MlpLeastSquares::SquaredError(const Eigen::VectorXd& x) {
  mlp_.SetParameters(x);
  std::vector<double> partial(threads_, 0.0);
#pragma omp parallel num_threads(threads_)
  {
    const int t = omp_get_thread_num();
    const int begin = range_begin_[t], end = range_begin_[t + 1];
    // Blocks keep the activations small; the sums are in a fixed order.
    constexpr int kBlock = 2048;
    double sum = 0;
    for (int s = begin; s < end; s += kBlock) {
      const int b = std::min(kBlock, end - s);
      sum += (mlp_.Forward(inputs_.middleCols(s, b)) - targets_.middleCols(s, b)).squaredNorm();
    }
    partial[t] = sum;
  }
  double total = 0;
  for (double p : partial) total += p;
  return total;
}

double MlpLeastSquares::AccumulateRange(int begin, int end, Workspace* ws, Eigen::MatrixXd* jtj,
                                        Eigen::VectorXd* jte) const {
  const int layers = mlp_.num_layers();
  const int hidden_layers = layers - 1;
  const int k_outputs = mlp_.outputs();
  const MlpLayer& out_layer = mlp_.layer(layers - 1);
  const int h = static_cast<int>(out_layer.weights.cols());  // units feeding the output layer
  const int n_all = mlp_.NumParameters();
  const bool split = options_.exploit_output_structure;
  const int n_rows = split ? mlp_.ParameterOffset(layers - 1) : n_all;  // rows of g
  const int block = std::max(1, options_.block_residuals / k_outputs);
  double squared_error = 0;
  ws->deltas.resize(hidden_layers);

  for (int s0 = begin; s0 < end; s0 += block) {
    const int b = std::min(block, end - s0);
    const int kb = k_outputs * b;
    const auto x = inputs_.middleCols(s0, b);
    mlp_.Forward(x, &ws->act);
    const Eigen::MatrixXd& y = ws->act.layer_outputs.back();
    const Eigen::MatrixXd residual = y - targets_.middleCols(s0, b);
    squared_error += residual.squaredNorm();
    ws->e.resize(kb);
    Eigen::Map<Eigen::MatrixXd>(ws->e.data(), b, k_outputs) = residual.transpose();

    // Back-propagate every output at once: column k * B + s of delta_l is d y_k(s) / d net_l(s).
    for (int l = hidden_layers - 1; l >= 0; --l) {
      const Eigen::ArrayXXd slope = 1.0 - ws->act.layer_outputs[l].array().square();
      Eigen::MatrixXd& delta = ws->deltas[l];
      const int units = static_cast<int>(slope.rows());
      delta.resize(units, kb);
      if (l == hidden_layers - 1) {
        for (int k = 0; k < k_outputs; ++k) {
          delta.middleCols(k * b, b) =
              (slope.colwise() * out_layer.weights.row(k).transpose().array()).matrix();
        }
      } else {
        delta.noalias() = mlp_.layer(l + 1).weights.transpose() * ws->deltas[l + 1];
        for (int k = 0; k < k_outputs; ++k) {
          delta.middleCols(k * b, b).array() *= slope;
        }
      }
    }

    // Jacobian rows: for residual (k, s) and layer l the run delta_l(:, ks) (x) [a_l(s); 1].
    ws->g.resize(n_rows, kb);
    for (int k = 0; k < k_outputs; ++k) {
      for (int s = 0; s < b; ++s) {
        const int r = k * b + s;
        double* column = ws->g.col(r).data();
        for (int l = 0; l < hidden_layers; ++l) {
          const int fan_in = static_cast<int>(mlp_.layer(l).weights.cols());
          const int units = static_cast<int>(mlp_.layer(l).weights.rows());
          Eigen::Map<Eigen::MatrixXd> run(column + mlp_.ParameterOffset(l), fan_in + 1, units);
          const auto delta = ws->deltas[l].col(r).transpose();
          if (l == 0) {
            run.topRows(fan_in).noalias() = x.col(s) * delta;
          } else {
            run.topRows(fan_in).noalias() = ws->act.layer_outputs[l - 1].col(s) * delta;
          }
          run.row(fan_in) = delta;
        }
        if (!split) {
          const int off = mlp_.ParameterOffset(layers - 1);
          Eigen::Map<Eigen::MatrixXd> run(column + off, h + 1, k_outputs);
          run.setZero();
          if (hidden_layers > 0) {
            run.col(k).head(h) = ws->act.layer_outputs[layers - 2].col(s);
          } else {
            run.col(k).head(h) = x.col(s);
          }
          run(h, k) = 1.0;
        }
      }
    }

    // The rank update and the products below go through learn/blas.h (OpenBLAS's AVX2 /
    // AVX-512 kernels where available, on this thread only).
    const int ld = static_cast<int>(jtj->rows());
    if (n_rows > 0) {
      SyrkLowerAdd(n_rows, kb, ws->g.data(), n_rows, jtj->data(), ld);
      GemvAdd(n_rows, kb, ws->g.data(), n_rows, ws->e.data(), jte->data());
    }
    if (split) {
      // Output layer: I_K (x) Abar Abar^T on the diagonal, Abar G_k^T against the hidden block.
      ws->abar.resize(h + 1, b);
      if (hidden_layers > 0) {
        ws->abar.topRows(h) = ws->act.layer_outputs[layers - 2];
      } else {
        ws->abar.topRows(h) = x;
      }
      ws->abar.row(h).setOnes();
      const int off = mlp_.ParameterOffset(layers - 1);
      for (int k = 0; k < k_outputs; ++k) {
        const int row = off + k * (h + 1);
        double* diagonal_block = jtj->data() + row + static_cast<Eigen::Index>(row) * ld;
        SyrkLowerAdd(h + 1, b, ws->abar.data(), h + 1, diagonal_block, ld);
        if (n_rows > 0) {
          GemmAddABt(h + 1, n_rows, b, ws->abar.data(), h + 1,
                     ws->g.data() + static_cast<Eigen::Index>(k) * b * n_rows, n_rows,
                     jtj->data() + row, ld);
        }
        GemvAdd(h + 1, b, ws->abar.data(), h + 1, ws->e.data() + k * b, jte->data() + row);
      }
    }
  }
  return squared_error;
}

double MlpLeastSquares::Linearize(const Eigen::VectorXd& x, Eigen::MatrixXd* jtj_lower,
                                  Eigen::VectorXd* jte) {
  mlp_.SetParameters(x);
  const int n = mlp_.NumParameters();
  jtj_lower->resize(n, n);
  jte->resize(n);
  std::vector<double> partial(threads_, 0.0);
#pragma omp parallel num_threads(threads_)
  {
    const int t = omp_get_thread_num();
    Eigen::MatrixXd* jtj = t == 0 ? jtj_lower : &thread_jtj_[t];
    Eigen::VectorXd* g = t == 0 ? jte : &thread_jte_[t];
    jtj->resize(n, n);
    // Only the lower triangle is used, so only it is cleared (first touch by this thread).
    for (int c = 0; c < n; ++c) jtj->col(c).tail(n - c).setZero();
    g->setZero(n);
    Workspace ws;
    partial[t] = AccumulateRange(range_begin_[t], range_begin_[t + 1], &ws, jtj, g);
#pragma omp barrier
    // Sum the threads' matrices in thread order, columns split among the threads: each column
    // is summed by one thread in a fixed order, so the result does not depend on scheduling.
#pragma omp for schedule(static)
    for (int c = 0; c < n; ++c) {
      for (int u = 1; u < threads_; ++u) {
        jtj_lower->col(c).tail(n - c) += thread_jtj_[u].col(c).tail(n - c);
      }
    }
  }
  double total = partial[0];
  for (int u = 1; u < threads_; ++u) {
    *jte += thread_jte_[u];
    total += partial[u];
  }
  return total;
}

}  // namespace bodyspace::learn
