#pragma once

#include <Eigen/Core>

namespace bodyspace::learn {

// A nonlinear least-squares problem min_x sum_i e_i(x)^2 as the Levenberg-Marquardt solver
// sees it: only the normal equations, never the Jacobian itself, so an implementation can form
// J^T J blockwise (Wilamowski & Yu 2010) without storing the m x n matrix.
class LmProblem {
 public:
  virtual ~LmProblem() = default;

  virtual int NumParameters() const = 0;
  virtual int NumResiduals() const = 0;

  // Sum of squared residuals at x.
  virtual double SquaredError(const Eigen::VectorXd& x) = 0;

  // Fills the lower triangle of J^T J (n x n; the strict upper triangle is left unspecified),
  // J^T e (n) and returns the sum of squared residuals at x.
  virtual double Linearize(const Eigen::VectorXd& x, Eigen::MatrixXd* jtj_lower,
                           Eigen::VectorXd* jte) = 0;
};

// An LmProblem given by a callback that returns the residuals and the dense Jacobian: for small
// problems and tests, where storing J is fine.
class DenseLmProblem : public LmProblem {
 public:
  virtual void Evaluate(const Eigen::VectorXd& x, Eigen::VectorXd* residuals,
                        Eigen::MatrixXd* jacobian) const = 0;

  double SquaredError(const Eigen::VectorXd& x) override {
    Eigen::VectorXd e;
    Evaluate(x, &e, nullptr);
    return e.squaredNorm();
  }
  double Linearize(const Eigen::VectorXd& x, Eigen::MatrixXd* jtj_lower,
                   Eigen::VectorXd* jte) override {
    Eigen::VectorXd e;
    Eigen::MatrixXd j;
    Evaluate(x, &e, &j);
    jtj_lower->setZero(j.cols(), j.cols());
    jtj_lower->selfadjointView<Eigen::Lower>().rankUpdate(j.transpose());
    *jte = j.transpose() * e;
    return e.squaredNorm();
  }
};

}  // namespace bodyspace::learn
