#pragma once

#include <string>
#include <vector>

#include "hw/arm_perturbation.h"
#include "hw/robot_model.h"

namespace bodyspace::hw {

// `bodyspace cell`: draws the arms as built of a cell (--perturb) and reports how far each is
// from its description over the tray workspace.
struct CellStageOptions {
  std::string cell_path;  // input cell; empty: the built-in reference cell
  std::string out_path;   // cell file to write (with --perturb)
  bool perturb = false;
  PerturbOptions perturb_options;
  bool overwrite = false;
  int report_samples = 1000;  // workspace configurations of the report
  // Where to draw each arm's collision meshes with their fitted capsules (<arm>_collision.png);
  // empty: no figures.
  std::string figures_dir;

  bool IsValid(std::string* error) const;
};

struct CellArmReport {
  std::string arm;
  std::vector<MeshCapsuleFit> mesh_fits;  // how the description's meshes became capsules
  std::string collision_figure;           // the drawing of them, if written
  std::string profile;                    // "none" when the arm is its description
  TcpErrorStats tcp;                      // as built against described, over the tray workspace
  TcpErrorStats rigid;                    // the same without joint compliance
};

struct CellStageSummary {
  std::string cell;
  std::vector<CellArmReport> arms;
  std::string written;  // the cell file written, if any

  std::string BriefReport() const;
  std::string FullReport() const;
};

CellStageSummary RunCellStage(const CellStageOptions& options);

}  // namespace bodyspace::hw
