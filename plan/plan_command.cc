#include <iostream>

#include "io/stage.h"
#include "plan/plan_stage.h"

// Exit status: 0 a verified program was written (some parts may be reported undoable);
// 3 no program passed the cell simulator (nothing written; the parts and reasons on stderr);
// 1 unreadable input or a failed write; 2 bad flags.
int main(int argc, char** argv) {
  using namespace bodyspace;
  plan::PlanStageOptions o;
  bool no_figures = false, no_replay = false, no_robot_programs = false, verbose = false,
       serial = false;
  std::string strategy = "neural";
  std::string reward = "default";
  std::string assignment = "lookahead";
  std::string hand_over = "least-activity";
  std::string engineered_kinematics = "nominal";
  std::vector<std::string> calibrations;
  return io::StageMain(
      argc, argv, "plan",
      "plan every arm's pick-and-insert sub-tasks on the learnt models, verify, write programs",
      [&](CLI::App& app) -> std::function<int()> {
        app.add_option("--cell", o.cell_path, "cell file (default: the built-in reference cell)");
        app.add_option("--strategy", strategy,
                       "neural (the learnt models) or engineered (KDL on the robot descriptions, "
                       "static zones; no models)")
            ->check(CLI::IsMember({"neural", "engineered"}))
            ->capture_default_str();
        app.add_option("--models", o.models_dir,
                       "MODELS_DIR with <arm>/body and <arm>/space (required for neural)");
        app.add_option("--reward", reward,
                       "reward field: default (the paper's y-distance formula) or learnt "
                       "(MODELS_DIR/<arm>/reward from `bodyspace learn-reward`)")
            ->check(CLI::IsMember({"default", "learnt"}))
            ->capture_default_str();
        app.add_option("--assignment", assignment,
                       "neural: which arm takes which part: lookahead (a schedule of the whole "
                       "layout on the planner's own cycle times, kept when better) or field (the "
                       "paper's choice by reward field as each arm becomes free)")
            ->check(CLI::IsMember({"lookahead", "field"}))
            ->capture_default_str();
        app.add_option("--hand-over", hand_over,
                       "neural: where a relocated part is put down: aim-line (the shared neuron "
                       "nearest the way from the part to its hole) or least-activity (the "
                       "paper's least activated neuron of the shared region)")
            ->check(CLI::IsMember({"aim-line", "least-activity"}))
            ->capture_default_str();
        app.add_option("--scene", o.scene_path, "scene file (bodyspace.scene/1), e.g. detected")
            ->required();
        app.add_option("--out", o.out_dir, "plan directory to create")->required();
        app.add_flag("--overwrite", o.overwrite, "replace an existing plan directory");
        app.add_option("--threshold", o.planning.planner.motion.threshold,
                       "anticipated-collision distance between the arms' distal points (m)")
            ->capture_default_str();
        app.add_option("--speed", o.planning.planner.timing.speed_override,
                       "fraction of the rated joint speeds to plan with, (0, 1]")
            ->capture_default_str();
        app.add_option("--detection-margin", o.detection_margin,
                       "m added to the simulator's object margins when verifying on a detected "
                       "scene, for objects without their own pose bound (older scene files)")
            ->capture_default_str();
        app.add_option("--engineered-kinematics", engineered_kinematics,
                       "engineered: KDL on the description (nominal), on `bodyspace calibrate`'s "
                       "URDFs (calibrated, with --calibration), or on the simulated arm as built "
                       "(exact: a reference only a simulation has)")
            ->check(CLI::IsMember({"nominal", "calibrated", "exact"}))
            ->capture_default_str();
        app.add_option("--calibration", calibrations,
                       "ARM=DIR: the calibration artifact (or calibrated URDF) of an arm, for "
                       "--engineered-kinematics calibrated; once per arm");
        app.add_flag("--serial", serial, "one arm at a time from the start");
        app.add_flag("--no-figures", no_figures, "do not write the PNG figures nor replay.html");
        app.add_flag("--no-replay", no_replay,
                     "do not write figures/replay.html (the verified program in 3D)");
        app.add_flag("--no-robot-programs", no_robot_programs, "do not write VAL3 and ROS files");
        app.add_flag("-v,--verbose", verbose, "print the full report");
        return [&]() {
          o.figures = !no_figures;
          o.replay = !no_replay;
          o.robot_programs = !no_robot_programs;
          o.planning.planner.serialise_all = serial;
          o.planning.planner.hand_over = plan::HandOverFromString(hand_over);
          o.planning.planner.assignment =
              assignment == "field" ? plan::AssemblyPlannerOptions::Assignment::kRewardField
                                    : plan::AssemblyPlannerOptions::Assignment::kLookAhead;
          o.strategy = plan::PlanStrategyFromString(strategy);
          o.reward = plan::RewardSourceFromString(reward);
          o.engineered.planner.cell.timing.speed_override =
              o.planning.planner.timing.speed_override;
          o.engineered.planner.cell.mutex_whole_cycle = serial;
          o.engineered.planner.cell.kinematics =
              plan::EngineeredKinematicsFromString(engineered_kinematics);
          o.engineered.planner.cell.calibrated_urdfs =
              plan::CalibratedUrdfsFromArguments(calibrations);
          const plan::VerifiedPlan v = plan::RunPlanStage(o);
          std::cout << (verbose ? v.plan.FullReport() : v.BriefReport() + "\n");
          for (const auto& u : v.plan.unplaced) {
            std::cout << "  not done: " << u.part << ": " << u.reason << "\n";
          }
          for (const auto& h : v.refused_holes) {
            std::cout << "  not filled: " << h.part << ": " << h.reason << "\n";
          }
          if (!v.verified) {
            std::cerr << "bodyspace plan: no program passed the cell simulator: "
                      << v.verification.message << "\n";
            for (const auto& u : v.plan.unplaced)
              std::cerr << "  " << u.part << ": " << u.reason << "\n";
            for (const auto& t : v.plan.sub_tasks) {
              std::cerr << "  planned but rejected: " << t.arm_name << " " << t.part << "\n";
            }
            return 3;
          }
          std::cout << "wrote " << o.out_dir << "\n";
          return 0;
        };
      });
}
