#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

namespace bodyspace::learn {

// Shape of a feed-forward network: tanh hidden layers, linear outputs (Bhat & Mohan 2018,
// eq. 1). The paper's body model is 6 -> 32 -> 41 -> 3.
struct MlpShape {
  int inputs = 6;
  std::vector<int> hidden = {32, 41};  // units per tanh layer, input side first
  int outputs = 3;

  bool IsValid(std::string* error) const;
  // Number of weights and biases.
  int NumParameters() const;
};

// One layer's affine map: activation(weights * a + biases), weights are units x inputs.
struct MlpLayer {
  Eigen::MatrixXd weights;
  Eigen::VectorXd biases;
};

// Everything a batched forward pass produces, kept so a Jacobian can reuse it. Samples are
// columns throughout (inputs x N), so every layer is one matrix product.
struct MlpActivations {
  std::vector<Eigen::MatrixXd> layer_outputs;  // per layer, units x N; the last is the output
};

// A multilayer perceptron with tanh hidden layers and a linear output layer.
//
// Parameter vector order (used by the trainer and its Jacobian): layer by layer from the input
// side; inside a layer unit by unit, each unit's incoming weights followed by its bias. With this
// order the derivative of an output with respect to one layer's parameters is the Kronecker
// product delta (x) [a; 1] of the back-propagated error and the layer's input, written in one
// contiguous run.
class Mlp {
 public:
  Mlp() = default;
  explicit Mlp(const MlpShape& shape);  // all parameters zero

  const MlpShape& shape() const { return shape_; }
  int inputs() const { return shape_.inputs; }
  int outputs() const { return shape_.outputs; }
  int num_layers() const { return static_cast<int>(layers_.size()); }
  const MlpLayer& layer(int i) const { return layers_[i]; }
  MlpLayer& mutable_layer(int i) { return layers_[i]; }
  // Offset of layer i's first parameter in the parameter vector.
  int ParameterOffset(int layer) const { return offsets_[layer]; }
  int NumParameters() const { return offsets_.back(); }

  Eigen::VectorXd GetParameters() const;
  void SetParameters(const Eigen::VectorXd& parameters);

  // Random initialisation: Nguyen & Widrow (1990) for the tanh layers (the rule MATLAB's
  // initnw uses, which spreads the units' active regions over inputs in [-1, 1]), uniform
  // +-1/sqrt(fan_in) for the linear output layer. Deterministic for a seed.
  void InitializeRandom(std::uint64_t seed);

  // Outputs for inputs (inputs x N), outputs x N.
  Eigen::MatrixXd Forward(const Eigen::MatrixXd& x) const;
  Eigen::MatrixXd Forward(const Eigen::MatrixXd& x, MlpActivations* activations) const;

  // d output / d input for each column of x (eq. 2 with g' = 1 - tanh^2): block i of the result
  // (outputs x inputs) is jacobians.middleCols(i * inputs, inputs).
  Eigen::MatrixXd InputJacobians(const Eigen::MatrixXd& x) const;
  // Both at once; the Jacobian reuses the forward pass's activations.
  void ForwardWithInputJacobians(const Eigen::MatrixXd& x, Eigen::MatrixXd* outputs,
                                 Eigen::MatrixXd* jacobians) const;

  // d output_k / d parameters for one input (outputs x NumParameters), by back-propagation of
  // each output. For tests and small problems; the trainer forms these rows blockwise itself.
  Eigen::MatrixXd ParameterJacobian(const Eigen::VectorXd& x) const;

 private:
  void ComputeOffsets();

  MlpShape shape_;
  std::vector<MlpLayer> layers_;
  std::vector<int> offsets_ = {0};
};

}  // namespace bodyspace::learn
