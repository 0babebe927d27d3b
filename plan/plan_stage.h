#pragma once

#include <string>

#include "plan/arm_models.h"
#include "plan/planner_strategy.h"
#include "plan/verified_planning.h"

namespace bodyspace::plan {

// `bodyspace plan`: plans on a scene (normally the detected one) with every arm's learnt models
// from MODELS_DIR/<arm>/{body,space} (and <arm>/reward with a learnt reward), verifies the
// program with the cell simulator and writes a "plan" artifact: program.json
// (bodyspace.program/1), report.json, val3/<App>/ per arm, ros/<arm>/step_<k>.yaml and
// ros/combined.yaml, figures/decision_<k>.png (the paper's Fig. 6 panels), figures/gantt.png,
// figures/top_view.png and figures/replay.html (the verified program in 3D, io/replay_page.h).
// Nothing is written when no program passes the simulator.
struct PlanStageOptions {
  std::string cell_path;   // empty: the built-in reference cell
  std::string models_dir;  // <arm>/body and <arm>/space for every arm (neural strategy only)
  std::string scene_path;  // bodyspace.scene/1
  std::string out_dir;     // artifact directory to create
  bool overwrite = false;
  bool figures = true;
  bool replay = true;          // figures/replay.html, written with the figures
  bool robot_programs = true;  // VAL3 and ROS files
  // When the scene is a detected one (its objects carry a confidence) the program is verified
  // against what the camera saw and must still pass where the objects really are: the
  // simulator's object margins (arm and held part to static objects) grow by each object's own
  // 99 % pose bound (io::PoseUncertainty; a stand's at its farthest corner), or by this many
  // metres for an object without one (scenes from before perception stated bounds). Parts and
  // holes whose bound exceeds the capture range or the insertion play are refused
  // (ScreenUncertainty, in the report's refused_for_uncertainty).
  double detection_margin = 0.003;
  VerifiedPlanningOptions planning;
  // kLearnt: every arm's MODELS_DIR/<arm>/reward instead of the paper's formula (neural only).
  RewardSource reward = RewardSource::kDefault;
  // kEngineered: the baseline on the true robot descriptions (no models are read).
  PlanStrategy strategy = PlanStrategy::kNeural;
  EngineeredVerifiedOptions engineered;

  bool IsValid(std::string* error) const;
};

// Throws Error for unreadable inputs or a failed write. A plan that cannot be verified is not
// an exception: the result's status is kFailed and nothing is written.
VerifiedPlan RunPlanStage(const PlanStageOptions& options);

// report.json of the artifact.
nlohmann::json PlanReportJson(const VerifiedPlan& plan);

}  // namespace bodyspace::plan
