#include "plan/motion_checker.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace bodyspace::plan {

bool MotionCheckOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& what) {
    if (error != nullptr) *error = what;
    return false;
  };
  if (!(threshold >= 0.0 && std::isfinite(threshold))) {
    return fail("threshold: must be a distance >= 0 m, got " + std::to_string(threshold));
  }
  if (!(wrist_beyond_flange >= 0.0 && wrist_beyond_flange < 1.0)) {
    return fail("wrist_beyond_flange: must be in [0, 1) m");
  }
  if (!(time_step > 0.0 && time_step <= 1.0)) return fail("time_step: must be in (0, 1] s");
  return true;
}

PredictedMotion MotionChecker::Predict(BodyEvaluator& body, const std::vector<double>& t,
                                       const std::vector<hw::Joints>& q) const {
  PredictedMotion m;
  m.time_step = options_.time_step;
  if (t.empty()) return m;
  const double duration = t.back() - t.front();
  const int n = static_cast<int>(std::ceil(duration / options_.time_step - 1e-9)) + 1;
  std::size_t k = 0;
  for (int i = 0; i < n; ++i) {
    const double ti = t.front() + std::min(duration, i * options_.time_step);
    while (k + 1 < t.size() && t[k + 1] < ti) ++k;
    hw::Joints qi = q[k];
    if (k + 1 < t.size() && t[k + 1] > t[k]) {
      const double s = std::clamp((ti - t[k]) / (t[k + 1] - t[k]), 0.0, 1.0);
      qi = q[k] + s * (q[k + 1] - q[k]);
    }
    const Eigen::VectorXd out = body.Outputs(qi);
    const Eigen::Vector3d tcp = out.head<3>();
    // Without a flange output the TCP is the only distal point the model knows.
    const Eigen::Vector3d flange = body.has_flange() ? Eigen::Vector3d(out.segment<3>(3)) : tcp;
    Eigen::Vector3d axis = flange - tcp;
    axis = axis.norm() > 1e-9 ? Eigen::Vector3d(axis.normalized()) : Eigen::Vector3d::UnitZ();
    m.flange.push_back(flange);
    m.wrist.push_back(flange + options_.wrist_beyond_flange * axis);
  }
  return m;
}

namespace {
Eigen::Vector3d Sample(const std::vector<Eigen::Vector3d>& p, double step, double t) {
  const double u = std::clamp(t / step, 0.0, static_cast<double>(p.size() - 1));
  const std::size_t k = std::min(static_cast<std::size_t>(u), p.size() - 1);
  if (k + 1 >= p.size()) return p.back();
  const double s = u - k;
  return p[k] + s * (p[k + 1] - p[k]);
}
}  // namespace

double MotionChecker::Clearance(const PredictedMotion& a, double a_start, const PredictedMotion& b,
                                double b_start, double* when, Eigen::Vector3d* where_a,
                                Eigen::Vector3d* where_b) const {
  double best = std::numeric_limits<double>::infinity();
  if (a.flange.empty() || b.flange.empty()) return best;
  const double from = std::max(a_start, b_start);
  const double to = std::min(a_start + a.duration(), b_start + b.duration());
  if (to < from) return best;
  const double step = std::min(a.time_step, b.time_step);
  const int n = static_cast<int>(std::ceil((to - from) / step));
  for (int i = 0; i <= n; ++i) {
    const double t = std::min(to, from + i * step);
    const Eigen::Vector3d pa[2] = {Sample(a.flange, a.time_step, t - a_start),
                                   Sample(a.wrist, a.time_step, t - a_start)};
    const Eigen::Vector3d pb[2] = {Sample(b.flange, b.time_step, t - b_start),
                                   Sample(b.wrist, b.time_step, t - b_start)};
    for (const auto& x : pa) {
      for (const auto& y : pb) {
        const double d = (x - y).norm();
        if (d < best) {
          best = d;
          if (when != nullptr) *when = t;
          if (where_a != nullptr) *where_a = x;
          if (where_b != nullptr) *where_b = y;
        }
      }
    }
  }
  return best;
}

}  // namespace bodyspace::plan
