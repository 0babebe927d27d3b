#pragma once

#include <Eigen/Core>

namespace bodyspace::learn {

// Switches off Eigen's own OpenMP parallelism of large products for a scope, restoring it
// after. learn/'s trainers parallelise explicitly (a fixed partition per thread, which keeps
// results deterministic); Eigen's implicit threads inside them would nest, and every implicit
// parallel region costs a thread hand-off that, on a loaded machine, exceeded the whole epoch of
// a small network by 40x. Not thread-safe: use it from the thread that drives the training.
class ScopedEigenSingleThread {
 public:
  ScopedEigenSingleThread() : previous_(Eigen::nbThreads()) { Eigen::setNbThreads(1); }
  ~ScopedEigenSingleThread() { Eigen::setNbThreads(previous_); }
  ScopedEigenSingleThread(const ScopedEigenSingleThread&) = delete;
  ScopedEigenSingleThread& operator=(const ScopedEigenSingleThread&) = delete;

 private:
  int previous_;
};

}  // namespace bodyspace::learn
