#include "hw/arm_perturbation.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <random>
#include <sstream>

#include "hw/reachability.h"
#include "io/error.h"
#include "io/statistics.h"

namespace bodyspace::hw {
namespace {

constexpr double kDegree = M_PI / 180.0;

// The shape of an uncalibrated arm's errors, before scaling to the profile's RMS target
// (sigma per component; notebooks_docs/true_arms.md gives the sources).
constexpr double kZeroOffsetSigma = 0.01 * kDegree;  // mastering
constexpr double kOriginShiftSigma = 0.1e-3;         // machining and assembly, m
constexpr double kOriginTurnSigma = 0.01 * kDegree;  // axis misalignment
constexpr double kBaseShiftSigma = 0.3e-3;           // base registration, m
constexpr double kBaseTurnSigma = 0.01 * kDegree;
constexpr double kToolShiftSigma = 0.1e-3;  // tool flange fit, m
constexpr double kToolTiltSigma = 0.02 * kDegree;

// Link masses from the links' lengths (upper arm and forearm as hollow castings, motors at the
// elbow and wrist) and joint stiffness of a 100-200 kg six-axis arm at the shoulder and elbow.
io::JointCompliance ComplianceOf(const Arm& arm) {
  io::JointCompliance c;
  const std::vector<Eigen::Isometry3d> frames = arm.model.ForwardKinematics(arm.home());
  auto length = [&](int from, int to) {
    return (frames[to].translation() - frames[from].translation()).norm();
  };
  c.link_mass << 30.0, 40.0 * length(2, 3) + 2.0, 8.0, 25.0 * length(4, 5) + 1.0, 3.0, 1.0;
  c.tool_mass = 2.0;  // PG70 (1.4 kg), fingers and a fuse
  c.stiffness << 0.0, 1.2e6, 6e5, 0.0, 0.0, 0.0;
  return c;
}

double Uniform(std::mt19937_64& rng, double lo, double hi) {
  return std::uniform_real_distribution<double>(lo, hi)(rng);
}

// The profile's RMS target (m) for the TCP error over the tray.
double RmsTarget(DeviationProfile profile, std::mt19937_64& rng) {
  switch (profile) {
    case DeviationProfile::kUncalibrated:
      return Uniform(rng, 1.0e-3, 2.0e-3);
    case DeviationProfile::kCalibrated:
      return Uniform(rng, 0.1e-3, 0.3e-3);
    case DeviationProfile::kExact:
      return 0.0;
  }
  return 0.0;
}

io::ArmDeviation Scaled(const io::ArmDeviation& shape, double s) {
  io::ArmDeviation d = shape;
  d.joint_zero_offsets *= s;
  for (io::PoseError& p : d.joint_origins) {
    p.translation *= s;
    p.rpy *= s;
  }
  d.base.translation *= s;
  d.base.rpy *= s;
  d.tool.translation *= s;
  d.tool.rpy *= s;
  return d;
}

unsigned ArmSeed(unsigned seed, const std::string& arm) {
  // Each arm of a cell gets its own draw from one seed, stable under reordering the arms.
  return static_cast<unsigned>(std::hash<std::string>{}(arm) ^ (0x9e3779b9u * (seed + 1)));
}

}  // namespace

const char* ToString(DeviationProfile profile) {
  switch (profile) {
    case DeviationProfile::kUncalibrated:
      return "uncalibrated";
    case DeviationProfile::kCalibrated:
      return "calibrated";
    case DeviationProfile::kExact:
      return "exact";
  }
  return "unknown";
}

DeviationProfile DeviationProfileFromString(const std::string& name) {
  for (DeviationProfile p :
       {DeviationProfile::kUncalibrated, DeviationProfile::kCalibrated, DeviationProfile::kExact}) {
    if (name == ToString(p)) return p;
  }
  throw Error("unknown deviation profile \"" + name + "\" (uncalibrated, calibrated, exact)");
}

bool PerturbOptions::IsValid(std::string* error) const {
  if (workspace_samples < 10 || workspace_samples > 100000) {
    if (error != nullptr) *error = "workspace_samples: must be in [10, 100000]";
    return false;
  }
  return true;
}

std::vector<Joints> TrayWorkspaceConfigurations(const Arm& arm, int count, unsigned seed,
                                                double min_z, double max_z) {
  std::mt19937_64 rng(seed);
  std::vector<Joints> out;
  out.reserve(static_cast<std::size_t>(count));
  TopDownIkOptions ik;
  ik.restarts = 2;  // a miss is just skipped: most tray points are reached from the aimed start
  const io::TrayDescription& tray = arm.tray;
  // Far more draws than kept: an arm reaches only its side of the tray.
  for (int draw = 0; draw < 40 * count && static_cast<int>(out.size()) < count; ++draw) {
    const Eigen::Vector3d p(Uniform(rng, tray.min_xy.x(), tray.max_xy.x()),
                            Uniform(rng, tray.min_xy.y(), tray.max_xy.y()),
                            Uniform(rng, min_z, max_z));
    const double j6 = Uniform(rng, arm.work_lower()[5], arm.work_upper()[5]);
    Joints start = 0.5 * (arm.work_lower() + arm.work_upper());
    start[5] = j6;
    if (arm.model.DistanceToShoulderCircle(arm.world_from_base.inverse() * p) >
        arm.model.reach_geometry().max_shoulder_to_tcp) {
      continue;
    }
    const TopDownIkResult r = SolveTopDownIk(arm, p, ik, start);
    if (r.success) out.push_back(r.q);
  }
  return out;
}

TcpErrorStats TcpErrorStatsOf(const std::vector<double>& distances) {
  TcpErrorStats s;
  s.samples = static_cast<int>(distances.size());
  if (distances.empty()) return s;
  double sum = 0.0;
  for (double d : distances) sum += d * d;
  s.rms = std::sqrt(sum / static_cast<double>(distances.size()));
  s.p95 = io::Quantile(distances, 0.95);
  s.p99 = io::Quantile(distances, 0.99);
  s.max = *std::max_element(distances.begin(), distances.end());
  return s;
}

std::string Millimetres(double metres) {
  std::ostringstream s;
  s.setf(std::ios::fixed);
  s.precision(3);
  s << metres * 1e3;
  return s.str();
}

TcpErrorStats CompareTcp(const Arm& described, const Arm& built, const std::vector<Joints>& qs) {
  std::vector<double> e;
  e.reserve(qs.size());
  for (const Joints& q : qs) e.push_back((built.TcpInWorld(q) - described.TcpInWorld(q)).norm());
  return TcpErrorStatsOf(e);
}

Arm ApplyDeviation(const Arm& described, const io::ArmDeviation& deviation) {
  Arm built = described;
  built.as_built = true;
  built.model = described.model.WithDeviation(deviation);
  built.world_from_base = described.world_from_base * deviation.base.Transform();
  built.description.deviation = deviation;
  return built;
}

io::ArmDeviation DrawDeviation(const Arm& described, const PerturbOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw Error("invalid perturbation options: " + error);
  io::ArmDeviation shape;
  shape.profile = ToString(options.profile);
  shape.seed = options.seed;
  if (options.profile == DeviationProfile::kExact) return shape;

  std::mt19937_64 rng(ArmSeed(options.seed, described.name()));
  std::normal_distribution<double> gauss(0.0, 1.0);
  auto draw = [&](double sigma) { return sigma * gauss(rng); };
  for (int i = 0; i < 6; ++i) shape.joint_zero_offsets[i] = draw(kZeroOffsetSigma);
  for (io::PoseError& p : shape.joint_origins) {
    for (int k = 0; k < 3; ++k) p.translation[k] = draw(kOriginShiftSigma);
    for (int k = 0; k < 3; ++k) p.rpy[k] = draw(kOriginTurnSigma);
  }
  for (int k = 0; k < 3; ++k) shape.base.translation[k] = draw(kBaseShiftSigma);
  for (int k = 0; k < 3; ++k) shape.base.rpy[k] = draw(kBaseTurnSigma);
  for (int k = 0; k < 3; ++k) shape.tool.translation[k] = draw(kToolShiftSigma);
  shape.tool.rpy = Eigen::Vector3d(draw(kToolTiltSigma), draw(kToolTiltSigma), 0.0);
  if (options.compliance) shape.compliance = ComplianceOf(described);
  const double target = RmsTarget(options.profile, rng);

  // Scale the geometric part until the error meets the target; RMS grows monotonically with
  // the scale, so bisection on [0, hi] converges.
  const std::vector<Joints> qs =
      TrayWorkspaceConfigurations(described, options.workspace_samples, options.seed + 17);
  Require(!qs.empty(), described.name(), "no configuration of the arm reaches the tray");
  // An uncalibrated arm's target is its whole error; a calibrated arm's is the geometric
  // residual, with compliance on top (a geometric calibration does not model it).
  io::ArmDeviation measured_shape = shape;
  if (options.profile == DeviationProfile::kCalibrated) measured_shape.compliance.reset();
  auto rms_at = [&](double s) {
    return CompareTcp(described, ApplyDeviation(described, Scaled(measured_shape, s)), qs).rms;
  };
  double lo = 0.0, hi = 1.0;
  while (rms_at(hi) < target && hi < 64.0) hi *= 2.0;
  if (rms_at(lo) >= target) return Scaled(shape, 0.0);  // compliance alone meets it
  for (int it = 0; it < 40; ++it) {
    const double mid = 0.5 * (lo + hi);
    (rms_at(mid) < target ? lo : hi) = mid;
  }
  io::ArmDeviation d = Scaled(shape, 0.5 * (lo + hi));
  // The scaled draw must still be a valid cell entry.
  for (int i = 0; i < 6; ++i) {
    d.joint_zero_offsets[i] =
        std::clamp(d.joint_zero_offsets[i], -io::kMaxJointZeroOffset, io::kMaxJointZeroOffset);
  }
  return d;
}

}  // namespace bodyspace::hw
