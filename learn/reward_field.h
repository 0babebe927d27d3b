#pragma once

#include <Eigen/Core>
#include <string>

#include "learn/space_map.h"

namespace bodyspace::learn {

// The default reward field of Bhat & Mohan 2018 ("Spatiotemporal Reward Field Dynamics"):
//   R_i = (exp(-(y_i - Y)^2 / (2 sigma_R^2)) + R_c) / Z,   sum_i R_i = 1,
// with y_i the y of neuron i's weight and Y the y of the robot (its base in the world frame).
// A robot earns most for acting near its own side of the cell and at least R_c / Z anywhere it
// reaches, so each arm works its unshared side first and enters the shared band last.
struct RewardOptions {
  // Width of the preference for the robot's side, m. The paper gives no value; its Fig. 4
  // shows each arm's reward falling across the whole tray. 0.5 m: the bases stand at
  // y = +0.673 (TX90L) and -0.912 (RX130B), 0.2-1.3 m from the neurons of their maps, and the
  // Gaussian term then falls from about 0.9 to 0.15 across the TX map and from 0.5 to 0.04
  // across the RX map, so both arms rank objects over their whole maps (a quarter metre would
  // leave the RX's reward flat), while R_c keeps every reachable neuron worth acting on.
  double sigma_r = 0.5;
  // Constant minimum reward for acting at all, relative to the Gaussian's peak of 1 (paper: 1).
  double r_c = 1.0;

  bool IsValid(std::string* error) const;
};

class RewardField {
 public:
  RewardField() = default;
  // Any non-negative per-neuron reward (e.g. a learnt one).
  explicit RewardField(Eigen::VectorXd values);
  // The paper's default field for a robot at y = robot_y (m). `options` must be valid.
  static RewardField Default(const SpaceMap& map, double robot_y,
                             const RewardOptions& options = {});

  const Eigen::VectorXd& values() const { return values_; }
  int size() const { return static_cast<int>(values_.size()); }
  double operator[](int neuron) const { return values_[neuron]; }
  double Sum() const { return values_.sum(); }
  // Reward for acting at `p`: that of its best-matching unit in `map`.
  double At(const SpaceMap& map, const Eigen::Vector3d& p) const;
  int BestNeuron() const;

 private:
  Eigen::VectorXd values_;
};

}  // namespace bodyspace::learn
