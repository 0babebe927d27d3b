#include "learn/lm_solver.h"

#include <gtest/gtest.h>

#include <cmath>

namespace bodyspace::learn {
namespace {

// Rosenbrock as least squares: e = (10 (x2 - x1^2), 1 - x1); minimum 0 at (1, 1).
class Rosenbrock : public DenseLmProblem {
 public:
  int NumParameters() const override { return 2; }
  int NumResiduals() const override { return 2; }
  void Evaluate(const Eigen::VectorXd& x, Eigen::VectorXd* e, Eigen::MatrixXd* j) const override {
    *e = Eigen::Vector2d(10 * (x(1) - x(0) * x(0)), 1 - x(0));
    if (j) {
      j->resize(2, 2);
      *j << -20 * x(0), 10, -1, 0;
    }
  }
};

// y = a exp(b t) + c from exact samples: the minimum is the generating (a, b, c).
class ExponentialFit : public DenseLmProblem {
 public:
  ExponentialFit() {
    t_ = Eigen::VectorXd::LinSpaced(40, 0, 2);
    y_ = (2.5 * (-1.3 * t_).array().exp() + 0.7).matrix();
  }
  int NumParameters() const override { return 3; }
  int NumResiduals() const override { return 40; }
  void Evaluate(const Eigen::VectorXd& x, Eigen::VectorXd* e, Eigen::MatrixXd* j) const override {
    const Eigen::ArrayXd ex = (x(1) * t_.array()).exp();
    *e = (x(0) * ex + x(2)).matrix() - y_;
    if (j) {
      j->resize(40, 3);
      j->col(0) = ex.matrix();
      j->col(1) = (x(0) * t_.array() * ex).matrix();
      j->col(2).setOnes();
    }
  }

 private:
  Eigen::VectorXd t_, y_;
};

class LmSolverTest : public ::testing::TestWithParam<std::tuple<LmDampingKind, bool>> {};

TEST_P(LmSolverTest, ReachesTheRosenbrockMinimum) {
  LmOptions o;
  o.damping.kind = std::get<0>(GetParam());
  o.marquardt_scaling = std::get<1>(GetParam());
  o.max_epochs = 500;
  o.min_gradient = 1e-14;
  Rosenbrock problem;
  Eigen::VectorXd x = Eigen::Vector2d(-1.2, 1.0);
  const LmSummary s = RunLm(o, &problem, nullptr, &x);
  ASSERT_TRUE(s.IsSolutionUsable()) << s.FullReport();
  EXPECT_NEAR(x(0), 1.0, 1e-6) << s.FullReport();
  EXPECT_NEAR(x(1), 1.0, 1e-6);
  EXPECT_LT(s.final_mse, 1e-12);
}

TEST_P(LmSolverTest, RecoversTheParametersOfAnExactExponential) {
  LmOptions o;
  o.damping.kind = std::get<0>(GetParam());
  o.marquardt_scaling = std::get<1>(GetParam());
  o.max_epochs = 200;
  ExponentialFit problem;
  Eigen::VectorXd x = Eigen::Vector3d(1, -0.5, 0);
  const LmSummary s = RunLm(o, &problem, nullptr, &x);
  EXPECT_NEAR(x(0), 2.5, 1e-6) << s.FullReport();
  EXPECT_NEAR(x(1), -1.3, 1e-6);
  EXPECT_NEAR(x(2), 0.7, 1e-6);
  EXPECT_EQ(s.history.size(), static_cast<size_t>(s.epochs));
}

INSTANTIATE_TEST_SUITE_P(Damping, LmSolverTest,
                         ::testing::Combine(::testing::Values(LmDampingKind::kTrainlm,
                                                              LmDampingKind::kNielsen),
                                            ::testing::Bool()));

TEST(LmSolver, StopsOnTheEpochLimitAndTheGoal) {
  Rosenbrock problem;
  LmOptions o;
  o.max_epochs = 3;
  Eigen::VectorXd x = Eigen::Vector2d(-1.2, 1.0);
  EXPECT_EQ(RunLm(o, &problem, nullptr, &x).status, LmStatus::kMaxEpochs);
  o.max_epochs = 1000;
  o.goal_mse = 1e-4;
  x = Eigen::Vector2d(-1.2, 1.0);
  const LmSummary s = RunLm(o, &problem, nullptr, &x);
  EXPECT_EQ(s.status, LmStatus::kGoal);
  EXPECT_LE(s.final_mse, 1e-4);
}

TEST(LmSolver, StopsWhenTheDampingExceedsMuMax) {
  // A problem whose predicted decrease is never achieved: the reported Jacobian has the wrong
  // sign, so every step goes uphill.
  class Liar : public DenseLmProblem {
   public:
    int NumParameters() const override { return 1; }
    int NumResiduals() const override { return 1; }
    void Evaluate(const Eigen::VectorXd& x, Eigen::VectorXd* e, Eigen::MatrixXd* j) const override {
      *e = Eigen::VectorXd::Constant(1, x(0) - 3);
      if (j) *j = Eigen::MatrixXd::Constant(1, 1, -1.0);
    }
  } problem;
  LmOptions o;
  o.damping.mu_max = 1e3;
  Eigen::VectorXd x = Eigen::VectorXd::Zero(1);
  const LmSummary s = RunLm(o, &problem, nullptr, &x);
  EXPECT_EQ(s.status, LmStatus::kMuMax);
  EXPECT_EQ(x(0), 0.0);
}

TEST(LmSolver, KeepsTheBestOnValidationAndStopsAfterMaxFail) {
  // Training pulls x to 2, validation prefers 1: validation error rises once x passes 1.
  class Target : public DenseLmProblem {
   public:
    explicit Target(double c) : c_(c) {}
    int NumParameters() const override { return 1; }
    int NumResiduals() const override { return 1; }
    void Evaluate(const Eigen::VectorXd& x, Eigen::VectorXd* e, Eigen::MatrixXd* j) const override {
      *e = Eigen::VectorXd::Constant(1, x(0) - c_);
      if (j) *j = Eigen::MatrixXd::Ones(1, 1);
    }

   private:
    double c_;
  } train(2.0), validation(1.0);
  LmOptions o;
  o.max_fail = 2;
  o.marquardt_scaling = false;
  // trainlm with mu = 3: x = 0.5 (validation better), 1.65, 1.99 (worse twice): stop.
  o.damping.initial_mu = 3;
  Eigen::VectorXd x = Eigen::VectorXd::Zero(1);
  const LmSummary s = RunLm(o, &train, &validation, &x);
  EXPECT_EQ(s.status, LmStatus::kValidationStop) << s.FullReport();
  EXPECT_DOUBLE_EQ(x(0), 0.5);
  EXPECT_EQ(s.best_epoch, 1);
  EXPECT_EQ(s.epochs, 3);
}

TEST(LmSolver, RejectsInvalidOptionsWithTheFieldName) {
  Rosenbrock problem;
  Eigen::VectorXd x = Eigen::Vector2d(0, 0);
  LmOptions o;
  o.damping.mu_increase = 0.5;
  const LmSummary s = RunLm(o, &problem, nullptr, &x);
  EXPECT_EQ(s.status, LmStatus::kInvalidOptions);
  EXPECT_NE(s.message.find("mu_increase = 0.5"), std::string::npos) << s.message;
  EXPECT_FALSE(s.IsSolutionUsable());
  o = LmOptions();
  o.max_fail = -1;
  std::string error;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("max_fail"), std::string::npos);
}

TEST(LmDamping, UpdatesFollowTrainlmAndNielsen) {
  LmDampingOptions o;
  auto trainlm = LmDamping::Create(o);
  EXPECT_TRUE(trainlm->Update(0.5));
  EXPECT_DOUBLE_EQ(trainlm->mu(), 1e-4);
  EXPECT_FALSE(trainlm->Update(-1));
  EXPECT_DOUBLE_EQ(trainlm->mu(), 1e-3);
  o.kind = LmDampingKind::kNielsen;
  auto nielsen = LmDamping::Create(o);
  EXPECT_TRUE(nielsen->Update(1.0));  // rho = 1: mu / 3
  EXPECT_DOUBLE_EQ(nielsen->mu(), 1e-3 / 3);
  EXPECT_FALSE(nielsen->Update(-1));  // x 2, then x 4
  EXPECT_FALSE(nielsen->Update(-1));
  EXPECT_DOUBLE_EQ(nielsen->mu(), 8e-3 / 3);
}

}  // namespace
}  // namespace bodyspace::learn
