#pragma once

#include <string>

#include "perception/perceive.h"

namespace bodyspace::perception {

// `bodyspace perceive`: detects the objects on the tray in an RGB-D frame (or a world-frame
// point cloud from any sensor) and writes them as a bodyspace.scene/1 file with a confidence per
// object.
struct PerceiveStageOptions {
  std::string cell_path;   // cell file; empty: the built-in reference cell
  std::string frame_dir;   // a "frame" artifact (io/frame_format.h) ...
  std::string cloud_path;  // ... or a PCD of world-frame points (exactly one of the two)
  std::string out_path;    // scene file to write
  std::string debug_png;   // optional overlay of the detections on the colour image (frames only)
  bool overwrite = false;  // replace an existing scene file
  PerceptionOptions perception;

  bool IsValid(std::string* error) const;
};

// Throws Error on bad inputs (missing or corrupt frame, empty cloud, no tray in view) or when the
// output cannot be written.
PerceptionSummary RunPerceiveStage(const PerceiveStageOptions& options);

}  // namespace bodyspace::perception
