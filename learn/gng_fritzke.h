#pragma once

#include <Eigen/Core>
#include <random>

#include "learn/gng.h"

namespace bodyspace::learn {

// Fritzke's growing neural gas ("A growing neural gas network learns topologies", NIPS 7,
// 1995): best and second-best unit connected by competitive Hebbian learning, accumulated
// squared error, a new unit every lambda signals halfway between the unit of largest error and
// its worst neighbour, all errors decaying by d per signal.
//
// Made fast as Fiser, Faigl & Kulich, "Growing neural gas efficiently" (Neurocomputing 104,
// 2013): the best-unit search uses the uniform grid of GngGraph, and the decay of every error
// at every signal, O(N), becomes O(1): errors are stored divided by d^t (one global scale
// multiplied by d per signal, renormalised before it underflows), so adding, comparing and
// splitting errors needs no per-unit work.
class FritzkeGng final : public GngLearner {
 public:
  explicit FritzkeGng(const FritzkeGngOptions& options, std::uint64_t seed);

  void Initialise(const Points3& samples) override;
  void Present(const Eigen::Vector3d& signal) override;
  std::int64_t MinimumSignals() const override;
  GngStrategy strategy() const override { return GngStrategy::kFritzke; }

  // The current (decayed) accumulated error of neuron `id`.
  double Error(int id) const { return graph_.error(id) * scale_; }

 private:
  void Insert();
  void Renormalise();

  FritzkeGngOptions options_;
  std::mt19937_64 rng_;
  double scale_ = 1.0;  // d^(signals since the last renormalisation)
  std::vector<int> orphans_;
};

}  // namespace bodyspace::learn
