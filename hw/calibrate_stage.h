#pragma once

#include <string>

#include "hw/kinematic_calibration.h"

namespace bodyspace::hw {

// `bodyspace calibrate`: a classical kinematic calibration of one arm from a tracker-measured
// babbling log -> artifact with the calibrated URDF (calibrated.urdf), the identified deviations
// in the cell file's form (deviation.json), the report (report.json) and what the calibration
// leaves unexplained as a babbling log (residual.csv: measured minus calibrated points).
struct CalibrateStageOptions {
  std::string cell_path;  // empty: the built-in reference cell
  std::string log_path;   // babble artifact or babble.csv
  std::string arm;        // default: the arm the babble artifact names
  std::string out_dir;
  bool overwrite = false;
  CalibrationOptions calibration;

  bool IsValid(std::string* error) const;
};

CalibrationSummary RunCalibrateStage(const CalibrateStageOptions& options);

}  // namespace bodyspace::hw
