#include "plan/plan_stage.h"

#include "hw/cell_urdf.h"
#include "hw/replay.h"
#include "hw/sim_figures.h"
#include "hw/val3_export.h"
#include "io/atomic_file.h"
#include "io/error.h"
#include "io/manifest.h"
#include "io/program.h"
#include "io/ros_trajectory_writer.h"
#include "io/scene.h"
#include "io/val3_writer.h"
#include "plan/plan_figures.h"
#include "plan/uncertainty_screen.h"

namespace bodyspace::plan {

bool PlanStageOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& what) {
    if (error != nullptr) *error = what;
    return false;
  };
  if (strategy == PlanStrategy::kNeural && models_dir.empty()) {
    return fail("models_dir: a models directory is required");
  }
  // The engineered baseline plans on zones, not on reward fields: a learnt one would be ignored.
  if (strategy == PlanStrategy::kEngineered && reward == RewardSource::kLearnt) {
    return fail("reward: a learnt reward field needs the neural strategy");
  }
  if (scene_path.empty()) return fail("scene_path: a scene file is required");
  if (out_dir.empty()) return fail("out_dir: an output directory is required");
  if (!(detection_margin >= 0.0 && detection_margin <= 0.05)) {
    return fail("detection_margin: must be in [0, 0.05] m");
  }
  if (strategy == PlanStrategy::kEngineered) return engineered.IsValid(error);
  return planning.IsValid(error);
}

nlohmann::json PlanReportJson(const VerifiedPlan& v) {
  const PlanResult& p = v.plan;
  nlohmann::json j;
  j["format"] = "bodyspace.plan-report/1";
  j["status"] = ToString(p.status);
  j["verified"] = v.verified;
  j["message"] = p.message;
  j["insertions"] = p.insertions;
  j["relocations"] = p.relocations;
  j["waits"] = p.waits;
  j["wait_time_s"] = p.wait_time;
  j["expected_makespan_s"] = p.makespan;
  j["planning_time_s"] = p.planning_time;
  j["total_time_s"] = v.total_time;
  j["pmp_reaches"] = p.reaches;
  j["assemblies_completed"] = v.verification.report.assemblies_completed;
  const AssignmentReport& a = p.assignment;
  j["assignment"] = {
      {"looked_ahead", a.looked_ahead},       {"kept_lookahead", a.kept_lookahead},
      {"field_makespan_s", a.field_makespan}, {"lookahead_makespan_s", a.lookahead_makespan},
      {"model_start_s", a.model_start},       {"model_makespan_s", a.model_makespan},
      {"model_parts", a.model_parts},         {"model_holes", a.model_holes},
      {"schedules_evaluated", a.evaluations}, {"model_time_s", a.model_time}};
  nlohmann::json tasks = nlohmann::json::array();
  for (const SubTask& t : p.sub_tasks) {
    nlohmann::json s = {{"arm", t.arm_name},
                        {"part", t.part},
                        {"hole", t.hole ? nlohmann::json(*t.hole) : nlohmann::json(nullptr)},
                        {"relocation", t.relocation},
                        {"t_start", t.t_start},
                        {"t_end", t.t_end},
                        {"decided_at", t.decided_at},
                        {"score", t.score},
                        {"steps", {t.first_step, t.last_step}},
                        {"grasp_tcp", {t.grasp_tcp.x(), t.grasp_tcp.y(), t.grasp_tcp.z()}},
                        {"release_tcp", {t.release_tcp.x(), t.release_tcp.y(), t.release_tcp.z()}}};
    if (t.relocation) s["for_arm"] = t.for_arm;
    if (!t.waited_for.empty()) {
      s["wait"] = {{"for", t.waited_for}, {"seconds", t.waited}, {"reason", t.wait_reason}};
    }
    tasks.push_back(s);
  }
  j["sub_tasks"] = tasks;
  nlohmann::json unplaced = nlohmann::json::array();
  for (const UnplacedPart& u : p.unplaced)
    unplaced.push_back({{"part", u.part}, {"reason", u.reason}});
  j["unreachable_parts"] = unplaced;
  // Not planned because the detected pose is too uncertain (look again with more frames).
  nlohmann::json refused = {{"parts", nlohmann::json::array()}, {"holes", nlohmann::json::array()}};
  for (const UnplacedPart& u : v.refused_parts)
    refused["parts"].push_back({{"part", u.part}, {"reason", u.reason}});
  for (const UnplacedPart& u : v.refused_holes)
    refused["holes"].push_back({{"hole", u.part}, {"reason", u.reason}});
  j["refused_for_uncertainty"] = refused;
  nlohmann::json attempts = nlohmann::json::array();
  for (const VerificationAttempt& a : v.attempts) {
    attempts.push_back(
        {{"serialised", a.serialised}, {"verdict", a.verdict}, {"excluded", a.excluded}});
  }
  j["verification_attempts"] = attempts;
  if (!v.attempts.empty()) {
    // The accepted program's interlocks (hw/interlock.h): no arm-arm clearance rests on timing.
    const hw::InterlockSummary& il = v.attempts.back().interlocks;
    j["interlocks"] = {{"step_pairs", il.step_pairs},
                       {"conflicts", il.conflicts},
                       {"already_ordered", il.ordered},
                       {"added", il.added},
                       {"delaying", il.delayed},
                       {"makespan_before_s", il.makespan_before},
                       {"makespan_after_s", il.makespan_after}};
  }
  j["simulator"] = {{"verdict", io::SimVerdictName(v.verification.report.verdict)},
                    {"message", v.verification.message},
                    {"makespan_s", v.verification.report.makespan},
                    {"parts_inserted", v.verification.report.parts_inserted}};
  if (v.verification.report.min_arm_clearance.measured) {
    j["simulator"]["min_arm_clearance_m"] = v.verification.report.min_arm_clearance.distance;
  }
  return j;
}

VerifiedPlan RunPlanStage(const PlanStageOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw Error("invalid options: " + error);
  const std::string cell_path =
      options.cell_path.empty() ? io::ReferenceCellPath() : options.cell_path;
  const hw::Cell cell = hw::Cell::Load(cell_path);
  const io::Scene scene = io::ReadScene(options.scene_path, cell.catalogue());
  const bool neural = options.strategy == PlanStrategy::kNeural;
  const std::vector<ArmModels> models =
      neural ? LoadArmModels(cell, options.models_dir, {}, options.reward)
             : std::vector<ArmModels>{};
  // Claim the destination before the work, so an existing artifact fails fast.
  io::ArtifactWriter writer(options.out_dir, "plan", options.overwrite);
  VerifiedPlanningOptions planning = options.planning;
  EngineeredVerifiedOptions engineered = options.engineered;
  bool detected = false;
  for (const io::SceneObject& o : scene.objects) detected = detected || o.confidence.has_value();
  // Each detected object's own pose bound, the global margin for those without one.
  for (hw::SimOptions* sim : {&planning.sim, &engineered.sim}) {
    hw::ApplyCellGrippers(cell, sim);
    SetDetectionMargins(cell.catalogue(), scene, options.detection_margin, sim);
  }
  // Planning reads only what a real cell knows: the arms as built are out of reach until the
  // plan is written (the exact engineered reference excepted: it is the simulation's truth).
  std::optional<hw::Cell::TruthGuard> guard;
  if (neural || options.engineered.planner.cell.kinematics != EngineeredKinematics::kExact) {
    guard.emplace(cell, "bodyspace plan");
  }
  std::optional<PlanningSpace> space;
  std::optional<hw::Cell> engineered_belief;
  if (neural) {
    space.emplace(cell, models);
  } else {
    engineered_belief = EngineeredBelief(cell, engineered.planner.cell);
  }
  const hw::Cell& believed = neural              ? space->believed_cell()
                             : engineered_belief ? *engineered_belief
                                                 : cell;
  VerifiedPlan v = neural ? PlanAndVerify(*space, scene, planning)
                          : PlanAndVerifyEngineered(cell, scene, engineered);
  if (!v.verified) return v;  // the writer removes its staging directory

  // The override the programs were timed with, whichever strategy planned them: the VAL3
  // export and `bodyspace deploy` (from the manifest) must run them at that speed.
  const double speed_override = neural ? options.planning.planner.timing.speed_override
                                       : options.engineered.planner.cell.timing.speed_override;
  io::WriteProgram(writer.PathFor("program.json").string(), v.plan.program);
  io::WriteFileAtomic(writer.PathFor("report.json"), PlanReportJson(v).dump(2) + "\n");
  if (options.robot_programs) {
    hw::Val3ExportOptions val3;
    val3.speed_percent = 100.0 * speed_override;
    // VAL3 for the arms a CS8 runs; the ROS trajectories below drive every arm.
    std::vector<std::string> cs8;
    for (const hw::Arm& arm : cell.arms()) {
      if (arm.description.HasVal3Controller()) cs8.push_back(arm.name());
    }
    if (!cs8.empty()) {
      io::WriteVal3Applications(writer.PathFor("val3"), v.plan.program,
                                hw::Val3OptionsFor(cell, v.plan.program, val3), cs8);
    }
    io::WriteRosTrajectories(writer.PathFor("ros"), v.plan.program);
    io::WriteFileAtomic(writer.PathFor("ros/cell.urdf"), hw::CombinedCellUrdf(cell));
  }
  if (options.figures) {
    std::filesystem::create_directories(writer.PathFor("figures"));
    for (int d = 0; d < static_cast<int>(v.plan.decisions.size()); ++d) {
      DecisionTopView(cell, models, scene, v.plan, d)
          .SavePng(writer.PathFor("figures/decision_" + std::to_string(d + 1) + ".png").string());
    }
    // The Gantt chart of the verified execution (same times as planned).
    hw::SimOptions so = planning.sim;
    so.record_traces = true;
    const hw::SimulationSummary traced = hw::Simulate(believed, scene, v.plan.program, so);
    hw::SimGantt(traced).SavePng(writer.PathFor("figures/gantt.png").string());
    hw::SimTopView(believed, scene, traced)
        .SavePng(writer.PathFor("figures/top_view.png").string());
    if (options.replay) {
      // On the arms the program was verified with, as the Gantt chart above.
      hw::ReplayOptions replay;
      replay.title = "bodyspace plan: " + options.scene_path;
      replay.source = "plan";
      replay.world = so.world;
      replay.notes = {std::to_string(v.plan.insertions) + " insertions, " +
                      std::to_string(v.plan.relocations) +
                      " relocations; simulator: " + io::SimVerdictName(traced.report.verdict)};
      io::WriteReplayPage(
          writer.PathFor("figures/replay.html"),
          hw::SampleReplay(believed.true_arms(), believed, scene, v.plan.program, replay));
    }
  }
  writer.AddInput("cell", cell_path);
  writer.AddInput("scene", options.scene_path);
  for (const hw::Arm& arm : cell.arms()) {
    if (!neural) break;
    const std::filesystem::path dir = std::filesystem::path(options.models_dir) / arm.name();
    writer.AddInput(arm.name() + "/body", dir / "body");
    writer.AddInput(arm.name() + "/space", dir / "space");
    if (options.reward == RewardSource::kLearnt)
      writer.AddInput(arm.name() + "/reward", dir / "reward");
    for (const char* belief : {"calibration", "correction"}) {
      if (std::filesystem::exists(dir / belief))
        writer.AddInput(arm.name() + "/" + belief, dir / belief);
    }
  }
  io::Manifest& m = writer.manifest();
  m.producer.options = {{"strategy", ToString(options.strategy)},
                        {"reward", ToString(options.reward)},
                        {"hand_over", ToString(options.planning.planner.hand_over)},
                        {"assignment", options.planning.planner.assignment ==
                                               AssemblyPlannerOptions::Assignment::kLookAhead
                                           ? "lookahead"
                                           : "field"},
                        {"threshold_m", options.planning.planner.motion.threshold},
                        {"detected_scene", detected},
                        {"detection_margin_m", detected ? options.detection_margin : 0.0},
                        {"speed_override", speed_override},
                        {"approach_height_m", options.planning.planner.approach_height}};
  if (options.strategy == PlanStrategy::kEngineered) {
    const EngineeredCellOptions& ec = options.engineered.planner.cell;
    m.producer.options["engineered_kinematics"] = ToString(ec.kinematics);
    for (const auto& [arm, urdf] : ec.calibrated_urdfs) writer.AddInput(arm + "/calibrated", urdf);
  }
  m.metrics = {{"status", ToString(v.plan.status)},       {"insertions", v.plan.insertions},
               {"relocations", v.plan.relocations},       {"waits", v.plan.waits},
               {"makespan_s", v.plan.makespan},           {"unplaced", v.plan.unplaced.size()},
               {"planning_time_s", v.plan.planning_time}, {"refused_parts", v.refused_parts.size()},
               {"refused_holes", v.refused_holes.size()}};
  if (neural) {
    m.metrics["belief_error_mm"] = space->belief_error() * 1e3;
    for (const ArmModels& am : models) m.metrics["belief"][am.arm] = am.belief.source;
  }
  writer.Commit();
  return v;
}

}  // namespace bodyspace::plan
