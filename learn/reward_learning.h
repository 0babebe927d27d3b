#pragma once

#include <Eigen/Core>
#include <memory>
#include <random>
#include <string>
#include <utility>

#include "learn/reward_field.h"
#include "learn/space_activity.h"
#include "learn/space_map.h"
#include "learn/value_field.h"

namespace bodyspace::learn {

// Learning an arm's reward field from assembly episodes (the paper's second source of
// reward: "learnt by robots through exploration and experience", its reference [52], Mohan,
// Morasso, Metta & Kasderidis 2011).
//
// The rule is reward-modulated exploration of the field itself: antithetic weight perturbation
// (Williams 1992, REINFORCE with a Gaussian policy over parameters; Salimans et al. 2017,
// "Evolution strategies as a scalable alternative to reinforcement learning", antithetic pairs).
// For an episode the learner draws a perturbation e of the log-reward that is smooth along the
// map's lateral connections: white noise xi per neuron passed through the value field's
// screened Poisson operator (L + mu I)^-1 (the space model's own machinery; a Gaussian Markov
// random field on the map graph, so neighbouring neurons move together and the update spreads
// along the connections as the paper's value field spreads activity), scaled to unit RMS. The
// cell runs the same layout twice, with the fields R exp(+sigma e) and R exp(-sigma e); the
// difference of the two outcomes (cost: makespan, with lost assemblies and failures priced
// far above any time saved) says which way of the perturbation made the whole cell faster:
//   log R += eta * advantage / sigma * (e .* w),   advantage = (cost(-) - cost(+)) / scale,
// where w in [0, 1] is how strongly each neuron took part in the episode's decisions (the
// activity of the places an arm could act on: the parts it ranked and the holes it could fill;
// a neuron no object came near gets no credit, as a synapse that was not active is not
// reinforced). The log-reward stays within max_log_change of where it started, every neuron
// keeps at least floor x the mean reward (the paper's R_c: acting anywhere is worth something)
// and the field is normalised to sum 1. Deterministic for a seed.
struct RewardLearningOptions {
  // Standard deviation of the log-reward perturbation (unit RMS over the map times this).
  double exploration = 0.5;
  // Step of the log-reward per unit advantage and unit perturbation.
  double learning_rate = 0.2;
  // Screening of the perturbation's smoothing (as ValueFieldOptions::screening): neurons about
  // 1 / sqrt(mu) connections apart move together. 0.05: ~4-5 connections, a few centimetres of
  // a 40 mm map, finer than a part's spacing on the tray.
  double smoothing = 0.05;
  // Bound on |log(R / R_start)| per neuron.
  double max_log_change = 3.0;
  // Every neuron keeps at least this fraction of the mean reward.
  double floor = 0.05;
  unsigned seed = 1;

  bool IsValid(std::string* error) const;
};

// One arm's learner over its map. Not thread-safe; the map must outlive it.
class RewardLearner {
 public:
  // `start` must have one value per neuron of `map`; `options` must be valid.
  RewardLearner(const SpaceMap& map, const RewardField& start,
                const RewardLearningOptions& options);
  ~RewardLearner();
  RewardLearner(RewardLearner&&) noexcept;
  RewardLearner& operator=(RewardLearner&&) noexcept;

  const RewardField& field() const { return field_; }
  const SpaceMap& map() const { return *map_; }
  int updates() const { return updates_; }

  // Draws the next perturbation and returns the two probes (R exp(+sigma e), R exp(-sigma e)),
  // both floored and normalised.
  std::pair<RewardField, RewardField> Explore();
  // Learns from the last Explore(): `advantage` > 0 when the + probe did better (see above),
  // `involvement` per neuron in [0, 1] (InvolvementAt). Throws Error without a pending probe
  // or for a wrong size.
  void Learn(double advantage, const Eigen::VectorXd& involvement);

  // How strongly each neuron takes part in acting at `places` (rows: points in m): the map's
  // activity from each place relative to its peak, the largest over the places.
  static Eigen::VectorXd InvolvementAt(const SpaceMap& map, const ActivityField& activity,
                                       const Points3& places);

 private:
  RewardField Field(const Eigen::VectorXd& log_reward) const;

  const SpaceMap* map_;
  RewardLearningOptions options_;
  std::unique_ptr<ValueField> smoother_;
  std::mt19937_64 rng_;
  Eigen::VectorXd log_start_;
  Eigen::VectorXd log_reward_;
  Eigen::VectorXd pending_;  // the last perturbation, empty when none is pending
  RewardField field_;
  int updates_ = 0;
};

}  // namespace bodyspace::learn
