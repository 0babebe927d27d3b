#include "learn/space_stage.h"

#include <filesystem>

#include "io/cell.h"
#include "io/error.h"
#include "io/point_cloud.h"
#include "io/space_map_format.h"
#include "learn/reward_field.h"
#include "learn/space_figures.h"
#include "learn/space_shared.h"

namespace bodyspace::learn {
namespace {

namespace fs = std::filesystem;

constexpr const char* kCloudFileName = "tcp.pcd";
constexpr const char* kMapFigure = "map.png";
constexpr const char* kGrowthFigure = "growth.png";
constexpr const char* kSharedFigure = "shared_workspace.png";
constexpr const char* kRewardFigure = "reward.png";

nlohmann::json OptionsToJson(const TrainSpaceStageOptions& o) {
  const SpaceTrainingOptions& t = o.train;
  const PaperGngOptions& p = t.gng.paper;
  const FritzkeGngOptions& f = t.gng.fritzke;
  return {{"cloud", o.cloud_path},
          {"arm", o.arm},
          {"cell", o.cell_path},
          {"overlay", o.overlay_map},
          {"strategy", ToString(t.gng.strategy)},
          {"seed", t.gng.seed},
          {"max_height_m", t.max_height},
          {"holdout_fraction", t.holdout_fraction},
          {"holdout_block", t.holdout_block},
          {"interpolation_step_m", t.interpolation_step},
          {"max_segment_m", t.max_segment},
          {"min_signals", t.min_signals},
          {"stationary_growth", t.stationary_growth},
          {"max_epochs", t.max_epochs},
          {"order", ToString(t.order)},
          {"paper",
           {{"tau_e", p.tau_e},
            {"vigilance", p.vigilance},
            {"sigma_e_m", p.sigma_e},
            {"e_w", p.e_w},
            {"e_n", p.e_n},
            {"age_max", p.age_max},
            {"edge_rule", ToString(p.edge_rule)},
            {"max_link_distance_m", p.max_link_distance},
            {"error_after_growth", p.error_after_growth}}},
          {"fritzke",
           {{"lambda", f.lambda},
            {"e_b", f.e_b},
            {"e_n", f.e_n},
            {"alpha", f.alpha},
            {"age_max", f.age_max},
            {"decay", f.decay},
            {"max_neurons", f.max_neurons}}}};
}

// The babble artifact a cloud belongs to (its directory), if it is one.
std::string BabbleArm(const fs::path& cloud) {
  const fs::path dir = cloud.parent_path();
  if (dir.empty() || !fs::exists(dir / io::kManifestFileName)) return "";
  const io::Manifest m = io::ReadAndVerifyArtifact(dir, "");
  if (m.kind != "babble") return "";
  if (m.metrics.contains("arm") && m.metrics["arm"].is_string()) {
    return m.metrics["arm"].get<std::string>();
  }
  return "";
}

}  // namespace

bool TrainSpaceStageOptions::IsValid(std::string* error) const {
  if (cloud_path.empty()) {
    if (error != nullptr) *error = "cloud: name the babbling point cloud (PCD) or babble artifact";
    return false;
  }
  if (out_dir.empty()) {
    if (error != nullptr) *error = "out: name the space-map artifact directory";
    return false;
  }
  return train.IsValid(error);
}

LoadedSpaceMap LoadSpaceMapArtifact(const std::string& dir) {
  LoadedSpaceMap loaded;
  loaded.map = SpaceMap::FromFiles(io::ReadSpaceMapArtifact(dir, &loaded.manifest));
  const nlohmann::json& m = loaded.manifest.metrics;
  if (m.contains("arm") && m["arm"].is_string()) loaded.arm = m["arm"].get<std::string>();
  if (m.contains("robot_y") && m["robot_y"].is_number()) {
    loaded.robot_y = m["robot_y"].get<double>();
  }
  return loaded;
}

SpaceTrainingSummary RunTrainSpaceStage(const TrainSpaceStageOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw Error("invalid options: " + error);
  fs::path cloud = options.cloud_path;
  if (fs::is_directory(cloud)) cloud /= kCloudFileName;
  const Points3 points = io::ReadPcd(cloud.string());

  // Which arm, and where it stands (for the reward field and figures).
  std::string arm = options.arm.empty() ? BabbleArm(cloud) : options.arm;
  std::optional<double> robot_y;
  if (!arm.empty()) {
    const std::string cell_path =
        options.cell_path.empty() ? io::ReferenceCellPath() : options.cell_path;
    const io::CellDescription cell = io::ReadCellDescription(cell_path);
    bool known = false;
    for (const io::ArmDescription& a : cell.arms) known = known || a.name == arm;
    if (known) {
      robot_y = cell.Arm(arm).base_position.y();
    } else if (!options.arm.empty()) {
      throw Error(cell_path + ": no arm \"" + arm + "\" in the cell");
    }
  }
  std::optional<LoadedSpaceMap> other;
  if (!options.overlay_map.empty()) other = LoadSpaceMapArtifact(options.overlay_map);

  // Fail before learning if the destination is taken.
  io::ArtifactWriter writer(options.out_dir, io::kSpaceMapKind, options.overwrite);
  SpaceMap map;
  std::vector<GrowthSnapshot> growth;
  SpaceTrainingSummary summary = RunSpaceTraining(options.train, points, &map, &growth);
  if (!summary.IsUsable()) {
    throw Error(cloud.string() + ": no space map: " + summary.message);
  }
  io::WriteSpaceMapFiles(writer.PathFor(io::kSpaceMapNodesFile).parent_path(), map.ToFiles());

  const std::string name = arm.empty() ? std::string("space map") : arm;
  io::Manifest& m = writer.manifest();
  m.producer.options = OptionsToJson(options);
  m.metrics = summary.MetricsJson();
  m.metrics["arm"] = arm;
  if (robot_y) m.metrics["robot_y"] = *robot_y;
  if (options.figures) {
    SaveSpaceMapPng(map, name + ": " + std::to_string(map.num_neurons()) + " neurons",
                    writer.PathFor(kMapFigure).string());
    SaveGrowthPng(growth, map, name, writer.PathFor(kGrowthFigure).string());
  }
  if (other) {
    const std::string other_name = other->arm.empty() ? std::string("other map") : other->arm;
    const SharedWorkspace own_shared = FindSharedWorkspace(map, other->map);
    const SharedWorkspace other_shared = FindSharedWorkspace(other->map, map);
    m.metrics["shared_neurons"] = own_shared.size();
    m.metrics["shared_with"] = other_name;
    if (options.figures) {
      SaveSharedWorkspacePng(map, name, other->map, other_name, own_shared, other_shared,
                             writer.PathFor(kSharedFigure).string());
      if (robot_y && other->robot_y) {
        std::vector<RewardCurve> curves = {
            {name, &map, RewardField::Default(map, *robot_y), *robot_y},
            {other_name, &other->map, RewardField::Default(other->map, *other->robot_y),
             *other->robot_y}};
        SaveRewardPng(curves, writer.PathFor(kRewardFigure).string());
      }
    }
    writer.AddInput("overlay", options.overlay_map);
  }
  writer.AddInput("cloud", cloud);
  writer.Commit();
  return summary;
}

}  // namespace bodyspace::learn
