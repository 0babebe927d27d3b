#pragma once

#include <ostream>
#include <string>
#include <vector>

#include "datasets/babbler.h"
#include "hw/arm_driver.h"
#include "hw/cell.h"
#include "io/babble_log.h"

namespace bodyspace::datasets {

// Motor babbling of an arm behind a driver (a real controller, or the simulated arm for a dry
// run): the same random goals as the simulated babbling, but every goal and the joint-space
// path to it is checked BEFORE it is sent (URDF joint limits and working range, table
// clearance, the cell's keep-out boxes, the other arms standing at home), the speed override
// is capped, and the samples are the joint states the controller reports, subsampled to the
// sample rate on the controller's clock, with TCP and flange from the arm's true kinematics.
// What babbling through a driver adds to BabbleOptions (arm, samples, seed, rate, volume, table
// clearance, which keep their meaning).
struct DriverBabbleOptions {
  double max_speed_override = 0.25;  // cap on babble.speed_override for real arms
  double keep_out_margin = 0.02;     // m, every link capsule outside each keep-out box by this
  double other_arm_margin = 0.05;    // m, from the other arms' capsules at their homes
  double goal_tolerance = 2e-3;      // rad, max joint error at which a goal counts as reached
  // s of controller time beyond twice the planned move duration before a goal that was not
  // reached ends the run (the arm was stopped at the pendant, or is much slower than planned).
  double settle_time = 3.0;
  bool dry_run = false;                 // print each point instead of sending it (driver unused
                                        // but for the simulated arm the caller passes)
  std::ostream* dry_run_out = nullptr;  // where the dry run prints; not owned

  bool IsValid(std::string* error) const;
};

// What the babbling recorded besides the log: the host's receive time of each kept sample
// (s since the UNIX epoch), to join an external tracker's log (tracker_join.h).
struct DriverBabbleRecord {
  std::vector<double> host_time;
};

// Babbles through `driver` (connected here) until babble.samples are kept or the driver
// fails. Always fills `log` (and `record`, when given) with what was recorded, also on
// failure; the summary says why it stopped. Stops the arm before returning on every path.
BabbleSummary RunDriverBabble(const hw::Cell& cell, const BabbleOptions& babble,
                              const DriverBabbleOptions& options, hw::ArmDriver* driver,
                              io::BabbleLog* log, DriverBabbleRecord* record = nullptr);

// Why `q` (or the straight joint-space path to it from `from`, at <= 1 deg steps) may not be
// commanded; empty when it may. Exposed for the tests and the dry run.
std::string UnsafeReason(const hw::Cell& cell, const hw::Arm& arm, const BabbleOptions& babble,
                         const DriverBabbleOptions& options, const hw::Joints& q);

}  // namespace bodyspace::datasets
