#include "hw/calibrate_stage.h"

#include "io/atomic_file.h"
#include "io/babble_log.h"
#include "io/cell.h"
#include "io/error.h"
#include "io/manifest.h"

namespace bodyspace::hw {
namespace {

nlohmann::json StatsJson(const TcpErrorStats& s) {
  return {{"rmse_mm", s.rms * 1e3},
          {"p95_mm", s.p95 * 1e3},
          {"p99_mm", s.p99 * 1e3},
          {"max_mm", s.max * 1e3},
          {"samples", s.samples}};
}

}  // namespace

bool CalibrateStageOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& what) {
    if (error != nullptr) *error = what;
    return false;
  };
  if (log_path.empty()) return fail("--log is required");
  if (out_dir.empty()) return fail("--out is required");
  return calibration.IsValid(error);
}

CalibrationSummary RunCalibrateStage(const CalibrateStageOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw Error("invalid options: " + error);
  const std::string cell_path =
      options.cell_path.empty() ? io::ReferenceCellPath() : options.cell_path;
  const Cell cell = Cell::Load(cell_path);
  std::string arm_name;
  const io::BabbleLog log = io::ReadBabbleInput(options.log_path, &arm_name);
  if (!options.arm.empty()) {
    Require(arm_name.empty() || arm_name == options.arm, options.log_path,
            "the log is of arm '" + arm_name + "', not '" + options.arm + "'");
    arm_name = options.arm;
  }
  Require(!arm_name.empty(), options.log_path, "the log names no arm; pass --arm");
  // The calibration starts from what the cell knows: the description, never the arm as built.
  const Arm& described = cell.arm(arm_name);

  io::ArtifactWriter writer(options.out_dir, "calibration", options.overwrite);
  writer.AddInput("log", options.log_path);
  writer.AddInput("cell", cell_path);
  const CalibrationSummary summary = CalibrateArm(described, log, options.calibration);
  io::WriteFileAtomic(writer.PathFor("calibrated.urdf"),
                      CalibratedUrdf(described.description.urdf, summary.deviation,
                                     {cell.description().packages, described.description.tool}));
  // The residual as a babbling log, for `train-body --log DIR/residual.csv` (the correction).
  const Arm calibrated = ApplyDeviation(described, summary.deviation);
  io::WriteBabbleLog(writer.PathFor("residual.csv").string(), ResidualLog(calibrated, log));
  io::WriteFileAtomic(writer.PathFor("deviation.json"),
                      io::ArmDeviationToJson(summary.deviation).dump(2) + "\n");
  nlohmann::json report;
  report["arm"] = arm_name;
  report["samples"] = summary.samples;
  report["termination"] = summary.termination;
  report["evaluations"] = summary.evaluations;
  report["before"] = StatsJson(summary.before);
  report["after"] = StatsJson(summary.after);
  for (int k : summary.identified) report["identified"].push_back(CalibrationParameterName(k));
  for (int k : summary.dropped) report["dropped"].push_back(CalibrationParameterName(k));
  io::WriteFileAtomic(writer.PathFor("report.json"), report.dump(2) + "\n");
  io::Manifest& m = writer.manifest();
  m.producer.options = {{"max_evaluations", options.calibration.max_evaluations},
                        {"rank_tolerance", options.calibration.rank_tolerance},
                        {"max_samples", options.calibration.max_samples},
                        {"use_flange", options.calibration.use_flange}};
  m.metrics["arm"] = arm_name;
  m.metrics["parameters_identified"] = static_cast<int>(summary.identified.size());
  m.metrics["residual_before_rmse_mm"] = summary.before.rms * 1e3;
  m.metrics["residual_after_rmse_mm"] = summary.after.rms * 1e3;
  m.metrics["residual_after_p99_mm"] = summary.after.p99 * 1e3;
  m.metrics["residual_after_max_mm"] = summary.after.max * 1e3;
  writer.Commit();
  return summary;
}

}  // namespace bodyspace::hw
