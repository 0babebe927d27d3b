#include "learn/body_stage.h"

#include <cmath>
#include <filesystem>
#include <sstream>

#include "io/error.h"
#include "io/manifest.h"
#include "io/plot.h"
#include "io/stage.h"

namespace bodyspace::learn {

namespace {

constexpr const char* kBabbleFileName = "babble.csv";
constexpr const char* kCurveFileName = "training_curve.png";
constexpr const char* kHistogramFileName = "error_histogram.png";

nlohmann::json OptionsToJson(const TrainBodyStageOptions& o) {
  const TrainBodyOptions& t = o.train;
  return {{"log", o.log_dir},
          {"hidden", t.hidden},
          {"outputs", ToString(t.outputs)},
          {"validation_fraction", t.validation_fraction},
          {"test_fraction", t.test_fraction},
          {"restarts", t.restarts},
          {"seed", t.seed},
          {"epochs", t.lm.max_epochs},
          {"max_fail", t.lm.max_fail},
          {"damping", ToString(t.lm.damping.kind)},
          {"marquardt_scaling", t.lm.marquardt_scaling},
          {"l2_regularization", t.lm.l2_regularization},
          {"time_budget_s", t.time_budget_s},
          {"threads", t.threads}};
}

}  // namespace

bool TrainBodyStageOptions::IsValid(std::string* error) const {
  if (log_dir.empty()) {
    if (error) *error = "log: name the babble artifact directory";
    return false;
  }
  if (out_dir.empty()) {
    if (error) *error = "out: name the model artifact directory";
    return false;
  }
  return train.IsValid(error);
}

void SaveTrainingCurvePng(const TrainBodySummary& summary, const std::string& path) {
  io::FigureOptions fo;
  fo.title = "Body model training (Levenberg-Marquardt)";
  fo.x_label = "epoch";
  fo.y_label = "point RMSE (mm)";
  fo.log_y = true;
  io::Figure figure(fo);
  const double to_mm = std::sqrt(3.0) * summary.output_scale * 1e3;
  for (size_t r = 0; r < summary.restarts.size(); ++r) {
    std::vector<double> x, train, val;
    for (const LmEpochRecord& rec : summary.restarts[r].lm.history) {
      x.push_back(rec.epoch);
      train.push_back(std::sqrt(rec.train_mse) * to_mm);
      val.push_back(rec.validation_mse >= 0 ? std::sqrt(rec.validation_mse) * to_mm : NAN);
    }
    const bool best = static_cast<int>(r) == summary.best_restart;
    const std::string name = "restart " + std::to_string(r + 1) + (best ? " (best)" : "");
    figure.AddLine(x, train, io::PaletteColor(static_cast<int>(r)), name + " train", best ? 2 : 1);
    figure.AddLine(x, val, io::PaletteColor(static_cast<int>(r)), name + " validation",
                   best ? 3 : 1);
  }
  if (summary.test.samples > 0) {
    figure.AddHorizontalLine(summary.test.rmse_mm, {120, 120, 120}, "test TCP RMSE");
  }
  figure.SavePng(path);
}

void SaveErrorHistogramPng(const Eigen::VectorXd& distances_m, const std::string& title,
                           const std::string& path) {
  io::FigureOptions fo;
  fo.title = title;
  fo.x_label = "TCP error (mm)";
  fo.y_label = "samples";
  fo.log_y = true;
  io::Figure figure(fo);
  std::vector<double> mm(distances_m.size());
  for (Eigen::Index i = 0; i < distances_m.size(); ++i) mm[i] = 1e3 * distances_m(i);
  figure.AddHistogram(mm, 50, io::PaletteColor(0), "test samples");
  const PointErrorStats stats = ComputeErrorStats(distances_m);
  if (stats.samples > 0) {
    figure.AddVerticalLine(stats.rmse_mm, io::PaletteColor(3), "RMSE");
    figure.AddVerticalLine(stats.p99_mm, io::PaletteColor(1), "99th percentile");
  }
  figure.SavePng(path);
}

TrainBodySummary RunTrainBodyStage(const TrainBodyStageOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw Error("invalid options: " + error);
  std::string arm;
  const io::BabbleLog log = ReadBabbleInput(options.log_dir, &arm);
  // Fail before training for an hour if the destination is taken.
  io::ArtifactWriter writer(options.out_dir, "body-model", options.overwrite);
  BodyModel model;
  TrainBodySummary summary = RunTrainBody(options.train, log, arm, &model);
  if (!summary.ok()) throw Error(options.log_dir + ": training failed: " + summary.message);
  io::WriteBodyModel(writer.PathFor(io::kBodyModelFileName).string(), model.ToData());
  SaveTrainingCurvePng(summary, writer.PathFor(kCurveFileName).string());
  SaveErrorHistogramPng(summary.test_distances_m,
                        "Held-out TCP error" + (arm.empty() ? "" : " (" + arm + ")"),
                        writer.PathFor(kHistogramFileName).string());
  writer.AddInput("log", options.log_dir);
  io::Manifest& m = writer.manifest();
  m.producer.options = OptionsToJson(options);
  m.metrics = summary.MetricsJson();
  m.metrics["arm"] = arm;
  m.metrics["outputs"] = ToString(options.train.outputs);
  writer.Commit();
  return summary;
}

BodyEvaluation RunEvalBodyStage(const std::string& model_path, const std::string& log_path) {
  const BodyModel model = BodyModel::Load(model_path);
  const io::BabbleLog log = ReadBabbleInput(log_path);
  if (log.size() == 0) throw Error(log_path + ": the log has no samples");
  return EvaluateBodyModel(model, log);
}

}  // namespace bodyspace::learn
