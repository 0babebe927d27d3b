#pragma once

#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "io/controller_io.h"

namespace bodyspace::hw {

// `bodyspace deploy`: one arm's VAL3 application from a plan artifact, laid out as a Stäubli
// controller's usr/usrapp/ holds it (usrapp/<App>/<App>.pjx, <App>.dtx and the .pgx programs;
// see io/val3_writer.h), plus the steps to transfer and load it. No network transfer: copying
// to the controller stays with the operator. The tool and the straight moves come from the
// cell's arm descriptions (hw/val3_export.h), so deploy lives in hw/; the wiring from the cell
// file's controller_io, with the flags below on top, so a re-deploy keeps a cell's wiring.
struct DeployOptions {
  std::string plan_dir;  // a "plan" artifact (program.json, manifest.json)
  std::string arm;       // the arm whose application to lay out
  std::string to_dir;    // plays the controller's usr/usrapp/: the application goes in <to>/<App>/
  bool overwrite = false;  // replace an existing <to>/<App>/
  // mdesc speed (% of nominal joint speeds); default: the plan's speed override, as the plan's
  // own val3/ export uses, else Val3Options' default.
  std::optional<double> speed_percent;
  // The cell file; empty: the plan's "cell" input, else the built-in reference cell.
  std::string cell_path;
  // Wiring of this arm's controller over the cell file's (io/controller_io.h).
  std::optional<std::string> gripper_output;      // "BasicIO-1\%Q0"
  std::optional<std::string> part_present_input;  // "BasicIO-1\%I0"
  std::optional<io::IoBlock> step_outputs;
  std::map<std::string, io::IoBlock> peer_inputs;  // peer arm -> where its counter comes in
  bool IsValid(std::string* error) const;
};

struct DeploySummary {
  std::string arm;
  std::string application;         // "bsRx130b"
  std::filesystem::path folder;    // <to>/<App>
  std::vector<std::string> files;  // in the folder
  double speed_percent = 0.0;
  std::vector<std::string> other_arms;  // arms of the plan whose applications must run too
  io::ControllerIo io;                  // the wiring written
  int linear_moves = 0;                 // moves written as movel to a pointRx
  std::string BriefReport() const;
  // The transfer and start steps for the operator.
  std::string TransferSteps() const;
};

// Throws Error naming the plan, the file or the arm when the plan is missing, not verified, or
// has no program for the arm; when the application exists and overwrite is off. The folder
// appears whole or not at all (staged next to it, then renamed).
DeploySummary RunDeploy(const DeployOptions& options);

}  // namespace bodyspace::hw
