#pragma once

#include <Eigen/Core>
#include <vector>

#include "learn/body_model.h"

namespace bodyspace::plan {

// The learnt body model laid out for the inner loop of the internal simulation: the network's
// layers with the input / output scaling folded into the first and last layer, and scratch
// buffers sized once, so that one evaluation of the outputs and their Jacobian allocates
// nothing. PMP evaluates the model hundreds of times per reach; the generic learn::BodyModel API
// (dynamic matrices per call) costs several times more than the arithmetic there.
// Not thread-safe (scratch buffers): use one per thread.
class BodyEvaluator {
 public:
  explicit BodyEvaluator(const learn::BodyModel& model);

  int num_outputs() const { return num_outputs_; }
  bool has_flange() const { return has_flange_; }
  const Eigen::Matrix<double, 6, 1>& domain_lower() const { return domain_lower_; }
  const Eigen::Matrix<double, 6, 1>& domain_upper() const { return domain_upper_; }

  // Outputs (world m) and their Jacobian with respect to the joint angles (m/rad).
  void Evaluate(const Eigen::Matrix<double, 6, 1>& q, Eigen::VectorXd* outputs,
                Eigen::Matrix<double, Eigen::Dynamic, 6>* jacobian);
  Eigen::VectorXd Outputs(const Eigen::Matrix<double, 6, 1>& q);

 private:
  struct Layer {
    Eigen::MatrixXd w;  // units x inputs
    Eigen::VectorXd b;
    bool tanh = true;
    Eigen::VectorXd a;                     // scratch: activation
    Eigen::Matrix<double, Eigen::Dynamic, 6> d;  // scratch: d activation / d q
  };
  std::vector<Layer> layers_;
  int num_outputs_ = 0;
  bool has_flange_ = false;
  Eigen::Matrix<double, 6, 1> domain_lower_, domain_upper_;
};

}  // namespace bodyspace::plan
