#include "learn/blas.h"

#include <gtest/gtest.h>
#include <omp.h>

#include <Eigen/Cholesky>
#include <Eigen/Core>

namespace bodyspace::learn {
namespace {

// Kernels on sub-blocks of larger matrices (leading dimension > rows), against Eigen.
TEST(DenseKernels, MatchEigenOnStridedBlocks) {
  SCOPED_TRACE(DenseKernelsName());
  const int n = 37, k = 23, ld = 50;
  const Eigen::MatrixXd a = Eigen::MatrixXd::Random(ld, k);
  Eigen::MatrixXd c = Eigen::MatrixXd::Random(ld, n);
  const Eigen::MatrixXd c0 = c;
  SyrkLowerAdd(n, k, a.data(), ld, c.data(), ld);
  const Eigen::MatrixXd want = c0.topRows(n) + a.topRows(n) * a.topRows(n).transpose();
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) {
      // Lower triangle updated, strict upper triangle untouched.
      EXPECT_NEAR(c(i, j), i >= j ? want(i, j) : c0(i, j), 1e-12) << i << ", " << j;
    }
  }
  EXPECT_EQ(c.bottomRows(ld - n), c0.bottomRows(ld - n));

  const int m = 11;
  const Eigen::MatrixXd b = Eigen::MatrixXd::Random(ld, k);
  Eigen::MatrixXd d = Eigen::MatrixXd::Random(ld, n);
  const Eigen::MatrixXd d0 = d;
  GemmAddABt(m, n, k, a.data(), ld, b.data(), ld, d.data(), ld);
  EXPECT_LT((d.topRows(m) - d0.topRows(m) - a.topRows(m) * b.topRows(n).transpose()).norm(),
            1e-12);
  EXPECT_EQ(d.bottomRows(ld - m), d0.bottomRows(ld - m));

  const Eigen::VectorXd x = Eigen::VectorXd::Random(k);
  Eigen::VectorXd y = Eigen::VectorXd::Random(m);
  const Eigen::VectorXd y0 = y;
  GemvAdd(m, k, a.data(), ld, x.data(), y.data());
  EXPECT_LT((y - y0 - a.topRows(m) * x).norm(), 1e-12);
}

TEST(DenseKernels, CholeskySolvesAndRejectsIndefiniteMatrices) {
  const int n = 40, ld = 45;
  const Eigen::MatrixXd r = Eigen::MatrixXd::Random(n, n);
  Eigen::MatrixXd spd = r * r.transpose();
  spd.diagonal().array() += n;
  Eigen::MatrixXd a = Eigen::MatrixXd::Constant(ld, n, 1e300);  // upper triangle: not read
  a.topRows(n).triangularView<Eigen::Lower>() = spd;
  ASSERT_TRUE(CholeskyLowerInPlace(n, a.data(), ld));
  const Eigen::VectorXd b = Eigen::VectorXd::Random(n);
  Eigen::VectorXd x = b;
  CholeskySolveInPlace(n, a.data(), ld, x.data());
  EXPECT_LT((spd * x - b).norm() / b.norm(), 1e-12);

  Eigen::MatrixXd indefinite = spd;
  indefinite(n / 2, n / 2) = -1;
  EXPECT_FALSE(CholeskyLowerInPlace(n, indefinite.data(), n));
}

// The kernels run on the calling thread only and leave the caller's OpenMP default alone.
TEST(DenseKernels, KeepTheCallersThreadSettings) {
  const int before = omp_get_max_threads();
  const Eigen::MatrixXd a = Eigen::MatrixXd::Random(300, 200);
  Eigen::MatrixXd c = Eigen::MatrixXd::Zero(300, 300);
  SyrkLowerAdd(300, 200, a.data(), 300, c.data(), 300);
  EXPECT_EQ(omp_get_max_threads(), before);
  // Concurrent calls from two threads give the single-threaded result, bit for bit.
  Eigen::MatrixXd c1 = Eigen::MatrixXd::Zero(300, 300), c2 = c1;
#pragma omp parallel num_threads(2)
  {
    Eigen::MatrixXd* mine = omp_get_thread_num() == 0 ? &c1 : &c2;
    SyrkLowerAdd(300, 200, a.data(), 300, mine->data(), 300);
  }
  EXPECT_EQ(c1, c);
  EXPECT_EQ(c2, c);
  EXPECT_EQ(omp_get_max_threads(), before);
}

}  // namespace
}  // namespace bodyspace::learn
