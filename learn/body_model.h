#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <vector>

#include "io/body_model_format.h"
#include "learn/mlp.h"

namespace bodyspace::learn {

// Which points the body model predicts.
enum class BodyOutputs {
  kTcp,           // the paper's net: the tool centre point (3 outputs)
  kTcpAndFlange,  // TCP and flange point (6 outputs): their difference gives the gripper axis,
                  // which the planner needs to hold the gripper vertical
};
const char* ToString(BodyOutputs outputs);  // "tcp", "tcp+flange"
bool ParseBodyOutputs(const std::string& text, BodyOutputs* outputs);
int NumBodyOutputs(BodyOutputs outputs);
std::vector<std::string> BodyOutputNames(BodyOutputs outputs);

// The learnt internal model of an arm's body (Bhat & Mohan 2018, "Acquisition of the Internal
// Body Model"): a network from joint angles to world positions, with the input and output
// scaling folded in, so callers work in rad and m only. Jacobians are analytic (eq. 2).
//
// Batched calls take joint angles as columns (inputs x N). Thread-safe for concurrent const use.
class BodyModel {
 public:
  BodyModel() = default;
  // Takes a trained network and its scaling: the network sees (q - input_offset) / input_scale
  // and the model returns output_offset + output_scale * net.
  BodyModel(Mlp mlp, Eigen::VectorXd input_offset, Eigen::VectorXd input_scale,
            Eigen::VectorXd output_offset, Eigen::VectorXd output_scale,
            Eigen::VectorXd domain_lower, Eigen::VectorXd domain_upper,
            std::vector<std::string> output_names, std::string arm = "");

  // Conversion to and from the stored form; FromData validates and throws Error naming source.
  static BodyModel FromData(const io::BodyModelData& data, const std::string& source);
  io::BodyModelData ToData() const;
  // Reads a "body-model" artifact directory (manifest verified) or a bare weights file.
  static BodyModel Load(const std::filesystem::path& artifact_or_file);

  bool empty() const { return mlp_.num_layers() == 0; }
  int num_inputs() const { return mlp_.inputs(); }
  int num_outputs() const { return mlp_.outputs(); }
  // Whether outputs 3..5 are the flange point (after the TCP in 0..2).
  bool HasFlange() const;
  const std::string& arm() const { return arm_; }
  const std::vector<std::string>& output_names() const { return output_names_; }
  const Mlp& mlp() const { return mlp_; }
  const Eigen::VectorXd& input_offset() const { return input_offset_; }
  const Eigen::VectorXd& input_scale() const { return input_scale_; }
  const Eigen::VectorXd& output_offset() const { return output_offset_; }
  const Eigen::VectorXd& output_scale() const { return output_scale_; }
  // The joint range of the training data (rad): outside it the model extrapolates.
  const Eigen::VectorXd& domain_lower() const { return domain_lower_; }
  const Eigen::VectorXd& domain_upper() const { return domain_upper_; }
  bool InDomain(const Eigen::VectorXd& q, double tolerance = 0) const;

  // Outputs (m, world frame) at joint angles q (rad).
  Eigen::VectorXd Predict(const Eigen::VectorXd& q) const;
  // d output / d q (outputs x inputs, m/rad), scaling included.
  Eigen::MatrixXd Jacobian(const Eigen::VectorXd& q) const;
  void PredictWithJacobian(const Eigen::VectorXd& q, Eigen::VectorXd* outputs,
                           Eigen::MatrixXd* jacobian) const;
  Eigen::Vector3d Tcp(const Eigen::VectorXd& q) const { return Predict(q).head<3>(); }

  // Batched: q is inputs x N; outputs are outputs x N; Jacobian block i (outputs x inputs) is
  // jacobians.middleCols(i * inputs, inputs).
  Eigen::MatrixXd PredictBatch(const Eigen::MatrixXd& q) const;
  Eigen::MatrixXd JacobianBatch(const Eigen::MatrixXd& q) const;
  void PredictWithJacobianBatch(const Eigen::MatrixXd& q, Eigen::MatrixXd* outputs,
                                Eigen::MatrixXd* jacobians) const;

 private:
  Eigen::MatrixXd Normalize(const Eigen::MatrixXd& q) const;
  Eigen::MatrixXd Denormalize(Eigen::MatrixXd y) const;
  void ScaleJacobians(Eigen::MatrixXd* jacobians) const;

  Mlp mlp_;
  Eigen::VectorXd input_offset_, input_scale_, output_offset_, output_scale_;
  Eigen::VectorXd domain_lower_, domain_upper_;
  std::vector<std::string> output_names_;
  std::string arm_;
};

}  // namespace bodyspace::learn
