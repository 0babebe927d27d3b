#pragma once

#include <iosfwd>
#include <string>

#include "datasets/babbler.h"
#include "datasets/driver_babbler.h"
#include "hw/simple_message_driver.h"

namespace bodyspace::datasets {

// Who moves the arm: the built-in simulation (RunBabble), or a real controller through the
// simple_message protocol (RunDriverBabble over SimpleMessageDriver).
enum class BabbleDriver { kSimulation, kSimpleMessage };
const char* ToString(BabbleDriver driver);

// `bodyspace babble`: babbling of one arm of a cell (simulated, or a real arm through its
// controller), or the import of a recorded log, written as a "babble" artifact: babble.csv,
// tcp.pcd (time order kept) and manifest.json. A real-arm run that fails part-way still writes
// the artifact with what was recorded (manifest metrics "complete": false) when it recorded
// anything; a dry run writes nothing and sends nothing.
struct BabbleStageOptions {
  std::string cell_path;    // cell file; empty: the built-in reference cell
  BabbleOptions babble;     // simulation settings (ignored when importing, but for the arm)
  std::string import_csv;   // when set, validate and import this recorded log instead
  std::string out_dir;      // artifact directory to create (not needed for a dry run)
  bool overwrite = false;   // replace an existing artifact

  BabbleDriver driver = BabbleDriver::kSimulation;
  hw::SimpleMessageDriverOptions simple_message;  // host, ports, timeouts (kSimpleMessage)
  DriverBabbleOptions real;  // speed cap, margins, goal tolerance (any driver but kSimulation)
  // Print the trajectory points a real run would send, planned on the simulated arm from its
  // home, instead of connecting to anything.
  bool dry_run = false;
  std::ostream* dry_run_out = nullptr;  // default std::cout; not owned
  // An external tracker's CSV (io/tracker_log.h) whose positions replace the kinematic TCP,
  // joined by host time stamp; read after the run, so the tracker may record during it.
  std::string tracker_csv;
  double tracker_max_gap = 0.05;  // s between the two tracker samples around a log sample

  bool IsValid(std::string* error) const;
};

// Throws Error on bad input (cell, imported log, tracker file), when the artifact cannot be
// written, or when a real-arm run failed before recording anything. A real-arm run that failed
// later returns its (unsuccessful) summary after writing the partial artifact.
BabbleSummary RunBabbleStage(const BabbleStageOptions& options);

}  // namespace bodyspace::datasets
