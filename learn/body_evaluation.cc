#include "learn/body_evaluation.h"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <sstream>
#include <vector>

namespace bodyspace::learn {

namespace {

double Percentile(const std::vector<double>& sorted, double p) {
  if (sorted.empty()) return -1;
  const double pos = p * (sorted.size() - 1);
  const size_t lo = static_cast<size_t>(std::floor(pos));
  const size_t hi = std::min(lo + 1, sorted.size() - 1);
  return sorted[lo] + (pos - lo) * (sorted[hi] - sorted[lo]);
}

}  // namespace

PointErrorStats ComputeErrorStats(const Eigen::VectorXd& d) {
  PointErrorStats s;
  s.samples = static_cast<int>(d.size());
  if (d.size() == 0) return s;
  std::vector<double> sorted(d.data(), d.data() + d.size());
  std::sort(sorted.begin(), sorted.end());
  s.rmse_mm = 1e3 * std::sqrt(d.squaredNorm() / d.size());
  s.mean_mm = 1e3 * d.mean();
  s.median_mm = 1e3 * Percentile(sorted, 0.5);
  s.p95_mm = 1e3 * Percentile(sorted, 0.95);
  s.p99_mm = 1e3 * Percentile(sorted, 0.99);
  s.max_mm = 1e3 * sorted.back();
  return s;
}

Eigen::VectorXd PointDistances(const Eigen::MatrixXd& predicted, const Eigen::MatrixXd& truth) {
  return (predicted - truth).colwise().norm().transpose();
}

std::string PointErrorStats::BriefReport() const {
  std::ostringstream out;
  out << std::fixed << std::setprecision(3) << "rmse " << rmse_mm << " mm, p95 " << p95_mm
      << ", p99 " << p99_mm << ", max " << max_mm << " mm (" << samples << " samples)";
  return out.str();
}

nlohmann::json PointErrorStats::ToJson() const {
  return {{"samples", samples},     {"rmse_mm", rmse_mm}, {"mean_mm", mean_mm},
          {"median_mm", median_mm}, {"p95_mm", p95_mm},   {"p99_mm", p99_mm},
          {"max_mm", max_mm}};
}

std::string BodyEvaluation::BriefReport() const {
  std::string s = "TCP " + tcp.BriefReport();
  if (flange.samples > 0) s += "; flange " + flange.BriefReport();
  if (out_of_domain > 0) s += "; " + std::to_string(out_of_domain) + " outside the domain";
  return s;
}

nlohmann::json BodyEvaluation::ToJson() const {
  nlohmann::json j = tcp.ToJson();
  j["out_of_domain"] = out_of_domain;
  if (flange.samples > 0) j["flange"] = flange.ToJson();
  return j;
}

BodyEvaluation EvaluateBodyModel(const BodyModel& model, const io::BabbleLog& log) {
  BodyEvaluation e;
  if (log.size() == 0) return e;
  const Eigen::MatrixXd q = log.q.transpose();
  const Eigen::MatrixXd s = model.PredictBatch(q);
  e.tcp_distances_m = PointDistances(s.topRows(3), log.tcp.transpose());
  e.tcp = ComputeErrorStats(e.tcp_distances_m);
  if (model.HasFlange()) {
    e.flange = ComputeErrorStats(PointDistances(s.middleRows(3, 3), log.flange.transpose()));
  }
  for (Eigen::Index i = 0; i < q.cols(); ++i) {
    if (!model.InDomain(q.col(i), 1e-9)) ++e.out_of_domain;
  }
  return e;
}

}  // namespace bodyspace::learn
