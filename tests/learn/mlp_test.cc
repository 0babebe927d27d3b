#include "learn/mlp.h"

#include <gtest/gtest.h>

#include "learn/mlp_least_squares.h"

namespace bodyspace::learn {
namespace {

MlpShape Shape(int in, std::vector<int> hidden, int out) {
  MlpShape s;
  s.inputs = in;
  s.hidden = std::move(hidden);
  s.outputs = out;
  return s;
}

TEST(MlpShape, CountsTheNetworksOfThePaper) {
  EXPECT_EQ(Shape(6, {32, 41}, 3).NumParameters(), 1703);
  EXPECT_EQ(Shape(6, {32, 41}, 6).NumParameters(), 1829);
  std::string error;
  EXPECT_FALSE(Shape(6, {32, 0}, 3).IsValid(&error));
  EXPECT_NE(error.find("hidden[1] = 0"), std::string::npos) << error;
}

TEST(Mlp, ParametersRoundTrip) {
  Mlp mlp(Shape(6, {32, 41}, 6));
  mlp.InitializeRandom(7);
  const Eigen::VectorXd p = mlp.GetParameters();
  Mlp other(mlp.shape());
  other.SetParameters(p);
  EXPECT_EQ(other.GetParameters(), p);
  EXPECT_EQ(other.Forward(Eigen::MatrixXd::Ones(6, 2)), mlp.Forward(Eigen::MatrixXd::Ones(6, 2)));
}

TEST(Mlp, InitializationIsDeterministicPerSeed) {
  Mlp a(Shape(6, {32, 41}, 3)), b(Shape(6, {32, 41}, 3)), c(Shape(6, {32, 41}, 3));
  a.InitializeRandom(1);
  b.InitializeRandom(1);
  c.InitializeRandom(2);
  EXPECT_EQ(a.GetParameters(), b.GetParameters());
  EXPECT_NE(a.GetParameters(), c.GetParameters());
}

// Central differences of the forward pass; relative error of the analytic Jacobian (eq. 2).
TEST(Mlp, InputJacobianMatchesFiniteDifferences) {
  Mlp mlp(Shape(6, {32, 41}, 6));
  mlp.InitializeRandom(3);
  const Eigen::MatrixXd x = Eigen::MatrixXd::Random(6, 5);
  Eigen::MatrixXd y, jac;
  mlp.ForwardWithInputJacobians(x, &y, &jac);
  EXPECT_TRUE(y.isApprox(mlp.Forward(x)));
  EXPECT_TRUE(jac.isApprox(mlp.InputJacobians(x)));
  const double h = 1e-5;
  for (int s = 0; s < x.cols(); ++s) {
    Eigen::MatrixXd fd(6, 6);
    for (int i = 0; i < 6; ++i) {
      Eigen::VectorXd xp = x.col(s), xm = x.col(s);
      xp(i) += h;
      xm(i) -= h;
      fd.col(i) = (mlp.Forward(xp) - mlp.Forward(xm)) / (2 * h);
    }
    const Eigen::MatrixXd analytic = jac.middleCols(s * 6, 6);
    EXPECT_LT((analytic - fd).norm() / analytic.norm(), 1e-6) << "sample " << s;
  }
}

TEST(Mlp, ParameterJacobianMatchesFiniteDifferences) {
  Mlp mlp(Shape(3, {5, 4}, 2));
  mlp.InitializeRandom(4);
  const Eigen::VectorXd x = Eigen::VectorXd::Random(3);
  const Eigen::MatrixXd jac = mlp.ParameterJacobian(x);
  const Eigen::VectorXd p = mlp.GetParameters();
  Eigen::MatrixXd fd(2, p.size());
  const double h = 1e-6;
  for (int k = 0; k < p.size(); ++k) {
    Eigen::VectorXd pp = p, pm = p;
    pp(k) += h;
    pm(k) -= h;
    Mlp a = mlp, b = mlp;
    a.SetParameters(pp);
    b.SetParameters(pm);
    fd.col(k) = (a.Forward(x) - b.Forward(x)) / (2 * h);
  }
  EXPECT_LT((jac - fd).norm() / jac.norm(), 1e-6);
}

// The blocked, threaded normal equations equal J^T J and J^T e of the stored Jacobian.
class MlpLeastSquaresTest : public ::testing::TestWithParam<std::tuple<int, bool, int>> {};

TEST_P(MlpLeastSquaresTest, NormalEquationsMatchTheDenseJacobian) {
  const auto [threads, structure, block] = GetParam();
  const MlpShape shape = Shape(4, {7, 5}, 3);
  const int n = 97;
  const Eigen::MatrixXd x = Eigen::MatrixXd::Random(4, n), t = Eigen::MatrixXd::Random(3, n);
  MlpLeastSquaresOptions o;
  o.threads = threads;
  o.exploit_output_structure = structure;
  o.block_residuals = block;
  o.min_flop_per_thread = 0;  // really use the threads on this small problem
  MlpLeastSquares problem(shape, x, t, o);
  EXPECT_EQ(problem.threads(), threads);
  Mlp mlp(shape);
  mlp.InitializeRandom(9);
  const Eigen::VectorXd p = mlp.GetParameters();
  Eigen::MatrixXd jtj;
  Eigen::VectorXd jte;
  const double sse = problem.Linearize(p, &jtj, &jte);

  Eigen::MatrixXd j(3 * n, p.size());
  Eigen::VectorXd e(3 * n);
  const Eigen::MatrixXd y = mlp.Forward(x);
  for (int s = 0; s < n; ++s) {
    j.middleRows(3 * s, 3) = mlp.ParameterJacobian(x.col(s));
    e.segment(3 * s, 3) = y.col(s) - t.col(s);
  }
  const Eigen::MatrixXd ref = j.transpose() * j;
  const Eigen::MatrixXd lower = jtj.triangularView<Eigen::Lower>();
  const Eigen::MatrixXd ref_lower = ref.triangularView<Eigen::Lower>();
  EXPECT_LT((lower - ref_lower).norm() / ref.norm(), 1e-12);
  EXPECT_LT((jte - j.transpose() * e).norm() / jte.norm(), 1e-12);
  EXPECT_NEAR(sse, e.squaredNorm(), 1e-10 * sse);
  EXPECT_NEAR(problem.SquaredError(p), e.squaredNorm(), 1e-10 * sse);

  // Same thread count, same bits.
  Eigen::MatrixXd jtj2;
  Eigen::VectorXd jte2;
  problem.Linearize(p, &jtj2, &jte2);
  EXPECT_EQ(Eigen::MatrixXd(jtj2.triangularView<Eigen::Lower>()), lower);
  EXPECT_EQ(jte2, jte);
}

INSTANTIATE_TEST_SUITE_P(Variants, MlpLeastSquaresTest,
                         ::testing::Values(std::make_tuple(1, true, 512),
                                           std::make_tuple(2, true, 512),
                                           std::make_tuple(2, false, 512),
                                           std::make_tuple(3, true, 7),
                                           std::make_tuple(2, false, 1)));

}  // namespace
}  // namespace bodyspace::learn
