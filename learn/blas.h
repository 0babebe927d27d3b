#pragma once

// The dense kernels of learn/'s Levenberg-Marquardt: the symmetric rank update that forms J^T J,
// the general products beside it, and the Cholesky factorisation of the damped normal matrix.
//
// Why explicit calls into a BLAS and not Eigen's products: OpenBLAS (Debian libopenblas*-dev)
// selects AVX2 / AVX-512 kernels at run time, keeps its packing buffers (below) and takes plain
// pointers, so no Eigen type crosses into it and nothing else in the program changes. learn/ is
// compiled at the machine's full width (io/isa_world.h), so Eigen's own kernels, the fallback,
// are fast too; OpenBLAS's AVX-512 kernels are faster still where OpenBLAS knows the CPU (on
// CPUs OpenBLAS 0.3.21 does not know, the front names them: io/front/bodyspace_main.cc).
// Eigen's own switch, EIGEN_USE_BLAS, was rejected: it replaces the bodies of Eigen's product
// templates (general_matrix_matrix_product<...>::run and friends) in the translation units that
// define it, while every other TU of the same program (io/, hw/, plan/, tests) instantiates the
// same templates with Eigen's own bodies. That is an ODR violation: the linker keeps one body
// per symbol, chosen by link order, so learn/ could silently run Eigen's kernels or other
// folders OpenBLAS's. Explicit calls through this header have no such ambiguity.
//
// Memory: OpenBLAS keeps its packing buffers for the life of the process. Eigen's products
// allocate theirs (megabytes for a 1577-row rank update) on every call, and glibc handed them
// back to the kernel in between: with Eigen's kernels one Linearize() of the 30,000 x 1703
// problem took about 90,000 page faults (0.6 s of system time, measured), more or fewer
// depending on what the process had allocated and freed before (glibc's dynamic mmap and trim
// thresholds): with the shared machine's load, the likely reason why the same epoch cost 2.3 s
// in one benchmark section and 3.4 s in another. The Eigen fallback below still behaves so.
//
// Threads: learn/ parallelises itself (a fixed partition of the samples per thread, which keeps
// results deterministic for a thread count); these kernels always run on the calling thread
// only, so nothing is oversubscribed and every result depends only on the inputs. With
// OpenBLAS's OpenMP variant (the one debian-packages.txt installs) the calls pin OpenBLAS to
// one thread for the calling OpenMP task only; with its pthreads variant OpenBLAS is set to one
// thread process-wide on first use; without OpenBLAS (BODYSPACE_HAVE_OPENBLAS undefined in
// learn/blas.cc) the same functions run Eigen's kernels.
//
// All matrices are column-major with a leading dimension (Eigen's default storage).

#include <string>

namespace bodyspace::learn {

// Which implementation the kernels use, e.g. "OpenBLAS 0.3.21 (openmp, SkylakeX kernels)" or
// "Eigen (no BLAS)".
std::string DenseKernelsName();
// Whether the kernels call OpenBLAS.
bool DenseKernelsUseBlas();

// C (n x n, lower triangle) += A A^T, A n x k. The strict upper triangle of C is not touched.
void SyrkLowerAdd(int n, int k, const double* a, int lda, double* c, int ldc);

// C (m x n) += A B^T, A m x k, B n x k.
void GemmAddABt(int m, int n, int k, const double* a, int lda, const double* b, int ldb, double* c,
                int ldc);

// y (m) += A x, A m x n.
void GemvAdd(int m, int n, const double* a, int lda, const double* x, double* y);

// In-place Cholesky factorisation A = L L^T of the lower triangle of the SPD matrix A (n x n);
// the strict upper triangle is not read. Returns false (A then holds garbage) when A is not
// numerically positive definite.
bool CholeskyLowerInPlace(int n, double* a, int lda);

// Solves L L^T x = b in place (b: n), L from CholeskyLowerInPlace.
void CholeskySolveInPlace(int n, const double* l, int ldl, double* b);

}  // namespace bodyspace::learn
