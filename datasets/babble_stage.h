#pragma once

#include <string>

#include "datasets/babbler.h"

namespace bodyspace::datasets {

// `bodyspace babble`: simulated babbling of one arm of a cell, or the import of a recorded log,
// written as a "babble" artifact: babble.csv, tcp.pcd (time order kept) and manifest.json.
struct BabbleStageOptions {
  std::string cell_path;    // cell file; empty: the built-in reference cell
  BabbleOptions babble;     // simulation settings (ignored when importing, but for the arm)
  std::string import_csv;   // when set, validate and import this recorded log instead
  std::string out_dir;      // artifact directory to create
  bool overwrite = false;   // replace an existing artifact

  bool IsValid(std::string* error) const;
};

// Throws Error on bad input (cell, imported log) or when the artifact cannot be written.
BabbleSummary RunBabbleStage(const BabbleStageOptions& options);

}  // namespace bodyspace::datasets
