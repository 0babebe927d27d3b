#include "plan/body_evaluator.h"

#include <cmath>

#include "io/error.h"

namespace bodyspace::plan {

namespace {
// tanh(x) = 1 - 2 / (exp(2x) + 1) through Eigen's vectorised exp: the units of a layer at the
// vector width, where std::tanh costs as much as the layer's products. Absolute error a few
// 1e-16; exp's overflow and underflow give the right limits +-1.
void TanhInPlace(Eigen::VectorXd* a) { a->array() = 1.0 - 2.0 / ((2.0 * a->array()).exp() + 1.0); }
}  // namespace

BodyEvaluator::BodyEvaluator(const learn::BodyModel& model) {
  if (model.empty() || model.num_inputs() != 6) {
    throw Error("body model" + (model.arm().empty() ? std::string() : " of " + model.arm()) +
                ": expected a trained network with 6 joint inputs");
  }
  const learn::Mlp& mlp = model.mlp();
  num_outputs_ = model.num_outputs();
  has_flange_ = model.HasFlange();
  for (int i = 0; i < mlp.num_layers(); ++i) {
    Layer l;
    l.w = mlp.layer(i).weights;
    l.b = mlp.layer(i).biases;
    l.tanh = i + 1 < mlp.num_layers();
    layers_.push_back(std::move(l));
  }
  // Fold x_n = (q - offset) / scale into the first layer: W x_n + b = (W / scale) q + b - W
  // off/scale.
  Layer& first = layers_.front();
  const Eigen::VectorXd inv_scale = model.input_scale().cwiseInverse();
  first.b -= first.w * (model.input_offset().cwiseProduct(inv_scale));
  first.w = first.w * inv_scale.asDiagonal();
  // And s = y * scale + offset into the last.
  Layer& last = layers_.back();
  last.w = model.output_scale().asDiagonal() * last.w;
  last.b = model.output_scale().cwiseProduct(last.b) + model.output_offset();
  for (auto& l : layers_) {
    l.a.resize(l.w.rows());
    l.d.resize(l.w.rows(), 6);
  }
  for (int k = 0; k < 6; ++k) {
    domain_lower_[k] = model.domain_lower().size() == 6 ? model.domain_lower()[k] : -M_PI;
    domain_upper_[k] = model.domain_upper().size() == 6 ? model.domain_upper()[k] : M_PI;
  }
}

void BodyEvaluator::Evaluate(const Eigen::Matrix<double, 6, 1>& q, Eigen::VectorXd* outputs,
                             Eigen::Matrix<double, Eigen::Dynamic, 6>* jacobian) {
  // Forward pass carrying d(activation)/dq alongside (eq. 2 of the paper, g' = 1 - tanh^2).
  Layer& l0 = layers_.front();
  l0.a.noalias() = l0.w * q;
  l0.a += l0.b;
  l0.d = l0.w;
  for (std::size_t i = 0; i < layers_.size(); ++i) {
    Layer& l = layers_[i];
    if (i > 0) {
      const Layer& prev = layers_[i - 1];
      l.a.noalias() = l.w * prev.a;
      l.a += l.b;
      l.d.noalias() = l.w * prev.d;
    }
    if (l.tanh) {
      TanhInPlace(&l.a);
      l.d.array().colwise() *= 1.0 - l.a.array().square();
    }
  }
  *outputs = layers_.back().a;
  *jacobian = layers_.back().d;
}

Eigen::VectorXd BodyEvaluator::Outputs(const Eigen::Matrix<double, 6, 1>& q) {
  // The activations alone: the same arithmetic as Evaluate's (the Jacobian never feeds back into
  // them), at a sixth of its cost. PMP records the path's TCP with it at every step.
  for (std::size_t i = 0; i < layers_.size(); ++i) {
    Layer& l = layers_[i];
    if (i == 0) {
      l.a.noalias() = l.w * q;
    } else {
      l.a.noalias() = l.w * layers_[i - 1].a;
    }
    l.a += l.b;
    if (l.tanh) TanhInPlace(&l.a);
  }
  return layers_.back().a;
}

}  // namespace bodyspace::plan
