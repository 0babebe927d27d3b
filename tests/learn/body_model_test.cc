#include "learn/body_model.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include "io/body_model_format.h"
#include "io/error.h"
#include "learn/body_stage.h"
#include "learn/body_training.h"
#include "tests/learn/body_fixture.h"

namespace bodyspace::learn {
namespace {

// A planar 2-link arm (links 0.30 and 0.25 m) in the plane z = 0.1.
void TwoLinkData(int n, unsigned seed, Eigen::MatrixXd* q, Eigen::MatrixXd* p) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> q1(-1.0, 1.0), q2(0.3, 2.0);
  q->resize(2, n);
  p->resize(3, n);
  for (int i = 0; i < n; ++i) {
    const double a = q1(rng), b = q2(rng);
    (*q)(0, i) = a;
    (*q)(1, i) = b;
    (*p)(0, i) = 0.30 * std::cos(a) + 0.25 * std::cos(a + b);
    (*p)(1, i) = 0.30 * std::sin(a) + 0.25 * std::sin(a + b);
    (*p)(2, i) = 0.1;
  }
}

TrainBodyOptions TinyOptions() {
  TrainBodyOptions o;
  o.hidden = {10, 10};
  o.restarts = 1;
  o.lm.max_epochs = 300;
  o.time_budget_s = 0;  // epochs, not the machine's speed, bound the test
  o.show_progress = false;
  o.threads = 2;
  return o;
}

TEST(BodyTraining, LearnsATwoLinkArmToSubMillimetre) {
  Eigen::MatrixXd q, p;
  TwoLinkData(2000, 1, &q, &p);
  BodyModel model;
  const TrainBodySummary s =
      TrainBodyModel(TinyOptions(), q, p, {"tcp_x", "tcp_y", "tcp_z"}, "two-link", &model);
  ASSERT_TRUE(s.ok()) << s.message;
  std::printf("two-link: %s\n", s.BriefReport().c_str());
  EXPECT_LT(s.test.rmse_mm, 1.0) << s.FullReport();
  EXPECT_LT(s.test.max_mm, 5.0) << s.FullReport();
  EXPECT_EQ(s.test_samples, 200);
  // The model answers in metres for joint angles in radians.
  const Eigen::Vector2d q0(0.2, 1.0);
  const Eigen::Vector3d truth(0.30 * std::cos(0.2) + 0.25 * std::cos(1.2),
                              0.30 * std::sin(0.2) + 0.25 * std::sin(1.2), 0.1);
  EXPECT_LT((model.Tcp(q0) - truth).norm(), 2e-3);
  // Its Jacobian is the planar arm's.
  Eigen::Matrix<double, 3, 2> j_true;
  j_true << -0.30 * std::sin(0.2) - 0.25 * std::sin(1.2), -0.25 * std::sin(1.2),
      0.30 * std::cos(0.2) + 0.25 * std::cos(1.2), 0.25 * std::cos(1.2), 0, 0;
  EXPECT_LT((model.Jacobian(q0) - j_true).norm() / j_true.norm(), 0.03);
}

TEST(BodyTraining, IsDeterministicForASeedAndThreadCount) {
  Eigen::MatrixXd q, p;
  TwoLinkData(600, 2, &q, &p);
  TrainBodyOptions o = TinyOptions();
  o.lm.max_epochs = 20;
  o.restarts = 2;
  BodyModel a, b, c;
  TrainBodyModel(o, q, p, {"tcp_x", "tcp_y", "tcp_z"}, "", &a);
  TrainBodyModel(o, q, p, {"tcp_x", "tcp_y", "tcp_z"}, "", &b);
  EXPECT_EQ(a.mlp().GetParameters(), b.mlp().GetParameters());
  o.seed = 99;
  TrainBodyModel(o, q, p, {"tcp_x", "tcp_y", "tcp_z"}, "", &c);
  EXPECT_NE(a.mlp().GetParameters(), c.mlp().GetParameters());
}

TEST(BodyTraining, RejectsBadOptionsAndData) {
  Eigen::MatrixXd q, p;
  TwoLinkData(50, 3, &q, &p);
  TrainBodyOptions o = TinyOptions();
  o.validation_fraction = 0.6;
  o.test_fraction = 0.5;
  BodyModel m;
  TrainBodySummary s = TrainBodyModel(o, q, p, {"tcp_x", "tcp_y", "tcp_z"}, "", &m);
  EXPECT_EQ(s.status, TrainBodyStatus::kInvalidOptions);
  EXPECT_NE(s.message.find("test_fraction"), std::string::npos) << s.message;
  p(1, 7) = NAN;
  s = TrainBodyModel(TinyOptions(), q, p, {"tcp_x", "tcp_y", "tcp_z"}, "", &m);
  EXPECT_EQ(s.status, TrainBodyStatus::kInvalidData);
}

BodyModel RandomModel(int outputs) {
  MlpShape shape;
  shape.outputs = outputs;
  Mlp mlp(shape);
  mlp.InitializeRandom(11);
  Eigen::VectorXd in_off(6), in_scale(6), out_off(outputs), out_scale(outputs);
  in_off << 0.1, -0.2, 0.3, 0.0, 0.5, -1.0;
  in_scale << 0.5, 0.7, 0.6, 0.9, 0.4, 1.8;
  out_off.setConstant(0.15);
  out_scale.setConstant(0.12);
  return BodyModel(mlp, in_off, in_scale, out_off, out_scale, -Eigen::VectorXd::Ones(6),
                   Eigen::VectorXd::Ones(6),
                   BodyOutputNames(outputs == 3 ? BodyOutputs::kTcp : BodyOutputs::kTcpAndFlange),
                   "tx90l");
}

TEST(BodyModel, JacobianIncludesTheScalingAndMatchesFiniteDifferences) {
  const BodyModel model = RandomModel(6);
  const Eigen::VectorXd q = (Eigen::VectorXd(6) << 0.3, -0.1, 0.8, 0.2, 0.9, -0.5).finished();
  const Eigen::MatrixXd jac = model.Jacobian(q);
  ASSERT_EQ(jac.rows(), 6);
  ASSERT_EQ(jac.cols(), 6);
  Eigen::MatrixXd fd(6, 6);
  for (int i = 0; i < 6; ++i) {
    Eigen::VectorXd a = q, b = q;
    a(i) += 1e-6;
    b(i) -= 1e-6;
    fd.col(i) = (model.Predict(a) - model.Predict(b)) / 2e-6;
  }
  EXPECT_LT((jac - fd).norm() / jac.norm(), 1e-6);
  Eigen::VectorXd s;
  Eigen::MatrixXd j2;
  model.PredictWithJacobian(q, &s, &j2);
  EXPECT_TRUE(s.isApprox(model.Predict(q)));
  EXPECT_TRUE(j2.isApprox(jac));
  // Batched calls agree with single ones.
  Eigen::MatrixXd qs(6, 3);
  qs << q, q * 0.5, -q;
  const Eigen::MatrixXd jb = model.JacobianBatch(qs);
  EXPECT_TRUE(jb.middleCols(6, 6).isApprox(model.Jacobian(q * 0.5)));
  EXPECT_TRUE(model.PredictBatch(qs).col(2).isApprox(model.Predict(-q)));
  EXPECT_TRUE(model.HasFlange());
  EXPECT_TRUE(model.InDomain(q));
  EXPECT_FALSE(model.InDomain(q * 3));
}

TEST(BodyModel, SaveAndLoadIsBitExact) {
  const BodyModel model = RandomModel(3);
  std::stringstream text;
  io::WriteBodyModel(text, model.ToData());
  const BodyModel loaded = BodyModel::FromData(io::ReadBodyModel(text, "memory"), "memory");
  EXPECT_EQ(loaded.mlp().GetParameters(), model.mlp().GetParameters());
  EXPECT_EQ(loaded.input_scale(), model.input_scale());
  EXPECT_EQ(loaded.output_offset(), model.output_offset());
  const Eigen::MatrixXd q = Eigen::MatrixXd::Random(6, 10);
  EXPECT_EQ(loaded.PredictBatch(q), model.PredictBatch(q));
  EXPECT_EQ(loaded.arm(), "tx90l");
  EXPECT_FALSE(loaded.HasFlange());
}

// The learnt Jacobian approximates the arm's true TCP Jacobian (the one the planner needs).
TEST(BodyTraining, TrainedJacobianAgreesWithTheTrueArmJacobian) {
  const testing::ArmGeometry arm = testing::Tx90l();
  const io::BabbleLog log = testing::UniformBabble(arm, 1500, 5);
  // A smaller net and a fixed epoch count keep the test to seconds and independent of the
  // machine's speed.
  TrainBodyOptions o;
  o.hidden = {16, 16};
  o.outputs = BodyOutputs::kTcp;
  o.restarts = 1;
  o.lm.max_epochs = 60;
  o.time_budget_s = 0;
  o.show_progress = false;
  BodyModel model;
  const TrainBodySummary s = RunTrainBody(o, log, arm.name, &model);
  ASSERT_TRUE(s.ok()) << s.message;
  const io::BabbleLog probe = testing::UniformBabble(arm, 200, 77);
  std::vector<double> errors;
  for (int i = 0; i < probe.size(); ++i) {
    const Eigen::Matrix<double, 6, 1> q = probe.q.row(i).transpose();
    const Eigen::Matrix<double, 3, 6> truth = testing::TcpJacobian(arm, q);
    // j6 does not move the TCP: compare the five joints that do.
    const Eigen::MatrixXd learnt = model.Jacobian(q);
    errors.push_back((learnt.leftCols(5) - truth.leftCols(5)).norm() / truth.leftCols(5).norm());
  }
  std::sort(errors.begin(), errors.end());
  const double median = errors[errors.size() / 2], p90 = errors[errors.size() * 9 / 10];
  EXPECT_LT(median, 0.05) << s.BriefReport();
  EXPECT_LT(p90, 0.10) << s.BriefReport();
  RecordProperty("median_relative_error", std::to_string(median));
  std::printf("Jacobian relative error: median %.4f, p90 %.4f (%s)\n", median, p90,
              s.BriefReport().c_str());
}

TEST(BodyStage, TrainsWritesAndEvaluatesAnArtifact) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("body_stage_test_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const io::BabbleLog log = testing::UniformBabble(testing::Rx130b(), 600, 3);
  const std::string csv = (dir / "babble.csv").string();
  io::WriteBabbleLog(csv, log);
  TrainBodyStageOptions o;
  o.log_dir = csv;
  o.out_dir = (dir / "model").string();
  o.train.hidden = {8, 8};
  o.train.restarts = 2;
  o.train.lm.max_epochs = 15;
  o.train.time_budget_s = 0;
  o.train.show_progress = false;
  const TrainBodySummary s = RunTrainBodyStage(o);
  ASSERT_TRUE(s.ok());
  for (const char* f :
       {"body_model.txt", "manifest.json", "training_curve.png", "error_histogram.png"}) {
    EXPECT_TRUE(std::filesystem::exists(dir / "model" / f)) << f;
  }
  EXPECT_THROW(RunTrainBodyStage(o), Error);  // exists, no --overwrite
  const BodyEvaluation e = RunEvalBodyStage(o.out_dir, csv);
  EXPECT_EQ(e.tcp.samples, 600);
  EXPECT_TRUE(e.ToJson().contains("rmse_mm"));
  EXPECT_TRUE(e.ToJson().contains("p95_mm"));
  EXPECT_GT(e.flange.samples, 0);

  // A malformed log and a mismatched model fail with a message naming the file.
  const std::string bad = (dir / "bad.csv").string();
  std::ofstream(bad) << "t,q1\n0,1\n";
  try {
    RunEvalBodyStage(o.out_dir, bad);
    ADD_FAILURE() << "no error";
  } catch (const Error& error) {
    EXPECT_NE(std::string(error.what()).find("bad.csv"), std::string::npos) << error.what();
  }
  std::ofstream(dir / "model" / "body_model.txt", std::ios::app) << "# tampered\n";
  EXPECT_THROW(BodyModel::Load(dir / "model"), Error);  // manifest hash mismatch
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace bodyspace::learn
