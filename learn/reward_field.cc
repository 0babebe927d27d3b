#include "learn/reward_field.h"

#include <cassert>
#include <cmath>
#include <sstream>

#include "io/error.h"

namespace bodyspace::learn {

bool RewardOptions::IsValid(std::string* error) const {
  std::ostringstream s;
  if (!(sigma_r > 0.0 && std::isfinite(sigma_r))) {
    s << "sigma_r = " << sigma_r << ": must be a positive length (m)";
  } else if (!(r_c >= 0.0 && std::isfinite(r_c))) {
    s << "r_c = " << r_c << ": must be finite and >= 0";
  } else {
    return true;
  }
  if (error != nullptr) *error = s.str();
  return false;
}

RewardField::RewardField(Eigen::VectorXd values) : values_(std::move(values)) {
  Require(values_.allFinite() && (values_.array() >= 0.0).all(), "RewardField",
          "rewards must be finite and non-negative");
}

RewardField RewardField::Default(const SpaceMap& map, double robot_y,
                                 const RewardOptions& options) {
  assert(options.IsValid(nullptr));
  Require(std::isfinite(robot_y), "RewardField", "the robot's y must be finite");
  Eigen::VectorXd r(map.num_neurons());
  const double inv = 1.0 / (2.0 * options.sigma_r * options.sigma_r);
  for (int i = 0; i < map.num_neurons(); ++i) {
    const double dy = map.weights()(i, 1) - robot_y;
    r[i] = std::exp(-dy * dy * inv) + options.r_c;
  }
  // Z: the rewards sum to one. (r_c = 0 and a robot far from every neuron could underflow
  // every term; a map is never that far from its own robot.)
  const double z = r.sum();
  Require(z > 0.0, "RewardField", "every reward underflowed; is robot_y in metres?");
  return RewardField(r / z);
}

double RewardField::At(const SpaceMap& map, const Eigen::Vector3d& p) const {
  assert(map.num_neurons() == size());
  return values_[map.Nearest(p)];
}

int RewardField::BestNeuron() const {
  Eigen::Index best = -1;
  if (values_.size() > 0) values_.maxCoeff(&best);
  return static_cast<int>(best);
}

}  // namespace bodyspace::learn
