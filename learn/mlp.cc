#include "learn/mlp.h"

#include <cassert>
#include <cmath>
#include <random>

namespace bodyspace::learn {

bool MlpShape::IsValid(std::string* error) const {
  auto fail = [&](const std::string& what) {
    if (error) *error = what;
    return false;
  };
  if (inputs < 1) return fail("MlpShape.inputs = " + std::to_string(inputs) + ": must be >= 1");
  if (outputs < 1) {
    return fail("MlpShape.outputs = " + std::to_string(outputs) + ": must be >= 1");
  }
  for (size_t i = 0; i < hidden.size(); ++i) {
    if (hidden[i] < 1) {
      return fail("MlpShape.hidden[" + std::to_string(i) + "] = " + std::to_string(hidden[i]) +
                  ": must be >= 1");
    }
  }
  return true;
}

int MlpShape::NumParameters() const {
  int n = 0;
  int fan_in = inputs;
  for (int units : hidden) {
    n += units * (fan_in + 1);
    fan_in = units;
  }
  return n + outputs * (fan_in + 1);
}

Mlp::Mlp(const MlpShape& shape) : shape_(shape) {
  assert(shape.IsValid(nullptr));
  int fan_in = shape.inputs;
  std::vector<int> units = shape.hidden;
  units.push_back(shape.outputs);
  for (int u : units) {
    layers_.push_back({Eigen::MatrixXd::Zero(u, fan_in), Eigen::VectorXd::Zero(u)});
    fan_in = u;
  }
  ComputeOffsets();
}

void Mlp::ComputeOffsets() {
  offsets_.assign(1, 0);
  for (const MlpLayer& l : layers_) {
    offsets_.push_back(offsets_.back() +
                       static_cast<int>(l.weights.rows() * (l.weights.cols() + 1)));
  }
}

Eigen::VectorXd Mlp::GetParameters() const {
  Eigen::VectorXd p(NumParameters());
  for (int l = 0; l < num_layers(); ++l) {
    const MlpLayer& layer = layers_[l];
    const int fan_in = static_cast<int>(layer.weights.cols());
    Eigen::Map<Eigen::MatrixXd> block(p.data() + offsets_[l], fan_in + 1, layer.weights.rows());
    block.topRows(fan_in) = layer.weights.transpose();
    block.row(fan_in) = layer.biases.transpose();
  }
  return p;
}

void Mlp::SetParameters(const Eigen::VectorXd& p) {
  assert(p.size() == NumParameters());
  for (int l = 0; l < num_layers(); ++l) {
    MlpLayer& layer = layers_[l];
    const int fan_in = static_cast<int>(layer.weights.cols());
    Eigen::Map<const Eigen::MatrixXd> block(p.data() + offsets_[l], fan_in + 1,
                                            layer.weights.rows());
    layer.weights = block.topRows(fan_in).transpose();
    layer.biases = block.row(fan_in).transpose();
  }
}

void Mlp::InitializeRandom(std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  for (int l = 0; l < num_layers(); ++l) {
    MlpLayer& layer = layers_[l];
    const int units = static_cast<int>(layer.weights.rows());
    const int fan_in = static_cast<int>(layer.weights.cols());
    const bool hidden = l + 1 < num_layers();
    for (int j = 0; j < units; ++j) {
      for (int i = 0; i < fan_in; ++i) layer.weights(j, i) = uniform(rng);
      layer.biases(j) = uniform(rng);
    }
    if (hidden) {
      // Nguyen-Widrow: rows of norm beta = 0.7 units^(1/fan_in), biases spread over
      // [-beta, beta] so that the units' linear regions tile the input cube.
      const double beta = 0.7 * std::pow(static_cast<double>(units), 1.0 / fan_in);
      for (int j = 0; j < units; ++j) {
        const double norm = layer.weights.row(j).norm();
        if (norm > 0) layer.weights.row(j) *= beta / norm;
        const double spread = units > 1 ? 2.0 * j / (units - 1) - 1.0 : 0.0;
        layer.biases(j) = beta * spread * (layer.weights(j, 0) >= 0 ? 1.0 : -1.0);
      }
    } else {
      const double scale = 1.0 / std::sqrt(static_cast<double>(fan_in));
      layer.weights *= scale;
      layer.biases *= scale;
    }
  }
}

Eigen::MatrixXd Mlp::Forward(const Eigen::MatrixXd& x) const {
  assert(x.rows() == inputs());
  Eigen::MatrixXd a = x;
  for (int l = 0; l < num_layers(); ++l) {
    Eigen::MatrixXd z = layers_[l].weights * a;
    z.colwise() += layers_[l].biases;
    if (l + 1 < num_layers()) z = z.array().tanh();
    a.swap(z);
  }
  return a;
}

Eigen::MatrixXd Mlp::Forward(const Eigen::MatrixXd& x, MlpActivations* act) const {
  assert(x.rows() == inputs());
  act->layer_outputs.resize(num_layers());
  const Eigen::MatrixXd* a = &x;
  for (int l = 0; l < num_layers(); ++l) {
    Eigen::MatrixXd& z = act->layer_outputs[l];
    z.noalias() = layers_[l].weights * *a;
    z.colwise() += layers_[l].biases;
    if (l + 1 < num_layers()) z = z.array().tanh();
    a = &z;
  }
  return act->layer_outputs.back();
}

namespace {

// Input Jacobians from a forward pass's activations: for each input i, push the unit vector e_i
// through the linearised network (one matrix product per layer over all samples at once).
Eigen::MatrixXd JacobiansFrom(const Mlp& mlp, const MlpActivations& act, Eigen::Index n) {
  const int in = mlp.inputs();
  const int out = mlp.outputs();
  const int layers = mlp.num_layers();
  std::vector<Eigen::ArrayXXd> slopes(layers - 1);
  for (int l = 0; l + 1 < layers; ++l) {
    slopes[l] = 1.0 - act.layer_outputs[l].array().square();  // g' = 1 - tanh^2
  }
  Eigen::MatrixXd jac(out, n * in);
  Eigen::MatrixXd v, w;
  for (int i = 0; i < in; ++i) {
    const Eigen::VectorXd& column = mlp.layer(0).weights.col(i);
    if (layers == 1) {
      for (Eigen::Index s = 0; s < n; ++s) jac.col(s * in + i) = column;
      continue;
    }
    v = (slopes[0].colwise() * column.array()).matrix();
    for (int l = 1; l + 1 < layers; ++l) {
      w.noalias() = mlp.layer(l).weights * v;
      v = (w.array() * slopes[l]).matrix();
    }
    w.noalias() = mlp.layer(layers - 1).weights * v;
    for (Eigen::Index s = 0; s < n; ++s) jac.col(s * in + i) = w.col(s);
  }
  return jac;
}

}  // namespace

Eigen::MatrixXd Mlp::InputJacobians(const Eigen::MatrixXd& x) const {
  MlpActivations act;
  Forward(x, &act);
  return JacobiansFrom(*this, act, x.cols());
}

void Mlp::ForwardWithInputJacobians(const Eigen::MatrixXd& x, Eigen::MatrixXd* outputs,
                                    Eigen::MatrixXd* jacobians) const {
  MlpActivations act;
  *outputs = Forward(x, &act);
  *jacobians = JacobiansFrom(*this, act, x.cols());
}

Eigen::MatrixXd Mlp::ParameterJacobian(const Eigen::VectorXd& x) const {
  MlpActivations act;
  Forward(x, &act);
  const int layers = num_layers();
  Eigen::MatrixXd jac = Eigen::MatrixXd::Zero(outputs(), NumParameters());
  for (int k = 0; k < outputs(); ++k) {
    // delta = d output_k / d (net input of layer l), walked from the output back.
    Eigen::VectorXd delta = Eigen::VectorXd::Unit(outputs(), k);
    for (int l = layers - 1; l >= 0; --l) {
      const Eigen::VectorXd& a = l == 0 ? x : Eigen::VectorXd(act.layer_outputs[l - 1]);
      const int fan_in = static_cast<int>(a.size());
      for (int j = 0; j < delta.size(); ++j) {
        const int base = offsets_[l] + j * (fan_in + 1);
        jac.row(k).segment(base, fan_in) = delta(j) * a.transpose();
        jac(k, base + fan_in) = delta(j);
      }
      if (l > 0) {
        delta = (layers_[l].weights.transpose() * delta).array() *
                (1.0 - act.layer_outputs[l - 1].array().square());
      }
    }
  }
  return jac;
}

}  // namespace bodyspace::learn
