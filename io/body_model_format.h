#pragma once

#include <Eigen/Core>
#include <istream>
#include <ostream>
#include <string>
#include <vector>

namespace bodyspace::io {

inline constexpr const char* kBodyModelFormat = "bodyspace.body-model/1";
// The weights file inside a "body-model" artifact directory.
inline constexpr const char* kBodyModelFileName = "body_model.txt";

// One layer of the body model's network: activation(weights * a + biases).
struct BodyModelLayer {
  std::string activation;   // "tanh" (hidden layers) or "linear" (the output layer)
  Eigen::MatrixXd weights;  // units x inputs of the layer
  Eigen::VectorXd biases;   // units
};

// A learnt body model as stored: a feed-forward network plus the scaling that maps joint
// angles (rad) to its inputs and its outputs to world positions (m), and the joint range it was
// trained on.
struct BodyModelData {
  std::string arm;                        // e.g. "tx90l"; may be empty
  std::vector<std::string> input_names;   // "q1".."q6"
  std::vector<std::string> output_names;  // "tcp_x", ... ("flange_x", ...)
  // The network sees x = (q - input_offset) / input_scale and the model outputs
  // s = output_offset + output_scale * y (z-scoring of the training data).
  Eigen::VectorXd input_offset, input_scale;    // rad
  Eigen::VectorXd output_offset, output_scale;  // m
  // Joint range of the training data (rad): the domain where the model can be trusted.
  Eigen::VectorXd domain_lower, domain_upper;
  std::vector<BodyModelLayer> layers;
};

// The text format (one token-separated record per line, '#' starts a comment line):
//
//   bodyspace.body-model/1
//   arm tx90l
//   inputs 6 q1 q2 q3 q4 q5 q6
//   outputs 3 tcp_x tcp_y tcp_z
//   input_offset <6 numbers>      input_scale <6>      (rad)
//   output_offset <3 numbers>     output_scale <3>     (m)
//   domain_lower <6 numbers>      domain_upper <6>     (rad)
//   layers 3
//   layer 1 tanh 32 6             then 32 lines of 6 weights (one matrix row per line, the
//   biases 32 <32 numbers>        paper's weight-file layout), then the biases
//   ... layer 2, layer 3 (linear) ...
//   end
//
// Numbers are written in the shortest form that reads back to the same double, so a save and
// load is bit-exact. The reader checks the tag, every keyword, counts, that numbers are finite,
// scales positive, domain ordered, layer shapes chained (inputs -> ... -> outputs), hidden
// layers tanh and the last linear, and nothing after `end`; errors name source:line and field.
BodyModelData ReadBodyModel(const std::string& path);
BodyModelData ReadBodyModel(std::istream& in, const std::string& source);
void WriteBodyModel(const std::string& path, const BodyModelData& model);  // atomic
void WriteBodyModel(std::ostream& out, const BodyModelData& model);

// The consistency checks the reader applies, for models built in memory; throws Error naming
// `source`.
void ValidateBodyModel(const BodyModelData& model, const std::string& source);

}  // namespace bodyspace::io
