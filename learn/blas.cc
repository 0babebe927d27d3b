#include "learn/blas.h"

#include <Eigen/Cholesky>
#include <Eigen/Core>

#ifdef BODYSPACE_HAVE_OPENBLAS
#include <cblas.h>
#include <omp.h>

#include <mutex>

// OpenBLAS's LAPACK Cholesky (its own C implementation, no hidden Fortran string lengths).
extern "C" void dpotrf_(const char* uplo, const int* n, double* a, const int* lda, int* info);
#endif

namespace bodyspace::learn {

#ifdef BODYSPACE_HAVE_OPENBLAS

namespace {

// OpenBLAS's parallelism as openblas_get_parallel() reports it.
constexpr int kOpenBlasPthreads = 1;
constexpr int kOpenBlasOpenMp = 2;

// Runs `call` with OpenBLAS on the calling thread only. The OpenMP variant sizes its team by
// omp_get_max_threads() of the calling task, so that ICV is set to 1 around the call and
// restored (it belongs to the current task: other threads, and the caller's later parallel
// regions, are unaffected). The pthreads variant keeps one process-wide count, set to 1 once.
template <typename Call>
void OnCallingThread(const Call& call) {
  static std::once_flag once;
  std::call_once(once, [] {
    if (openblas_get_parallel() == kOpenBlasPthreads) openblas_set_num_threads(1);
  });
  if (openblas_get_parallel() == kOpenBlasOpenMp) {
    const int previous = omp_get_max_threads();
    omp_set_num_threads(1);
    call();
    omp_set_num_threads(previous);
  } else {
    call();
  }
}

}  // namespace

std::string DenseKernelsName() {
  const int parallel = openblas_get_parallel();
  std::string name = openblas_get_config();
  name += parallel == kOpenBlasOpenMp     ? ", openmp"
          : parallel == kOpenBlasPthreads ? ", pthreads"
                                          : ", serial";
  name += std::string(", ") + openblas_get_corename() + " kernels";
  return name;
}

bool DenseKernelsUseBlas() { return true; }

void SyrkLowerAdd(int n, int k, const double* a, int lda, double* c, int ldc) {
  if (n <= 0 || k <= 0) return;
  OnCallingThread([&] {
    cblas_dsyrk(CblasColMajor, CblasLower, CblasNoTrans, n, k, 1.0, a, lda, 1.0, c, ldc);
  });
}

void GemmAddABt(int m, int n, int k, const double* a, int lda, const double* b, int ldb, double* c,
                int ldc) {
  if (m <= 0 || n <= 0 || k <= 0) return;
  OnCallingThread([&] {
    cblas_dgemm(CblasColMajor, CblasNoTrans, CblasTrans, m, n, k, 1.0, a, lda, b, ldb, 1.0, c, ldc);
  });
}

void GemvAdd(int m, int n, const double* a, int lda, const double* x, double* y) {
  if (m <= 0 || n <= 0) return;
  OnCallingThread(
      [&] { cblas_dgemv(CblasColMajor, CblasNoTrans, m, n, 1.0, a, lda, x, 1, 1.0, y, 1); });
}

bool CholeskyLowerInPlace(int n, double* a, int lda) {
  if (n <= 0) return true;
  int info = 0;
  OnCallingThread([&] {
    const char uplo = 'L';
    dpotrf_(&uplo, &n, a, &lda, &info);
  });
  return info == 0;
}

void CholeskySolveInPlace(int n, const double* l, int ldl, double* b) {
  if (n <= 0) return;
  OnCallingThread([&] {
    cblas_dtrsv(CblasColMajor, CblasLower, CblasNoTrans, CblasNonUnit, n, l, ldl, b, 1);
    cblas_dtrsv(CblasColMajor, CblasLower, CblasTrans, CblasNonUnit, n, l, ldl, b, 1);
  });
}

#else  // Eigen's kernels.

namespace {

using Stride = Eigen::OuterStride<>;
using ConstMap = Eigen::Map<const Eigen::MatrixXd, 0, Stride>;
using Map = Eigen::Map<Eigen::MatrixXd, 0, Stride>;

}  // namespace

std::string DenseKernelsName() { return "Eigen (no BLAS)"; }

bool DenseKernelsUseBlas() { return false; }

void SyrkLowerAdd(int n, int k, const double* a, int lda, double* c, int ldc) {
  if (n <= 0 || k <= 0) return;
  Map(c, n, n, Stride(ldc))
      .selfadjointView<Eigen::Lower>()
      .rankUpdate(ConstMap(a, n, k, Stride(lda)));
}

void GemmAddABt(int m, int n, int k, const double* a, int lda, const double* b, int ldb, double* c,
                int ldc) {
  if (m <= 0 || n <= 0 || k <= 0) return;
  Map(c, m, n, Stride(ldc)).noalias() +=
      ConstMap(a, m, k, Stride(lda)) * ConstMap(b, n, k, Stride(ldb)).transpose();
}

void GemvAdd(int m, int n, const double* a, int lda, const double* x, double* y) {
  if (m <= 0 || n <= 0) return;
  Eigen::Map<Eigen::VectorXd>(y, m).noalias() +=
      ConstMap(a, m, n, Stride(lda)) * Eigen::Map<const Eigen::VectorXd>(x, n);
}

bool CholeskyLowerInPlace(int n, double* a, int lda) {
  if (n <= 0) return true;
  Map m(a, n, n, Stride(lda));
  return Eigen::internal::llt_inplace<double, Eigen::Lower>::blocked(m) == -1;
}

void CholeskySolveInPlace(int n, const double* l, int ldl, double* b) {
  if (n <= 0) return;
  const auto lower = ConstMap(l, n, n, Stride(ldl)).triangularView<Eigen::Lower>();
  Eigen::Map<Eigen::VectorXd> x(b, n);
  lower.solveInPlace(x);
  lower.transpose().solveInPlace(x);
}

#endif

}  // namespace bodyspace::learn
