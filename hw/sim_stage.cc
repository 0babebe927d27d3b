#include "hw/sim_stage.h"

#include <algorithm>
#include <optional>

#include "hw/cell.h"
#include "hw/replay.h"
#include "hw/scene_matching.h"
#include "hw/sim_figures.h"
#include "io/error.h"
#include "io/manifest.h"
#include "io/program.h"
#include "io/scene.h"
#include "io/sim_report.h"

namespace bodyspace::hw {

bool SimStageOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& what) {
    if (error != nullptr) *error = what;
    return false;
  };
  if (scene_path.empty()) return fail("scene_path: a scene file is required");
  if (program_path.empty()) return fail("program_path: a program file is required");
  if (out_dir.empty()) return fail("out_dir: an output directory is required");
  if (!(match_distance > 0.0 && match_distance <= 0.1)) {
    return fail("match_distance: must be in (0, 0.1] m");
  }
  return sim.IsValid(error);
}

void ApplyCellGrippers(const Cell& cell, SimOptions* options) {
  double capture = INFINITY, close = 0.0;
  bool centring = true;
  for (const Arm& arm : cell.arms()) {
    const io::GripperDescription& g = arm.description.gripper;
    capture = std::min(capture, g.capture_range);
    close = std::max(close, g.close_time);
    centring = centring && g.centring;
  }
  if (cell.arms().empty()) return;
  options->world.grasp_position_tolerance = capture;
  options->world.centring_fingers = centring;
  options->min_gripper_time = close;
}

SimulationSummary RunSimStage(const SimStageOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw Error("invalid options: " + error);
  const std::string cell_path =
      options.cell_path.empty() ? io::ReferenceCellPath() : options.cell_path;
  const Cell cell = Cell::Load(cell_path);
  io::Scene scene = io::ReadScene(options.scene_path, cell.catalogue());
  const io::Program program = io::ReadProgram(options.program_path);
  SimOptions sim = options.sim;
  ApplyCellGrippers(cell, &sim);
  std::optional<SceneMatch> match;
  if (!options.planned_scene_path.empty()) {
    const io::Scene planned = io::ReadScene(options.planned_scene_path, cell.catalogue());
    if (sim.check_scene_digest && program.scene_sha256 != io::SceneDigest(planned)) {
      throw Error(options.program_path + ": planned for another scene than " +
                  options.planned_scene_path + " (scene_sha256 differs)");
    }
    match = MatchToPlannedScene(scene, planned, cell.catalogue(), options.match_distance);
    scene = match->truth_as_planned;
    sim.check_scene_digest = false;  // checked against the planned-on scene above
  }

  // Claim the destination before the work, so an existing artifact fails fast.
  io::ArtifactWriter writer(options.out_dir, io::kSimReportKind, options.overwrite);
  SimulationSummary summary = Simulate(cell, scene, program, sim);
  if (match) {
    for (const std::string& id : match->unseen) {
      summary.report.warnings.push_back("true object " + id + " was not in the planned-on scene");
    }
    for (const std::string& id : match->phantoms) {
      summary.report.warnings.push_back("planned-on object " + id + " matches no true object");
    }
  }
  writer.AddInput("cell", cell_path);
  writer.AddInput("scene", options.scene_path);
  writer.AddInput("program", options.program_path);
  if (match) writer.AddInput("planned_scene", options.planned_scene_path);
  io::WriteSimReport(writer.PathFor(io::kSimReportFileName).string(), summary.report);
  if (options.figures) {
    SimTopView(cell, scene, summary).SavePng(writer.PathFor("top_view.png").string());
    SimGantt(summary).SavePng(writer.PathFor("gantt.png").string());
    if (options.replay) {
      ReplayOptions replay;
      replay.title = "bodyspace sim: " + options.program_path;
      replay.source = "sim";
      replay.arm_time_scale = sim.arm_time_scale;
      replay.world = sim.world;
      replay.notes = {std::string("simulator: ") + io::SimVerdictName(summary.report.verdict) +
                      ": " + summary.message};
      for (const io::SimViolation& v : summary.report.violations) {
        replay.violations.push_back({v.time, std::max(v.end_time, v.time), v.where, v.message});
      }
      io::WriteReplayPage(writer.PathFor("replay.html"),
                          SampleReplay(cell.true_arms(), cell, scene, program, replay));
    }
  }
  io::Manifest& m = writer.manifest();
  m.producer.options = sim.ToJson();
  m.metrics = {{"verdict", io::SimVerdictName(summary.report.verdict)},
               {"violations", summary.report.violations.size()},
               {"makespan_s", summary.report.makespan},
               {"parts_inserted", summary.report.parts_inserted},
               {"assemblies_completed", summary.report.assemblies_completed},
               {"samples", summary.report.samples},
               {"wall_time_s", summary.wall_time}};
  if (summary.report.min_arm_clearance.measured) {
    m.metrics["min_arm_clearance_m"] = summary.report.min_arm_clearance.distance;
  }
  if (match) {
    m.metrics["unseen_objects"] = match->unseen.size();
    m.metrics["phantom_objects"] = match->phantoms.size();
    double worst = 0.0;
    for (double d : match->distances) worst = std::max(worst, d);
    m.metrics["match_max_distance_m"] = worst;
  }
  writer.Commit();
  return summary;
}

}  // namespace bodyspace::hw
