#include "learn/body_model.h"

#include <cassert>

#include "io/error.h"
#include "io/manifest.h"

namespace bodyspace::learn {

const char* ToString(BodyOutputs outputs) {
  switch (outputs) {
    case BodyOutputs::kTcp:
      return "tcp";
    case BodyOutputs::kTcpAndFlange:
      return "tcp+flange";
  }
  return "unknown";
}

bool ParseBodyOutputs(const std::string& text, BodyOutputs* outputs) {
  if (text == "tcp") {
    *outputs = BodyOutputs::kTcp;
  } else if (text == "tcp+flange") {
    *outputs = BodyOutputs::kTcpAndFlange;
  } else {
    return false;
  }
  return true;
}

int NumBodyOutputs(BodyOutputs outputs) { return outputs == BodyOutputs::kTcp ? 3 : 6; }

std::vector<std::string> BodyOutputNames(BodyOutputs outputs) {
  std::vector<std::string> names = {"tcp_x", "tcp_y", "tcp_z"};
  if (outputs == BodyOutputs::kTcpAndFlange) {
    names.insert(names.end(), {"flange_x", "flange_y", "flange_z"});
  }
  return names;
}

BodyModel::BodyModel(Mlp mlp, Eigen::VectorXd input_offset, Eigen::VectorXd input_scale,
                     Eigen::VectorXd output_offset, Eigen::VectorXd output_scale,
                     Eigen::VectorXd domain_lower, Eigen::VectorXd domain_upper,
                     std::vector<std::string> output_names, std::string arm)
    : mlp_(std::move(mlp)),
      input_offset_(std::move(input_offset)),
      input_scale_(std::move(input_scale)),
      output_offset_(std::move(output_offset)),
      output_scale_(std::move(output_scale)),
      domain_lower_(std::move(domain_lower)),
      domain_upper_(std::move(domain_upper)),
      output_names_(std::move(output_names)),
      arm_(std::move(arm)) {
  assert(input_offset_.size() == mlp_.inputs() && input_scale_.size() == mlp_.inputs());
  assert(output_offset_.size() == mlp_.outputs() && output_scale_.size() == mlp_.outputs());
  assert(static_cast<int>(output_names_.size()) == mlp_.outputs());
}

bool BodyModel::HasFlange() const {
  return output_names_.size() >= 6 && output_names_[3] == "flange_x";
}

BodyModel BodyModel::FromData(const io::BodyModelData& data, const std::string& source) {
  io::ValidateBodyModel(data, source);
  MlpShape shape;
  shape.inputs = static_cast<int>(data.input_names.size());
  shape.outputs = static_cast<int>(data.output_names.size());
  shape.hidden.clear();
  for (size_t l = 0; l + 1 < data.layers.size(); ++l) {
    shape.hidden.push_back(static_cast<int>(data.layers[l].weights.rows()));
  }
  Mlp mlp(shape);
  for (size_t l = 0; l < data.layers.size(); ++l) {
    mlp.mutable_layer(static_cast<int>(l)).weights = data.layers[l].weights;
    mlp.mutable_layer(static_cast<int>(l)).biases = data.layers[l].biases;
  }
  return BodyModel(std::move(mlp), data.input_offset, data.input_scale, data.output_offset,
                   data.output_scale, data.domain_lower, data.domain_upper, data.output_names,
                   data.arm);
}

io::BodyModelData BodyModel::ToData() const {
  io::BodyModelData d;
  d.arm = arm_;
  for (int i = 0; i < num_inputs(); ++i) d.input_names.push_back("q" + std::to_string(i + 1));
  d.output_names = output_names_;
  d.input_offset = input_offset_;
  d.input_scale = input_scale_;
  d.output_offset = output_offset_;
  d.output_scale = output_scale_;
  d.domain_lower = domain_lower_;
  d.domain_upper = domain_upper_;
  for (int l = 0; l < mlp_.num_layers(); ++l) {
    d.layers.push_back({l + 1 < mlp_.num_layers() ? "tanh" : "linear", mlp_.layer(l).weights,
                        mlp_.layer(l).biases});
  }
  return d;
}

BodyModel BodyModel::Load(const std::filesystem::path& path) {
  if (std::filesystem::is_directory(path)) {
    io::ReadAndVerifyArtifact(path, "body-model");
    const std::filesystem::path file = path / io::kBodyModelFileName;
    return FromData(io::ReadBodyModel(file.string()), file.string());
  }
  return FromData(io::ReadBodyModel(path.string()), path.string());
}

bool BodyModel::InDomain(const Eigen::VectorXd& q, double tolerance) const {
  return q.size() == domain_lower_.size() &&
         (q.array() >= domain_lower_.array() - tolerance).all() &&
         (q.array() <= domain_upper_.array() + tolerance).all();
}

Eigen::MatrixXd BodyModel::Normalize(const Eigen::MatrixXd& q) const {
  assert(q.rows() == num_inputs());
  return ((q.colwise() - input_offset_).array().colwise() / input_scale_.array()).matrix();
}

Eigen::MatrixXd BodyModel::Denormalize(Eigen::MatrixXd y) const {
  y.array().colwise() *= output_scale_.array();
  y.colwise() += output_offset_;
  return y;
}

void BodyModel::ScaleJacobians(Eigen::MatrixXd* jacobians) const {
  // ds/dq = diag(output_scale) dy/dx diag(1 / input_scale).
  const int in = num_inputs();
  jacobians->array().colwise() *= output_scale_.array();
  for (Eigen::Index c = 0; c < jacobians->cols(); ++c) {
    jacobians->col(c) /= input_scale_(c % in);
  }
}

Eigen::VectorXd BodyModel::Predict(const Eigen::VectorXd& q) const { return PredictBatch(q); }

Eigen::MatrixXd BodyModel::Jacobian(const Eigen::VectorXd& q) const { return JacobianBatch(q); }

void BodyModel::PredictWithJacobian(const Eigen::VectorXd& q, Eigen::VectorXd* outputs,
                                    Eigen::MatrixXd* jacobian) const {
  Eigen::MatrixXd s;
  PredictWithJacobianBatch(q, &s, jacobian);
  *outputs = s.col(0);
}

Eigen::MatrixXd BodyModel::PredictBatch(const Eigen::MatrixXd& q) const {
  return Denormalize(mlp_.Forward(Normalize(q)));
}

Eigen::MatrixXd BodyModel::JacobianBatch(const Eigen::MatrixXd& q) const {
  Eigen::MatrixXd jac = mlp_.InputJacobians(Normalize(q));
  ScaleJacobians(&jac);
  return jac;
}

void BodyModel::PredictWithJacobianBatch(const Eigen::MatrixXd& q, Eigen::MatrixXd* outputs,
                                         Eigen::MatrixXd* jacobians) const {
  Eigen::MatrixXd y;
  mlp_.ForwardWithInputJacobians(Normalize(q), &y, jacobians);
  *outputs = Denormalize(std::move(y));
  ScaleJacobians(jacobians);
}

}  // namespace bodyspace::learn
