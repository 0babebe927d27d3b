#pragma once

// Closed-form kinematics of the reference cell's arms (cell.md tables) and a uniform babbling
// sampler, so body-model tests and benchmarks make their own data without the simulator.

#include <Eigen/Geometry>
#include <cmath>
#include <random>

#include "io/babble_log.h"

namespace bodyspace::testing {

struct ArmGeometry {
  const char* name;
  Eigen::Vector3d origins[6];  // joint origin in the parent frame (m)
  bool axis_is_z[6];           // else y
  double work_lower_deg[6];
  double work_upper_deg[6];
  Eigen::Vector3d base_in_world;
  double tcp_offset = 0.220;  // m beyond the flange along the tool axis
};

inline ArmGeometry Tx90l() {
  return {
      "tx90l",
      {{0, 0, 0.478}, {0.050, 0, 0}, {0, 0.050, 0.500}, {0, 0, 0}, {0, 0, 0.550}, {0, 0, 0.100}},
      {true, false, false, true, false, true},
      {-100, -40, 0, -90, 0, -180},
      {10, 120, 145, 90, 140, 180},
      {-0.568, 0.673, -0.341}};
}

inline ArmGeometry Rx130b() {
  return {"rx130b",
          {{0, 0, 0.550}, {0, 0, 0}, {0, 0, 0.625}, {0, 0, 0}, {0, 0, 0.625}, {0, 0, 0.110}},
          {true, false, false, true, false, true},
          {0, -40, 0, -90, 0, -180},
          {110, 120, 142.5, 90, 120, 180},
          {-0.548, -0.912, -0.349}};
}

// World frame of the last link (j6) at q; its origin is the flange point, its z the tool axis.
inline Eigen::Isometry3d WorldFromLink6(const ArmGeometry& arm,
                                        const Eigen::Matrix<double, 6, 1>& q) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translation() = arm.base_in_world;
  for (int j = 0; j < 6; ++j) {
    t.translate(arm.origins[j]);
    t.rotate(Eigen::AngleAxisd(
        q(j), arm.axis_is_z[j] ? Eigen::Vector3d::UnitZ() : Eigen::Vector3d::UnitY()));
  }
  return t;
}

inline void TcpAndFlange(const ArmGeometry& arm, const Eigen::Matrix<double, 6, 1>& q,
                         Eigen::Vector3d* tcp, Eigen::Vector3d* flange) {
  const Eigen::Isometry3d t = WorldFromLink6(arm, q);
  *flange = t.translation();
  *tcp = *flange + arm.tcp_offset * t.linear().col(2);
}

// Analytic TCP Jacobian (3 x 6, m/rad) of the closed form: column j = axis_j x (tcp - o_j).
inline Eigen::Matrix<double, 3, 6> TcpJacobian(const ArmGeometry& arm,
                                               const Eigen::Matrix<double, 6, 1>& q) {
  Eigen::Matrix<double, 3, 6> jac;
  Eigen::Vector3d tcp, flange;
  TcpAndFlange(arm, q, &tcp, &flange);
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translation() = arm.base_in_world;
  for (int j = 0; j < 6; ++j) {
    t.translate(arm.origins[j]);
    const Eigen::Vector3d axis =
        t.linear() * (arm.axis_is_z[j] ? Eigen::Vector3d::UnitZ() : Eigen::Vector3d::UnitY());
    jac.col(j) = axis.cross(tcp - t.translation());
    t.rotate(Eigen::AngleAxisd(
        q(j), arm.axis_is_z[j] ? Eigen::Vector3d::UnitZ() : Eigen::Vector3d::UnitY()));
  }
  return jac;
}

// Uniform babbling in the working ranges, keeping samples with the TCP in the tray volume
// (x -0.2..0.5, y -0.3..0.5, z 0..0.35 m) and the gripper within `cone_deg` of straight down.
inline io::BabbleLog UniformBabble(const ArmGeometry& arm, int samples, unsigned seed,
                                   double cone_deg = 30) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  io::BabbleLog log;
  log.t.resize(samples);
  log.q.resize(samples, 6);
  log.tcp.resize(samples, 3);
  log.flange.resize(samples, 3);
  const double cos_cone = std::cos(cone_deg * M_PI / 180);
  int kept = 0;
  while (kept < samples) {
    Eigen::Matrix<double, 6, 1> q;
    for (int j = 0; j < 6; ++j) {
      const double lo = arm.work_lower_deg[j] * M_PI / 180, hi = arm.work_upper_deg[j] * M_PI / 180;
      q(j) = lo + (hi - lo) * u(rng);
    }
    const Eigen::Isometry3d t = WorldFromLink6(arm, q);
    if (-t.linear()(2, 2) < cos_cone) continue;
    const Eigen::Vector3d flange = t.translation();
    const Eigen::Vector3d tcp = flange + arm.tcp_offset * t.linear().col(2);
    if (tcp.x() < -0.2 || tcp.x() > 0.5 || tcp.y() < -0.3 || tcp.y() > 0.5 || tcp.z() < 0 ||
        tcp.z() > 0.35) {
      continue;
    }
    log.t(kept) = 0.1 * kept;
    log.q.row(kept) = q.transpose();
    log.tcp.row(kept) = tcp.transpose();
    log.flange.row(kept) = flange.transpose();
    ++kept;
  }
  return log;
}

// Network-space training data (z-scored inputs, targets scaled by one common factor) for 3
// (TCP) or 6 (TCP + flange) outputs from a uniform TX90L babbling log: `samples` for training
// and `validation` more.
struct NetworkData {
  Eigen::MatrixXd x, t;  // inputs x N, outputs x N
  Eigen::MatrixXd x_val, t_val;
  double scale = 1;  // m per output unit
};

inline NetworkData MakeNetworkData(int samples, int validation, int outputs, unsigned seed) {
  const io::BabbleLog log = UniformBabble(Tx90l(), samples + validation, seed);
  const Eigen::MatrixXd q = log.q.transpose();
  Eigen::MatrixXd s(outputs, q.cols());
  s.topRows(3) = log.tcp.transpose();
  if (outputs == 6) s.bottomRows(3) = log.flange.transpose();
  const Eigen::VectorXd qm = q.rowwise().mean();
  const Eigen::VectorXd qs = ((q.colwise() - qm).rowwise().squaredNorm() / q.cols()).cwiseSqrt();
  const Eigen::VectorXd sm = s.rowwise().mean();
  NetworkData d;
  d.scale = std::sqrt((s.colwise() - sm).squaredNorm() / s.size());
  const Eigen::MatrixXd xn = ((q.colwise() - qm).array().colwise() / qs.array()).matrix();
  const Eigen::MatrixXd tn = (s.colwise() - sm) / d.scale;
  d.x = xn.leftCols(samples);
  d.t = tn.leftCols(samples);
  d.x_val = xn.rightCols(validation);
  d.t_val = tn.rightCols(validation);
  return d;
}

}  // namespace bodyspace::testing
