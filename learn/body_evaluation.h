#pragma once

#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <string>

#include "io/babble_log.h"
#include "learn/body_model.h"

namespace bodyspace::learn {

// Statistics of point errors measured as Euclidean distances (not per coordinate), in mm.
struct PointErrorStats {
  int samples = 0;
  double rmse_mm = -1;  // sqrt(mean |e|^2)
  double mean_mm = -1;
  double median_mm = -1;
  double p95_mm = -1;
  double p99_mm = -1;
  double max_mm = -1;

  std::string BriefReport() const;
  nlohmann::json ToJson() const;
};

// Statistics of distances given in metres (any order); percentiles by linear interpolation.
PointErrorStats ComputeErrorStats(const Eigen::VectorXd& distances_m);

// Per-sample Euclidean distances (m) between predicted and true 3-D points, both 3 x N.
Eigen::VectorXd PointDistances(const Eigen::MatrixXd& predicted, const Eigen::MatrixXd& truth);

struct BodyEvaluation {
  PointErrorStats tcp;
  PointErrorStats flange;           // samples == 0 when the model has no flange output
  Eigen::VectorXd tcp_distances_m;  // per sample, for histograms
  int out_of_domain = 0;            // samples outside the model's training joint range

  std::string BriefReport() const;
  // {"samples": N, "rmse_mm": ..., "p95_mm": ..., "max_mm": ..., ...}
  nlohmann::json ToJson() const;
};

// Evaluates the model on a babbling log (any log: held-out, another arm's, a real arm's).
BodyEvaluation EvaluateBodyModel(const BodyModel& model, const io::BabbleLog& log);

}  // namespace bodyspace::learn
