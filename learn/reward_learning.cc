#include "learn/reward_learning.h"

#include <algorithm>
#include <cmath>

#include "io/error.h"

namespace bodyspace::learn {

bool RewardLearningOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& what) {
    if (error != nullptr) *error = what;
    return false;
  };
  if (!(exploration > 0.0 && exploration <= 3.0)) return fail("exploration: must be in (0, 3]");
  if (!(learning_rate > 0.0 && learning_rate <= 10.0))
    return fail("learning_rate: must be in (0, 10]");
  if (!(smoothing > 0.0 && smoothing <= 100.0)) return fail("smoothing: must be in (0, 100]");
  if (!(max_log_change > 0.0 && max_log_change <= 20.0))
    return fail("max_log_change: must be in (0, 20]");
  if (!(floor >= 0.0 && floor < 1.0)) return fail("floor: must be in [0, 1)");
  return true;
}

RewardLearner::RewardLearner(const SpaceMap& map, const RewardField& start,
                             const RewardLearningOptions& options)
    : map_(&map), options_(options), rng_(options.seed) {
  std::string error;
  Require(options.IsValid(&error), "RewardLearner", error);
  Require(start.size() == map.num_neurons(), "RewardLearner",
          "the starting field has " + std::to_string(start.size()) + " values for a map of " +
              std::to_string(map.num_neurons()) + " neurons");
  Require((start.values().array() > 0.0).all(), "RewardLearner",
          "the starting field must be positive everywhere (its log is learnt)");
  ValueFieldOptions smoothing;
  smoothing.screening = options.smoothing;
  smoother_ = std::make_unique<ValueField>(map, smoothing);
  log_start_ = start.values().array().log();
  log_reward_ = log_start_;
  field_ = Field(log_reward_);
}

RewardLearner::~RewardLearner() = default;
RewardLearner::RewardLearner(RewardLearner&&) noexcept = default;
RewardLearner& RewardLearner::operator=(RewardLearner&&) noexcept = default;

RewardField RewardLearner::Field(const Eigen::VectorXd& log_reward) const {
  // Shifted by the maximum before exponentiating: only ratios matter, and exp stays finite.
  Eigen::VectorXd r = (log_reward.array() - log_reward.maxCoeff()).exp();
  r /= r.sum();
  const double low = options_.floor / static_cast<double>(r.size());
  r = r.cwiseMax(low);
  return RewardField(r / r.sum());
}

std::pair<RewardField, RewardField> RewardLearner::Explore() {
  std::normal_distribution<double> normal(0.0, 1.0);
  Eigen::VectorXd xi(map_->num_neurons());
  for (Eigen::Index i = 0; i < xi.size(); ++i) xi[i] = normal(rng_);
  Eigen::VectorXd e = smoother_->Solve(xi);
  const double rms = std::sqrt(e.squaredNorm() / static_cast<double>(e.size()));
  e /= rms > 0.0 ? rms : 1.0;
  pending_ = e;
  return {Field(log_reward_ + options_.exploration * e),
          Field(log_reward_ - options_.exploration * e)};
}

void RewardLearner::Learn(double advantage, const Eigen::VectorXd& involvement) {
  Require(pending_.size() > 0, "RewardLearner::Learn", "no probe drawn (call Explore first)");
  Require(involvement.size() == map_->num_neurons(), "RewardLearner::Learn",
          "involvement has " + std::to_string(involvement.size()) + " values for a map of " +
              std::to_string(map_->num_neurons()) + " neurons");
  Require(std::isfinite(advantage), "RewardLearner::Learn", "advantage is not finite");
  const Eigen::VectorXd step = options_.learning_rate * advantage / options_.exploration *
                               pending_.cwiseProduct(involvement.cwiseMax(0.0).cwiseMin(1.0));
  log_reward_ += step;
  const double bound = options_.max_log_change;
  log_reward_ = log_start_ + (log_reward_ - log_start_).cwiseMax(-bound).cwiseMin(bound);
  pending_.resize(0);
  field_ = Field(log_reward_);
  ++updates_;
}

Eigen::VectorXd RewardLearner::InvolvementAt(const SpaceMap& map, const ActivityField& activity,
                                             const Points3& places) {
  Eigen::VectorXd w = Eigen::VectorXd::Zero(map.num_neurons());
  if (places.rows() == 0) return w;
  const Eigen::MatrixXd x = activity.PerInput(map, places);
  for (Eigen::Index k = 0; k < x.cols(); ++k) {
    const double peak = x.col(k).maxCoeff();
    if (peak > 0.0) w = w.cwiseMax(x.col(k) / peak);
  }
  return w;
}

}  // namespace bodyspace::learn
