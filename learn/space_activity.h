#pragma once

#include <Eigen/Core>
#include <limits>
#include <string>
#include <vector>

#include "learn/space_map.h"

namespace bodyspace::learn {

// The sensory-driven neural field of a space map: how strongly each neuron responds to
// perceived 3-D inputs (object centroids, m).
enum class ActivityKernel {
  // Bhat & Mohan 2018, "Localization of an Empty Area": x_i = exp(-d^2 / 2 sigma_s^2) /
  // (sqrt(2 pi) sigma_s). (The paper prints the prefactor as 1/sqrt(2 pi sigma_s), a misplaced
  // bracket: only sqrt(2 pi) sigma_s normalises the Gaussian.)
  kGaussian,
  // The original system's code: gain * exp(-d / length).
  kExponential,
};
const char* ToString(ActivityKernel kernel);
bool ParseActivityKernel(const std::string& text, ActivityKernel* kernel);

struct ActivityOptions {
  ActivityKernel kernel = ActivityKernel::kGaussian;
  // Gaussian width sigma_s, m. The paper gives no value. 0.04 m is about a map's median edge:
  // an object excites its best unit and the ring of its lateral neighbours (e^-1/2 of the peak
  // one edge away) and hardly anything beyond two edges (e^-2), so activity marks occupied
  // places at the map's own resolution.
  double sigma_s = 0.04;
  // Exponential kernel: gain (activity at d = 0) and decay length, m (original code: 5.64,
  // 100 mm).
  double exponential_gain = 5.64;
  double exponential_length = 0.1;
  // Distances on the tray only (x, y), ignoring height: right for places on the tray (empty
  // area), where a neuron above an object is as occupied as one beside it. false: 3-D, as the
  // paper writes it.
  bool planar = false;

  bool IsValid(std::string* error) const;
};

class ActivityField {
 public:
  // `options` must be valid.
  explicit ActivityField(const ActivityOptions& options = {});

  const ActivityOptions& options() const { return options_; }
  // The kernel at a distance (m).
  double Kernel(double distance) const;
  double Distance(const Eigen::Vector3d& a, const Eigen::Vector3d& b) const;

  // N x M: activity of neuron i for input j.
  Eigen::MatrixXd PerInput(const SpaceMap& map, const Points3& inputs) const;
  // Activity of every neuron summed over the inputs within `radius` (m) of it (the paper's
  // empty-area sum over objects within the threshold T); infinity: all inputs.
  Eigen::VectorXd Summed(const SpaceMap& map, const Points3& inputs,
                         double radius = std::numeric_limits<double>::infinity()) const;
  // The most active neuron for every input.
  std::vector<int> Winners(const SpaceMap& map, const Points3& inputs) const;

 private:
  ActivityOptions options_;
};

}  // namespace bodyspace::learn
