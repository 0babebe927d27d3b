#pragma once

#include <string>
#include <vector>

#include "hw/cell.h"
#include "io/arm_deviation.h"

namespace bodyspace::hw {

// How far a simulated arm as built is from its description. Magnitudes and their sources are
// in notebooks_docs/true_arms.md:
//  - uncalibrated: an arm as delivered and mastered, its base registered to the world by
//    touching points: TCP error 1-2 mm RMS over the tray (the target is drawn per seed);
//  - calibrated: what a classical geometric calibration leaves, 0.1-0.3 mm RMS;
//  - exact: the arm is its description.
enum class DeviationProfile { kUncalibrated, kCalibrated, kExact };
const char* ToString(DeviationProfile profile);
DeviationProfile DeviationProfileFromString(const std::string& name);  // throws Error

struct PerturbOptions {
  DeviationProfile profile = DeviationProfile::kUncalibrated;
  unsigned seed = 1;
  // Joint deflection under gravity (io::JointCompliance) on top of the geometric errors.
  bool compliance = true;
  int workspace_samples = 300;  // configurations the RMS target is measured on

  bool IsValid(std::string* error) const;
};

// Configurations over the planner's workspace of `arm`: the TCP at points drawn uniformly in
// the tray from `min_z` to `max_z` (grasp to approach heights), gripper straight down, j6
// uniform in its working range, solved with the arm's own top-down IK (hw::SolveTopDownIk);
// points the arm cannot reach are skipped. Deterministic per seed.
std::vector<Joints> TrayWorkspaceConfigurations(const Arm& arm, int count, unsigned seed,
                                                double min_z = 0.01, double max_z = 0.15);

// TCP position error (m) of `built` against `described` at the configurations.
struct TcpErrorStats {
  double rms = 0.0, p95 = 0.0, p99 = 0.0, max = 0.0;
  int samples = 0;
};
TcpErrorStats CompareTcp(const Arm& described, const Arm& built, const std::vector<Joints>& qs);
// RMS, p95, p99 (io::Quantile) and max of per-sample TCP distances (m).
TcpErrorStats TcpErrorStatsOf(const std::vector<double>& distances);
// "1.234": metres as millimetres with three decimals, for the reports.
std::string Millimetres(double metres);

// The arm `described` with `deviation` applied (model and base), as Cell does for true_arms().
Arm ApplyDeviation(const Arm& described, const io::ArmDeviation& deviation);

// Draws a realistic arm as built for `described`: joint zero offsets, joint origin errors, a
// base registration error and a tool mounting error of the profile's shape, scaled so that the
// TCP error over the tray workspace meets the profile's RMS target drawn from the seed, plus
// joint compliance (not scaled: it is physics). Deterministic per (seed, arm name).
io::ArmDeviation DrawDeviation(const Arm& described, const PerturbOptions& options);

}  // namespace bodyspace::hw
