#include "datasets/babble_stage.h"

#include <nlohmann/json.hpp>

#include "io/error.h"
#include "io/manifest.h"
#include "io/plot.h"
#include "io/point_cloud.h"

namespace bodyspace::datasets {

bool BabbleStageOptions::IsValid(std::string* error) const {
  if (out_dir.empty()) {
    if (error != nullptr) *error = "out: an output directory is required";
    return false;
  }
  if (!import_csv.empty()) {
    if (babble.arm.empty()) {
      if (error != nullptr) *error = "arm: name the arm the imported log belongs to";
      return false;
    }
    return true;
  }
  return babble.IsValid(error);
}

namespace {

nlohmann::json OptionsToJson(const BabbleStageOptions& o, const std::string& cell_path) {
  const BabbleOptions& b = o.babble;
  nlohmann::json j = {{"cell", cell_path}, {"arm", b.arm}};
  if (!o.import_csv.empty()) {
    j["import"] = o.import_csv;
    return j;
  }
  j["samples"] = b.samples;
  j["seed"] = b.seed;
  j["sample_rate_hz"] = b.sample_rate;
  j["speed_override"] = b.speed_override;
  j["acceleration_override"] = b.acceleration_override;
  j["volume"] = {{"min_z_m", b.volume.min_z}, {"max_z_m", b.volume.max_z}, {"cone_rad", b.volume.cone}};
  if (b.volume.min_xy) {
    j["volume"]["min_xy_m"] = {b.volume.min_xy->x(), b.volume.min_xy->y()};
    j["volume"]["max_xy_m"] = {b.volume.max_xy->x(), b.volume.max_xy->y()};
  }
  j["tracking_noise_m"] = b.tracking_noise;
  j["table_clearance_m"] = b.table_clearance;
  j["goal_in_volume_share"] = b.goal_in_volume_share;
  return j;
}

// Paper Fig. 3a: the babbled TCP points seen from above, coloured by height, on the tray.
void SaveBabbleFigure(const std::string& path, const hw::Cell& cell, const io::BabbleLog& log,
                      const std::string& arm) {
  io::FigureOptions fo;
  fo.width = 760;
  fo.height = 820;
  fo.title = arm + ": " + std::to_string(log.size()) + " babbled TCP points (colour: height 0 .. " +
             "max z)";
  fo.x_label = "y (m)";
  fo.y_label = "x (m)";
  io::Figure fig(fo);
  const auto& tray = cell.tray();
  fig.AddRect(tray.min_xy.y(), tray.min_xy.x(), tray.max_xy.y(), tray.max_xy.x(), {225, 225, 225},
              "tray");
  std::vector<double> x, y;
  std::vector<io::Color> colours;
  const double z_max = std::max(1e-6, log.tcp.col(2).maxCoeff());
  for (int i = 0; i < log.size(); ++i) {
    x.push_back(log.tcp(i, 1));
    y.push_back(log.tcp(i, 0));
    colours.push_back(io::ScaleColor(log.tcp(i, 2) / z_max));
  }
  fig.AddScatter(x, y, colours, "TCP", 1);
  fig.SetXRange(tray.min_xy.y() - 0.05, tray.max_xy.y() + 0.05);
  fig.SetYRange(tray.min_xy.x() - 0.05, tray.max_xy.x() + 0.05);
  fig.SavePng(path);
}

}  // namespace

BabbleSummary RunBabbleStage(const BabbleStageOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw Error("invalid options: " + error);
  const std::string cell_path = options.cell_path.empty() ? io::ReferenceCellPath() : options.cell_path;
  const hw::Cell cell = hw::Cell::Load(cell_path);
  const hw::Arm& arm = cell.arm(options.babble.arm);

  // Claim the destination before the work, so an existing artifact fails fast.
  io::ArtifactWriter writer(options.out_dir, "babble", options.overwrite);
  io::BabbleLog log;
  BabbleSummary summary;
  if (!options.import_csv.empty()) {
    // A recorded log must respect the arm's joint limits; it need not stay in the working
    // ranges (a real cell may babble wider), which the learnt models record as their domain.
    const io::JointBounds bounds{arm.model.lower(), arm.model.upper()};
    log = io::ReadBabbleLog(options.import_csv, bounds);
    summary.status = BabbleStatus::kSuccess;
    summary.arm = arm.name();
    summary.samples = summary.samples_seen = log.size();
    summary.simulated_time = log.t[log.size() - 1] - log.t[0];
    summary.tcp_min = log.tcp.colwise().minCoeff().transpose();
    summary.tcp_max = log.tcp.colwise().maxCoeff().transpose();
    writer.AddInput("log", options.import_csv);
  } else {
    summary = RunBabble(cell, options.babble, &log);
    if (!summary.IsSuccess()) throw Error(summary.BriefReport());
  }
  writer.AddInput("cell", cell_path);
  writer.AddInput("urdf", arm.description.urdf);

  io::WriteBabbleLog(writer.PathFor("babble.csv").string(), log);
  io::WritePcd(writer.PathFor("tcp.pcd").string(), log.tcp);
  SaveBabbleFigure(writer.PathFor("babble_points.png").string(), cell, log, arm.name());

  io::Manifest& m = writer.manifest();
  m.producer.options = OptionsToJson(options, cell_path);
  m.metrics = {{"arm", arm.name()},
               {"samples", summary.samples},
               {"samples_seen", summary.samples_seen},
               {"moves", summary.moves},
               {"duration_s", summary.simulated_time},
               {"wall_time_s", summary.wall_time},
               {"tcp_min_m", {summary.tcp_min.x(), summary.tcp_min.y(), summary.tcp_min.z()}},
               {"tcp_max_m", {summary.tcp_max.x(), summary.tcp_max.y(), summary.tcp_max.z()}},
               {"source", options.import_csv.empty() ? "simulation" : "import"}};
  writer.Commit();
  return summary;
}

}  // namespace bodyspace::datasets
