#pragma once

#include <string>
#include <vector>

#include "hw/arm_perturbation.h"
#include "hw/cell.h"
#include "io/arm_deviation.h"
#include "io/babble_log.h"

namespace bodyspace::hw {

// Classical kinematic calibration of one arm from a babbling log measured by an external
// tracker: the deviations of io::ArmDeviation's geometric part (joint zero offsets, the six
// joint origins, the base and the tool mounting) that best explain the measured TCP and flange
// points, by Levenberg-Marquardt (Eigen's MINPACK port) on the position residuals. What an
// integrator would do before trusting offline programs; the learnt body model's rival.
//
// Of the 53 parameters many are redundant (a zero offset and a rotation of the joint origin
// about the same axis move the arm alike; a translation along a joint's own axis is the same
// as one of the next origin) or not observable from positions. The identifiable set is found
// numerically on the log: the parameter Jacobian at the description, columns scaled to unit
// norm, QR with column pivoting; parameters whose pivot falls below `rank_tolerance` of the
// largest are held at zero. Joint compliance is not modelled: it is what a geometric
// calibration leaves behind.
struct CalibrationOptions {
  int max_evaluations = 400;          // residual evaluations of the LM
  double rank_tolerance = 1e-6;       // relative |R_kk| below which a parameter is dropped
  int identifiability_samples = 600;  // log samples the identifiable set is chosen on
  int max_samples = 20000;            // log samples the fit uses (evenly spaced)
  bool use_flange = true;             // fit the flange points too (the log's second target)

  bool IsValid(std::string* error) const;
};

// Parameter k of the full vector: 0-5 zero offsets, 6-41 joint origins (per joint tx ty tz
// roll pitch yaw), 42-47 base (tx ty tz roll pitch yaw), 48-52 tool (tx ty tz tilt_x tilt_y).
inline constexpr int kCalibrationParameters = 53;
std::string CalibrationParameterName(int k);
Eigen::VectorXd DeviationToParameters(const io::ArmDeviation& d);
io::ArmDeviation ParametersToDeviation(const Eigen::VectorXd& x);

struct CalibrationSummary {
  std::string arm;
  int samples = 0;
  std::vector<int> identified;  // indices into the full vector
  std::vector<int> dropped;
  int evaluations = 0;
  std::string termination;
  // Position residuals (m) over the log, TCP only: the description's and the calibrated arm's.
  TcpErrorStats before, after;
  io::ArmDeviation deviation;  // profile "identified"

  std::string BriefReport() const;
  std::string FullReport() const;
};

// Which parameters `log` can identify for `described` (indices into the full vector).
std::vector<int> IdentifiableParameters(const Arm& described, const io::BabbleLog& log,
                                        const CalibrationOptions& options = {});

CalibrationSummary CalibrateArm(const Arm& described, const io::BabbleLog& log,
                                const CalibrationOptions& options = {});

// What `calibrated` leaves unexplained in `log`: the log with its TCP and flange columns
// replaced by measured minus calibrated positions (m). A body model trained on it is a learnt
// correction of the calibrated description (joint compliance, what the identification left).
io::BabbleLog ResidualLog(const Arm& calibrated, const io::BabbleLog& log);

// The description `urdf_path` with `deviation`'s geometric part folded in: zero offsets and
// joint origin errors into the revolute joints' origins, the base error into the first joint's
// origin (the base link stays where the cell puts it), the tool error into the origin of the
// first joint below the flange on the way to the tcp (the gripper's mount). A tool the cell
// file declares (options.tool) is written into the URDF, mounted with the tool error, as a
// `bodyspace_tool` link with its shapes and a `tcp` link, so that the calibrated description
// stands on its own. Written through urdfdom's exporter.
std::string CalibratedUrdf(const std::string& urdf_path, const io::ArmDeviation& deviation,
                           const RobotLoadOptions& options = {});

}  // namespace bodyspace::hw
