#pragma once

#include <string>

#include "hw/sim.h"

namespace bodyspace::hw {

// `bodyspace sim`: reads a cell, a scene and a program, simulates (hw::Simulate) and writes a
// "sim-report" artifact: report.json (io/sim_report.h), top_view.png, gantt.png, replay.html
// (the execution in 3D, io/replay_page.h) and manifest.json. The artifact is written for a failing
// program too: that is when it is read.
struct SimStageOptions {
  std::string cell_path;     // cell file; empty: the built-in reference cell
  std::string scene_path;    // bodyspace.scene/1
  std::string program_path;  // bodyspace.program/1
  std::string out_dir;       // artifact directory to create
  bool overwrite = false;    // replace an existing artifact
  bool figures = true;       // write the PNG figures (and, with `replay`, replay.html)
  bool replay = true;        // write replay.html along with the figures
  // The scene the program was planned on, when it is not `scene_path` (a detected one): the
  // program's digest is checked against it, and the true scene is simulated under its ids
  // (hw::MatchToPlannedScene, objects matched within match_distance).
  std::string planned_scene_path;
  double match_distance = 0.02;  // m
  SimOptions sim;

  bool IsValid(std::string* error) const;
};

// Throws Error when an input cannot be read (bad files fail with the reader's message) or the
// artifact cannot be written; a program that is unsafe or incorrect is not an error here: the
// summary says so.
SimulationSummary RunSimStage(const SimStageOptions& options);

}  // namespace bodyspace::hw
