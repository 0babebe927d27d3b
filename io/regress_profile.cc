// The pinned pipelines `bodyspace regress` runs (quick for CI, full for `make regress`).
#include <string>
#include <vector>

#include "io/cell.h"
#include "io/error.h"
#include "io/regress.h"

namespace bodyspace::io {
namespace {

std::vector<std::string> ArmNames() {
  const CellDescription cell = ReadCellDescription(ReferenceCellPath());
  std::vector<std::string> names;
  for (const auto& a : cell.arms) names.push_back(a.name);
  return names;
}

}  // namespace

RegressProfile PinnedProfile(const std::string& name) {
  Require(name == "quick" || name == "full", "regress", "profile must be quick or full");
  const bool quick = name == "quick";
  RegressProfile p;
  p.name = name;
  const std::string seed = "101";
  const std::vector<std::string> arms = ArmNames();
  // Space maps from as many babbling points as the paper's (10,000; fewer in quick), body
  // models from a smaller log of their own: a Levenberg-Marquardt epoch costs samples x
  // weights^2, and the regression is about change, not about the best model.
  const std::string space_samples = quick ? "4000" : "10000";
  const std::string body_samples = quick ? "1000" : "2000";
  const std::string body_epochs = quick ? "25" : "40";
  for (const auto& arm : arms) {
    p.steps.push_back({"babble/" + arm,
                       "babble",
                       {"--arm", arm, "--samples", space_samples, "--seed", seed, "--out",
                        "{out}/" + arm + "/babble"},
                       arm + "/babble",
                       ""});
    p.steps.push_back({"babble-body/" + arm,
                       "babble",
                       {"--arm", arm, "--samples", body_samples, "--seed", "102", "--out",
                        "{out}/" + arm + "/babble-body"},
                       arm + "/babble-body",
                       ""});
  }
  for (const auto& arm : arms) {
    // Two threads (whatever the machine has) and no time budget: training is deterministic
    // for a seed and thread count, and a budget would make the result depend on the
    // machine's speed. 25 epochs on 1,000 samples give a sub-millimetre model, which the
    // planner's insertions need (a 1.5 mm model pushes parts into the stands).
    p.steps.push_back({"train-body/" + arm,
                       "train-body",
                       {"--log", "{out}/" + arm + "/babble-body", "--out",
                        "{out}/models/" + arm + "/body", "--epochs", body_epochs, "--restarts", "1",
                        "--threads", "2", "--time-budget", "0", "--seed", seed},
                       "models/" + arm + "/body",
                       ""});
    // What the cell knows of the arm as built: a calibration from the babbling log and a small
    // network on its residual, the planner's belief about where the tool is.
    p.steps.push_back(
        {"calibrate/" + arm,
         "calibrate",
         {"--log", "{out}/" + arm + "/babble", "--out", "{out}/models/" + arm + "/calibration"},
         "models/" + arm + "/calibration",
         ""});
    p.steps.push_back({"train-correction/" + arm,
                       "train-body",
                       {"--log", "{out}/models/" + arm + "/calibration/residual.csv", "--out",
                        "{out}/models/" + arm + "/correction", "--hidden", "16", "16", "--epochs",
                        quick ? "40" : "80", "--restarts", "1", "--threads", "2", "--time-budget",
                        "0", "--seed", seed},
                       "models/" + arm + "/correction",
                       ""});
    p.steps.push_back({"train-space/" + arm,
                       "train-space",
                       {"--cloud", "{out}/" + arm + "/babble/tcp.pcd", "--out",
                        "{out}/models/" + arm + "/space", "--seed", seed, "--no-figures"},
                       "models/" + arm + "/space",
                       ""});
  }
  const std::vector<std::string> kinds = {"structured", "scattered", "redundant", "cooperation",
                                          "two-types"};
  for (const auto& kind : kinds) {
    p.steps.push_back({"scene/" + kind,
                       "scene",
                       {"--kind", kind, "--seed", seed, "--out", "{out}/scenes/" + kind + ".json"},
                       "scenes/" + kind + ".json",
                       ""});
  }
  p.steps.push_back({"render/scattered",
                     "render",
                     // Five frames, as a Kinect gives in a sixth of a second: one frame's pose
                     // bounds leave an end hole little of its 1 mm play.
                     {"--scene", "{out}/scenes/scattered.json", "--out", "{out}/frames/scattered",
                      "--seed", seed, "--frames", "5"},
                     "frames/scattered",
                     ""});
  p.steps.push_back(
      {"perceive/scattered",
       "perceive",
       {"--frame", "{out}/frames/scattered", "--out", "{out}/scenes/scattered.detected.json"},
       "scenes/scattered.detected.json",
       "scenes/scattered.json"});
  std::vector<std::pair<std::string, std::string>> plans = {
      {"scattered-detected", "scenes/scattered.detected.json"}};
  // Quick: the parallel assembly as perceived and the cooperative one; full: every kind.
  for (const auto& kind : kinds) {
    if (!quick || kind == "cooperation") plans.emplace_back(kind, "scenes/" + kind + ".json");
  }
  for (const auto& [label, scene] : plans) {
    p.steps.push_back(
        {"plan/" + label,
         "plan",
         {"--models", "{out}/models", "--scene", "{out}/" + scene, "--out", "{out}/plans/" + label},
         "plans/" + label,
         ""});
    // The simulator judges against the ground truth, whatever the planner saw.
    // A program planned on a detected scene names that scene's digest and its object ids:
    // the true objects are run under the ids of the detections they were seen as.
    const bool detected = label == "scattered-detected";
    const std::string truth = detected ? "scenes/scattered.json" : "scenes/" + label + ".json";
    std::vector<std::string> sim_args = {"--scene",   "{out}/" + truth,
                                         "--program", "{out}/plans/" + label + "/program.json",
                                         "--out",     "{out}/sim/" + label};
    if (detected) {
      sim_args.push_back("--planned-on");
      sim_args.push_back("{out}/scenes/scattered.detected.json");
    }
    p.steps.push_back({"sim/" + label, "sim", sim_args, "sim/" + label, "", {0, 3}});
  }
  return p;
}

}  // namespace bodyspace::io
