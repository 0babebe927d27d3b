#include "plan/arm_belief.h"

#include <random>
#include <vector>

#include "hw/arm_perturbation.h"
#include "hw/kinematic_calibration.h"
#include "io/error.h"
#include "io/json_fields.h"
#include "io/manifest.h"

namespace bodyspace::plan {
namespace fs = std::filesystem;

namespace {

// The p99 (m) an artifact's manifest records, or `fallback` when it has none.
double ManifestMm(const io::Manifest& m, const std::string& key, double fallback) {
  if (m.metrics.contains(key) && m.metrics[key].is_number())
    return m.metrics[key].get<double>() * 1e-3;
  return fallback;
}

}  // namespace

std::optional<ArmBelief> LoadArmBelief(const std::string& arm, const fs::path& arm_dir) {
  const fs::path calibration = arm_dir / "calibration";
  if (!fs::exists(calibration)) return std::nullopt;
  ArmBelief b;
  b.measured = true;
  try {
    const io::Manifest m = io::ReadAndVerifyArtifact(calibration, "calibration");
    if (m.metrics.contains("arm") && m.metrics["arm"].is_string() && m.metrics["arm"] != arm) {
      throw Error("is the calibration of " + m.metrics["arm"].get<std::string>());
    }
    const fs::path file = calibration / "deviation.json";
    b.deviation =
        io::ArmDeviationFromJson(io::JsonFields(io::ReadJsonFile(file.string()), file.string()));
    b.error_bound =
        ManifestMm(m, "residual_after_p99_mm", ManifestMm(m, "residual_after_max_mm", 1e-3));
    b.source = "calibration";
  } catch (const Error& e) {
    throw Error("arm " + arm + ": calibration " + calibration.string() + ": " + e.what());
  }
  const fs::path correction = arm_dir / "correction";
  if (fs::exists(correction)) {
    try {
      io::ReadAndVerifyArtifact(correction, "body-model");
      b.correction = learn::BodyModel::Load(correction);
      if (!b.correction->HasFlange() && b.correction->num_outputs() < 3)
        throw Error("predicts no TCP");
      // Loaded and reported; the bound stays the calibration's, which is what the planner
      // closes its loop on and verifies with (PlanningSpace).
      b.source = "calibration+correction";
    } catch (const Error& e) {
      throw Error("arm " + arm + ": correction " + correction.string() + ": " + e.what());
    }
  }
  return b;
}

ArmBelief FitDescriptionToBody(const hw::Arm& described, const learn::BodyModel& body,
                               double body_error) {
  std::vector<hw::Joints> qs = hw::TrayWorkspaceConfigurations(described, 600, 31);
  std::mt19937_64 rng(37);
  std::normal_distribution<double> wrist(0.0, 0.25);
  for (hw::Joints& q : qs) {
    for (int i = 3; i < 6; ++i) q[i] += wrist(rng);
    q = q.cwiseMax(described.work_lower()).cwiseMin(described.work_upper());
  }
  io::BabbleLog log;
  log.Resize(static_cast<int>(qs.size()));
  for (int i = 0; i < log.size(); ++i) {
    log.t[i] = i;
    log.q.row(i) = qs[i].transpose();
    const Eigen::VectorXd p = body.Predict(qs[i]);
    log.tcp.row(i) = p.head<3>().transpose();
    log.flange.row(i) =
        (body.HasFlange() ? Eigen::Vector3d(p.segment<3>(3)) : described.FlangeInWorld(qs[i]))
            .transpose();
  }
  hw::CalibrationOptions o;
  o.use_flange = body.HasFlange();
  const hw::CalibrationSummary s = hw::CalibrateArm(described, log, o);
  ArmBelief b;
  b.source = "body model";
  b.deviation = s.deviation;
  b.deviation.profile = "fitted to the body model";
  b.error_bound = s.after.p99 + body_error;
  return b;
}

TcpSensor::Reading BeliefTcpSensor::Measure(const hw::Joints& q) const {
  const hw::RobotModel::EndPoints e = arm_.EndPointsInWorld(q);
  Reading r{e.tcp, e.flange, e.tool_axis};
  if (correction_ != nullptr) {
    const Eigen::VectorXd c = correction_->Predict(q);
    r.tcp += c.head<3>();
    if (c.size() >= 6) r.flange += c.segment<3>(3);
  }
  return r;
}

}  // namespace bodyspace::plan
