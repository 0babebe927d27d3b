#include "io/body_model_format.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <sstream>

#include "io/error.h"

namespace bodyspace::io {
namespace {

BodyModelData Small() {
  BodyModelData m;
  m.arm = "tx90l";
  m.input_names = {"q1", "q2"};
  m.output_names = {"tcp_x", "tcp_y", "tcp_z"};
  m.input_offset = Eigen::Vector2d(0.1, -0.2);
  m.input_scale = Eigen::Vector2d(0.5, 1.0 / 3.0);
  m.output_offset = Eigen::Vector3d(0.1, 0.2, 0.3);
  m.output_scale = Eigen::Vector3d::Constant(0.125);
  m.domain_lower = Eigen::Vector2d(-1, -2);
  m.domain_upper = Eigen::Vector2d(1, 2);
  m.layers.push_back({"tanh", Eigen::MatrixXd::Random(4, 2), Eigen::VectorXd::Random(4)});
  m.layers.push_back({"linear", Eigen::MatrixXd::Random(3, 4), Eigen::VectorXd::Random(3)});
  m.layers[0].weights(0, 0) = std::numeric_limits<double>::denorm_min();
  m.layers[0].weights(1, 1) = -1e300;
  return m;
}

std::string Text(const BodyModelData& m) {
  std::ostringstream out;
  WriteBodyModel(out, m);
  return out.str();
}

std::string ReadError(const std::string& text) {
  std::istringstream in(text);
  try {
    ReadBodyModel(in, "model.txt");
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

std::string Replace(std::string s, const std::string& from, const std::string& to) {
  const size_t at = s.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) s.replace(at, from.size(), to);
  return s;
}

TEST(BodyModelFormat, RoundTripIsBitExact) {
  const BodyModelData m = Small();
  std::istringstream in(Text(m));
  const BodyModelData r = ReadBodyModel(in, "memory");
  EXPECT_EQ(r.arm, m.arm);
  EXPECT_EQ(r.input_names, m.input_names);
  EXPECT_EQ(r.output_names, m.output_names);
  EXPECT_EQ(r.input_scale, m.input_scale);  // 1/3 survives exactly
  EXPECT_EQ(r.domain_upper, m.domain_upper);
  ASSERT_EQ(r.layers.size(), 2u);
  for (int l = 0; l < 2; ++l) {
    EXPECT_EQ(r.layers[l].activation, m.layers[l].activation);
    EXPECT_EQ(r.layers[l].weights, m.layers[l].weights);
    EXPECT_EQ(r.layers[l].biases, m.layers[l].biases);
  }
  EXPECT_EQ(Text(r), Text(m));
}

TEST(BodyModelFormat, RejectsAWrongFormatTag) {
  const std::string e =
      ReadError(Replace(Text(Small()), kBodyModelFormat, "bodyspace.body-model/9"));
  EXPECT_NE(e.find("model.txt:1: format"), std::string::npos) << e;
  EXPECT_NE(ReadError("").find("empty"), std::string::npos);
}

TEST(BodyModelFormat, RejectsNaNAndNonNumbers) {
  const BodyModelData m = Small();
  std::string text = Text(m);
  std::string e = ReadError(Replace(text, "input_scale 0.5", "input_scale nan"));
  EXPECT_NE(e.find("not finite"), std::string::npos) << e;
  EXPECT_NE(e.find("model.txt:"), std::string::npos) << e;
  e = ReadError(Replace(text, "input_scale 0.5", "input_scale x0.5"));
  EXPECT_NE(e.find("input_scale"), std::string::npos) << e;
  EXPECT_NE(e.find("not a number"), std::string::npos) << e;
}

TEST(BodyModelFormat, RejectsWrongShapes) {
  const std::string text = Text(Small());
  // Layer 2 claims 5 inputs while layer 1 has 4 units.
  std::string e = ReadError(Replace(text, "layer 2 linear 3 4", "layer 2 linear 3 5"));
  EXPECT_NE(e.find("layer 2"), std::string::npos) << e;
  // A weight row too short.
  BodyModelData m = Small();
  m.layers[1].weights.resize(2, 4);
  m.layers[1].weights.setOnes();
  m.layers[1].biases = Eigen::Vector2d(1, 1);
  EXPECT_THROW(Text(m), Error);  // the writer validates too: 2 units for 3 outputs
  e = ReadError(Replace(text, "outputs 3 tcp_x tcp_y tcp_z", "outputs 2 tcp_x tcp_y"));
  EXPECT_NE(e.find("output_offset"), std::string::npos) << e;
  e = ReadError(text.substr(0, text.rfind("biases 3")));
  EXPECT_NE(e.find("ends early"), std::string::npos) << e;
  // The last weight row of layer 2 loses its last number.
  const size_t row_end = text.rfind("\nbiases 3");
  const size_t last_blank = text.rfind(' ', row_end);
  e = ReadError(text.substr(0, last_blank) + text.substr(row_end));
  EXPECT_NE(e.find("layer 2 weights row 3"), std::string::npos) << e;
  e = ReadError(text + "layer 3\n");
  EXPECT_NE(e.find("after 'end'"), std::string::npos) << e;
}

// Found writing tests/fuzz/body_model_fuzz: the counts of a layer line were allocated before any
// row was read, so a 40-byte file asked for 80 GB (std::bad_alloc, not an Error).
TEST(BodyModelFormat, RefusesHugeCountsWithoutAllocatingThem) {
  const std::string text = Text(Small());
  std::string e = ReadError(Replace(text, "layer 2 linear 3 4", "layer 2 linear 100000 100000"));
  EXPECT_NE(e.find("model.txt:"), std::string::npos) << e;
  EXPECT_NE(e.find("layer 2: 100000 inputs, expected 4 (the previous layer's units)"),
            std::string::npos)
      << e;
  e = ReadError(Replace(text, "layer 1 tanh 4 2", "layer 1 tanh 100000 2"));
  EXPECT_NE(e.find("layer 1 weights row 5"), std::string::npos) << e;
  e = ReadError(Replace(text, "layer 1 tanh 4 2", "layer 1 tanh 4 7"));
  EXPECT_NE(e.find("layer 1: 7 inputs, expected 2 (the model's inputs)"), std::string::npos) << e;
}

TEST(BodyModelFormat, RejectsBadScalingAndDomain) {
  BodyModelData m = Small();
  m.output_scale(1) = 0;
  EXPECT_THROW(ValidateBodyModel(m, "x"), Error);
  m = Small();
  m.domain_lower(0) = 2;
  try {
    ValidateBodyModel(m, "x");
    ADD_FAILURE();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("domain_lower"), std::string::npos);
  }
  m = Small();
  m.layers[0].activation = "relu";
  EXPECT_THROW(ValidateBodyModel(m, "x"), Error);
  m = Small();
  m.layers[1].weights(0, 0) = NAN;
  EXPECT_THROW(ValidateBodyModel(m, "x"), Error);
}

}  // namespace
}  // namespace bodyspace::io
