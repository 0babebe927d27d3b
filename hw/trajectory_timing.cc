#include "hw/trajectory_timing.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

namespace bodyspace::hw {
namespace {

// Rounding allowance of the limit checks (relative, plus an absolute floor in rad/s, rad/s^2).
constexpr double kRelativeSlack = 1e-6;
constexpr double kAbsoluteSlack = 1e-12;

// Worst excess of the acceleration constraints at the sample between segment `a` (rate ua,
// joint motion da) and segment `b` (rate ub, motion db): <= 0 when every joint is within its
// limit. The finite-difference acceleration is (db ub - da ua) / ((1/ua + 1/ub) / 2).
double VertexExcess(const Joints& da, double ua, const Joints& db, double ub, const Joints& acc) {
  const double half_span = 0.5 * (1.0 / ua + 1.0 / ub);
  double worst = -std::numeric_limits<double>::infinity();
  for (int j = 0; j < RobotModel::kNumJoints; ++j) {
    worst = std::max(worst, std::abs(db[j] * ub - da[j] * ua) - acc[j] * half_span);
  }
  return worst;
}

// The largest rate in (0, cap] for which `excess(rate) <= 0`, found by bisection from a feasible
// point. The feasible set need not be an interval: besides the rates near `hint` (the rate that
// continues the neighbouring segment's velocity) very small rates are always feasible (the
// time span 1/rate grows without bound), with infeasible rates between them. So the search
// starts at the hint and only scans downwards from it when the hint itself is infeasible (a
// corner that needs slowing down); whatever it returns is feasible.
template <typename Excess>
double LargestFeasibleRate(double cap, double hint, double tolerance, const Excess& excess) {
  if (excess(cap) <= 0.0) return cap;
  double hi = cap;
  double lo = (hint > 0.0 && hint < cap) ? hint : 0.5 * cap;
  for (int i = 0; i < 2000 && excess(lo) > 0.0; ++i) {
    hi = lo;
    lo *= 0.95;
  }
  for (int i = 0; i < 200 && hi - lo > tolerance * hi; ++i) {
    const double mid = 0.5 * (lo + hi);
    (excess(mid) <= 0.0 ? lo : hi) = mid;
  }
  return lo;
}

// The rate of segment `b` whose velocity best continues segment `a`'s at rate `ua` (least
// squares), and the same backwards.
double ContinuingRate(const Joints& da, double ua, const Joints& db) {
  const double n = db.squaredNorm();
  return n > 0.0 ? std::max(0.0, ua * da.dot(db) / n) : 0.0;
}

TrajectoryTimingResult Fail(TimingStatus status, const std::string& message) {
  TrajectoryTimingResult r;
  r.status = status;
  r.message = message;
  return r;
}

}  // namespace

bool TrajectoryTimingOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& what) {
    if (error != nullptr) *error = what;
    return false;
  };
  std::ostringstream v;
  if (!(speed_override > 0.0 && speed_override <= 1.0)) {
    v << "speed_override = " << speed_override << ": must be in (0, 1]";
    return fail(v.str());
  }
  if (!(max_joint_step > 0.0 && max_joint_step <= M_PI)) {
    v << "max_joint_step = " << max_joint_step << " rad: must be in (0, pi]";
    return fail(v.str());
  }
  if (!(tolerance > 0.0 && tolerance < 0.1)) {
    v << "tolerance = " << tolerance << ": must be in (0, 0.1)";
    return fail(v.str());
  }
  return true;
}

const char* TimingStatusName(TimingStatus status) {
  switch (status) {
    case TimingStatus::kSuccess:
      return "success";
    case TimingStatus::kInvalidOptions:
      return "invalid options";
    case TimingStatus::kInvalidInput:
      return "invalid input";
  }
  return "unknown";
}

TrajectoryTimingResult TimeJointPath(const std::vector<Joints>& waypoints,
                                     const Joints& max_velocity, const Joints& max_acceleration,
                                     const TrajectoryTimingOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) return Fail(TimingStatus::kInvalidOptions, error);
  if (waypoints.empty()) return Fail(TimingStatus::kInvalidInput, "the path has no waypoints");
  for (std::size_t i = 0; i < waypoints.size(); ++i) {
    if (!waypoints[i].allFinite()) {
      return Fail(TimingStatus::kInvalidInput, "waypoint " + std::to_string(i) + " is not finite");
    }
  }
  if (!(max_velocity.minCoeff() > 0.0) || !(max_acceleration.minCoeff() > 0.0) ||
      !max_velocity.allFinite() || !max_acceleration.allFinite()) {
    return Fail(TimingStatus::kInvalidInput, "velocity and acceleration limits must be positive");
  }
  const Joints vel = options.speed_override * max_velocity;
  const Joints acc = options.speed_override * max_acceleration;

  // Densify: no joint moves more than max_joint_step between samples; drop repeated points.
  std::vector<Joints> q;
  q.reserve(waypoints.size());
  q.push_back(waypoints.front());
  for (std::size_t i = 1; i < waypoints.size(); ++i) {
    const Joints d = waypoints[i] - q.back();
    const double largest = d.cwiseAbs().maxCoeff();
    if (largest <= 1e-12) continue;
    const int pieces =
        std::max(1, static_cast<int>(std::ceil(largest / options.max_joint_step - 1e-9)));
    const Joints from = q.back();
    for (int p = 1; p < pieces; ++p) q.push_back(from + d * (static_cast<double>(p) / pieces));
    q.push_back(waypoints[i]);
  }

  TrajectoryTimingResult result;
  result.status = TimingStatus::kSuccess;
  const int n = static_cast<int>(q.size()) - 1;  // segments
  result.segments = n;
  if (n == 0) {
    result.path.t = {0.0};
    result.path.q = q;
    return result;
  }
  std::vector<Joints> d(n);
  std::vector<double> cap(n);
  for (int k = 0; k < n; ++k) {
    d[k] = q[k + 1] - q[k];
    double c = std::numeric_limits<double>::infinity();
    for (int j = 0; j < RobotModel::kNumJoints; ++j) {
      if (d[k][j] != 0.0) c = std::min(c, vel[j] / std::abs(d[k][j]));
    }
    cap[k] = c;
  }
  // From rest into the first segment and out of the last: |d u| <= acc / (2 u).
  auto rest_cap = [&](const Joints& dk) {
    double c = std::numeric_limits<double>::infinity();
    for (int j = 0; j < RobotModel::kNumJoints; ++j) {
      if (dk[j] != 0.0) c = std::min(c, std::sqrt(acc[j] / (2.0 * std::abs(dk[j]))));
    }
    return c;
  };

  std::vector<double> u(n);
  u[0] = std::min(cap[0], rest_cap(d[0]));
  for (int k = 1; k < n; ++k) {
    const double prev = u[k - 1];
    u[k] =
        LargestFeasibleRate(cap[k], ContinuingRate(d[k - 1], prev, d[k]), options.tolerance,
                            [&](double r) { return VertexExcess(d[k - 1], prev, d[k], r, acc); });
  }
  u[n - 1] = std::min(u[n - 1], rest_cap(d[n - 1]));
  for (int k = n - 2; k >= 0; --k) {
    const double next = u[k + 1];
    u[k] =
        LargestFeasibleRate(u[k], ContinuingRate(d[k + 1], next, d[k]), options.tolerance,
                            [&](double r) { return VertexExcess(d[k], r, d[k + 1], next, acc); });
  }

  result.path.q = std::move(q);
  result.path.t.resize(n + 1);
  result.path.t[0] = 0.0;
  for (int k = 0; k < n; ++k) result.path.t[k + 1] = result.path.t[k] + 1.0 / u[k];
  return result;
}

TrajectoryTimingResult TimeJointPath(const std::vector<Joints>& waypoints, const RobotModel& model,
                                     const TrajectoryTimingOptions& options) {
  return TimeJointPath(waypoints, model.max_velocity(), model.max_acceleration(), options);
}

LimitExcess FindLimitExcess(const std::vector<double>& t, const std::vector<Joints>& q,
                            const Joints& max_velocity, const Joints& max_acceleration,
                            double fraction, bool check_acceleration, bool from_rest,
                            bool to_rest) {
  LimitExcess e;
  const int n = static_cast<int>(std::min(t.size(), q.size())) - 1;  // segments
  if (n < 1) return e;
  auto over = [](double value, double limit) {
    return value > limit * (1.0 + kRelativeSlack) + kAbsoluteSlack;
  };
  Joints v_prev = Joints::Zero();
  double dt_prev = 0.0;
  for (int k = 0; k <= n; ++k) {
    Joints v = Joints::Zero();
    double dt = 0.0;
    if (k < n) {
      dt = t[k + 1] - t[k];
      v = (q[k + 1] - q[k]) / dt;
      for (int j = 0; j < RobotModel::kNumJoints; ++j) {
        const double limit = fraction * max_velocity[j];
        if (over(std::abs(v[j]), limit)) {
          e = {true, false, k, j, std::abs(v[j]), limit, t[k]};
          return e;
        }
      }
    }
    if (check_acceleration) {
      // The span over which the velocity changes at sample k (see the header).
      double span = 0.0;
      bool check = true;
      if (k == 0) {
        check = from_rest;
        span = 0.5 * dt;
      } else if (k == n) {
        check = to_rest;
        span = 0.5 * dt_prev;
      } else {
        span = 0.5 * (dt_prev + dt);
      }
      if (check && span > 0.0) {
        const Joints a = (v - v_prev) / span;
        for (int j = 0; j < RobotModel::kNumJoints; ++j) {
          const double limit = fraction * max_acceleration[j];
          if (over(std::abs(a[j]), limit)) {
            e = {true, true, k, j, std::abs(a[j]), limit, t[k]};
            return e;
          }
        }
      }
    }
    v_prev = v;
    dt_prev = dt;
  }
  return e;
}

}  // namespace bodyspace::hw
