#include "learn/space_activity.h"

#include <cassert>
#include <cmath>
#include <limits>
#include <sstream>

namespace bodyspace::learn {

const char* ToString(ActivityKernel kernel) {
  switch (kernel) {
    case ActivityKernel::kGaussian:
      return "gaussian";
    case ActivityKernel::kExponential:
      return "exponential";
  }
  return "unknown";
}

bool ParseActivityKernel(const std::string& text, ActivityKernel* kernel) {
  for (ActivityKernel k : {ActivityKernel::kGaussian, ActivityKernel::kExponential}) {
    if (text == ToString(k)) {
      *kernel = k;
      return true;
    }
  }
  return false;
}

bool ActivityOptions::IsValid(std::string* error) const {
  std::ostringstream s;
  if (!(sigma_s > 0.0 && std::isfinite(sigma_s))) {
    s << "sigma_s = " << sigma_s << ": must be a positive length (m)";
  } else if (!(exponential_gain > 0.0 && std::isfinite(exponential_gain))) {
    s << "exponential_gain = " << exponential_gain << ": must be positive";
  } else if (!(exponential_length > 0.0 && std::isfinite(exponential_length))) {
    s << "exponential_length = " << exponential_length << ": must be a positive length (m)";
  } else {
    return true;
  }
  if (error != nullptr) *error = s.str();
  return false;
}

ActivityField::ActivityField(const ActivityOptions& options) : options_(options) {
  assert(options.IsValid(nullptr));
}

double ActivityField::Kernel(double distance) const {
  switch (options_.kernel) {
    case ActivityKernel::kGaussian: {
      const double s = options_.sigma_s;
      return std::exp(-distance * distance / (2.0 * s * s)) / (std::sqrt(2.0 * M_PI) * s);
    }
    case ActivityKernel::kExponential:
      return options_.exponential_gain * std::exp(-distance / options_.exponential_length);
  }
  return 0.0;
}

double ActivityField::Distance(const Eigen::Vector3d& a, const Eigen::Vector3d& b) const {
  return options_.planar ? (a.head<2>() - b.head<2>()).norm() : (a - b).norm();
}

Eigen::MatrixXd ActivityField::PerInput(const SpaceMap& map, const Points3& inputs) const {
  Eigen::MatrixXd x(map.num_neurons(), inputs.rows());
  for (Eigen::Index j = 0; j < inputs.rows(); ++j) {
    const Eigen::Vector3d s = inputs.row(j).transpose();
    for (int i = 0; i < map.num_neurons(); ++i) x(i, j) = Kernel(Distance(map.weight(i), s));
  }
  return x;
}

Eigen::VectorXd ActivityField::Summed(const SpaceMap& map, const Points3& inputs,
                                      double radius) const {
  Eigen::VectorXd x = Eigen::VectorXd::Zero(map.num_neurons());
  for (Eigen::Index j = 0; j < inputs.rows(); ++j) {
    const Eigen::Vector3d s = inputs.row(j).transpose();
    for (int i = 0; i < map.num_neurons(); ++i) {
      const double d = Distance(map.weight(i), s);
      if (d <= radius) x[i] += Kernel(d);
    }
  }
  return x;
}

std::vector<int> ActivityField::Winners(const SpaceMap& map, const Points3& inputs) const {
  std::vector<int> winners(static_cast<size_t>(inputs.rows()), -1);
  for (Eigen::Index j = 0; j < inputs.rows(); ++j) {
    const Eigen::Vector3d s = inputs.row(j).transpose();
    // Both kernels fall monotonically with distance, so the most active neuron is the nearest;
    // comparing distances also holds where the Gaussian underflows to zero.
    double best = std::numeric_limits<double>::infinity();
    for (int i = 0; i < map.num_neurons(); ++i) {
      const double d = Distance(map.weight(i), s);
      if (d < best) {
        best = d;
        winners[j] = i;
      }
    }
  }
  return winners;
}

}  // namespace bodyspace::learn
