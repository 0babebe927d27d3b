#include "datasets/babble_stage.h"

#include <iostream>
#include <nlohmann/json.hpp>

#include "datasets/tracker_join.h"
#include "hw/simulated_arm_driver.h"
#include "io/atomic_file.h"
#include "io/error.h"
#include "io/manifest.h"
#include "io/plot.h"
#include "io/point_cloud.h"
#include "io/tracker_log.h"

namespace bodyspace::datasets {

const char* ToString(BabbleDriver driver) {
  switch (driver) {
    case BabbleDriver::kSimulation:
      return "simulation";
    case BabbleDriver::kSimpleMessage:
      return "simple-message";
  }
  return "unknown";
}

bool BabbleStageOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& what) {
    if (error != nullptr) *error = what;
    return false;
  };
  if (driver != BabbleDriver::kSimulation || dry_run) {
    if (!import_csv.empty()) return fail("import: a recorded log is imported without a driver");
    if (!babble.IsValid(error) || !real.IsValid(error)) return false;
    if (!dry_run && out_dir.empty()) return fail("out: an output directory is required");
    if (driver == BabbleDriver::kSimpleMessage && !dry_run && !simple_message.IsValid(error)) {
      return false;
    }
    if (!tracker_csv.empty() && dry_run) return fail("tracker: a dry run records nothing to join");
    if (!(tracker_max_gap > 0.0 && tracker_max_gap <= 10.0)) {
      return fail("tracker_max_gap: must be in (0, 10] s");
    }
    return true;
  }
  if (!tracker_csv.empty()) {
    return fail("tracker: only a real arm (--driver simple-message) has a tracker to join");
  }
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
  j["volume"] = {
      {"min_z_m", b.volume.min_z}, {"max_z_m", b.volume.max_z}, {"cone_rad", b.volume.cone}};
  if (b.volume.min_xy) {
    j["volume"]["min_xy_m"] = {b.volume.min_xy->x(), b.volume.min_xy->y()};
    j["volume"]["max_xy_m"] = {b.volume.max_xy->x(), b.volume.max_xy->y()};
  }
  j["tracker"] = {{"noise_m", b.tracker.noise},
                  {"frame_shift_m", b.tracker.frame_shift},
                  {"frame_turn_rad", b.tracker.frame_turn},
                  {"lost_share", b.tracker.lost_share},
                  {"encoder_resolution_rad", b.tracker.encoder_resolution}};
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

nlohmann::json DriverOptionsToJson(const BabbleStageOptions& o) {
  nlohmann::json j = {{"driver", ToString(o.driver)},
                      {"max_speed_override", o.real.max_speed_override},
                      {"keep_out_margin_m", o.real.keep_out_margin},
                      {"other_arm_margin_m", o.real.other_arm_margin},
                      {"goal_tolerance_rad", o.real.goal_tolerance},
                      {"settle_time_s", o.real.settle_time}};
  if (o.driver == BabbleDriver::kSimpleMessage) {
    j["host"] = o.simple_message.host;
    j["motion_port"] = o.simple_message.motion_port;
    j["state_port"] = o.simple_message.state_port;
    j["connect_timeout_s"] = o.simple_message.connect_timeout;
    j["reply_timeout_s"] = o.simple_message.reply_timeout;
    j["state_timeout_s"] = o.simple_message.state_timeout;
    j["feedback_time"] = o.simple_message.feedback_time;
  }
  if (!o.tracker_csv.empty()) {
    j["tracker"] = o.tracker_csv;
    j["tracker_max_gap_s"] = o.tracker_max_gap;
  }
  return j;
}

// A dry run: the goals and points a real run would send, planned on the simulated arm standing
// at home. Connects to nothing and writes nothing.
BabbleSummary DryRun(const hw::Cell& cell, const BabbleStageOptions& options) {
  std::ostream& out = options.dry_run_out != nullptr ? *options.dry_run_out : std::cout;
  const hw::Arm& arm = cell.arm(options.babble.arm);
  out << "dry run: nothing is sent";
  if (options.driver == BabbleDriver::kSimpleMessage) {
    out << " to " << options.simple_message.host << ":" << options.simple_message.motion_port;
  }
  out << "; points planned from the home of " << arm.name()
      << " (a real run starts from where the arm stands)\n";
  hw::SimulatedArmDriver simulated(cell.true_arm(options.babble.arm));
  DriverBabbleOptions real = options.real;
  real.dry_run = true;
  real.dry_run_out = &out;
  io::BabbleLog log;
  BabbleSummary summary = RunDriverBabble(cell, options.babble, real, &simulated, &log);
  out << summary.BriefReport() << "\n";
  return summary;
}

}  // namespace

BabbleSummary RunBabbleStage(const BabbleStageOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw Error("invalid options: " + error);
  const std::string cell_path =
      options.cell_path.empty() ? io::ReferenceCellPath() : options.cell_path;
  const hw::Cell cell = hw::Cell::Load(cell_path);
  const hw::Arm& arm = cell.arm(options.babble.arm);
  if (options.dry_run) return DryRun(cell, options);
  const bool real_arm = options.driver != BabbleDriver::kSimulation;

  // Claim the destination before the work, so an existing artifact fails fast.
  io::ArtifactWriter writer(options.out_dir, "babble", options.overwrite);
  io::BabbleLog log;
  BabbleSummary summary;
  std::string tracker_error;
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
  } else if (real_arm) {
    hw::SimpleMessageDriver driver(options.simple_message);
    DriverBabbleRecord record;
    summary = RunDriverBabble(cell, options.babble, options.real, &driver, &log, &record);
    if (log.size() == 0) {
      throw Error(summary.BriefReport() + "; nothing recorded, no artifact written");
    }
    if (!options.tracker_csv.empty()) {
      // A bad tracker file must not cost the run: keep the kinematic TCP and say so.
      try {
        const io::TrackerLog tracker = io::ReadTrackerLog(options.tracker_csv);
        io::BabbleLog joined_log = log;
        std::vector<double> joined_time = record.host_time;
        const TrackerJoinSummary joined = JoinTracker(tracker, options.tracker_csv, &joined_time,
                                                      options.tracker_max_gap, &joined_log);
        log = std::move(joined_log);
        record.host_time = std::move(joined_time);
        summary.samples = log.size();
        summary.tcp_min = log.tcp.colwise().minCoeff().transpose();
        summary.tcp_max = log.tcp.colwise().maxCoeff().transpose();
        writer.AddInput("tracker", options.tracker_csv);
        writer.manifest().metrics["tracker_dropped"] = joined.dropped;
      } catch (const Error& e) {
        tracker_error = e.what();
        writer.manifest().metrics["tracker_error"] = tracker_error;
      }
    }
    // Row by row with babble.csv, so a tracker can be joined later too.
    io::WriteHostTimes(writer.PathFor("host_time.csv").string(), record.host_time);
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
  if (real_arm) m.producer.options["real_arm"] = DriverOptionsToJson(options);
  const nlohmann::json extra = m.metrics;  // set above (tracker join)
  m.metrics = {{"arm", arm.name()},
               {"samples", summary.samples},
               {"samples_seen", summary.samples_seen},
               {"moves", summary.moves},
               {"duration_s", summary.simulated_time},
               {"wall_time_s", summary.wall_time},
               {"tcp_min_m", {summary.tcp_min.x(), summary.tcp_min.y(), summary.tcp_min.z()}},
               {"tcp_max_m", {summary.tcp_max.x(), summary.tcp_max.y(), summary.tcp_max.z()}},
               {"source", options.import_csv.empty() ? "simulation" : "import"}};
  if (real_arm) {
    // A run that ended early is still a valid log of what the arm did; say so.
    m.metrics["source"] = "real arm";
    m.metrics["driver"] = summary.driver;
    m.metrics["complete"] = summary.IsSuccess();
    m.metrics["stopped"] = summary.IsSuccess() ? "" : summary.BriefReport();
    m.metrics["points_sent"] = summary.points_sent;
    m.metrics["speed_override"] = summary.speed_override;
    m.metrics["tcp_source"] =
        options.tracker_csv.empty() || !tracker_error.empty() ? "kinematics" : "tracker";
    if (extra.is_object()) m.metrics.update(extra);
  }
  writer.Commit();
  if (!tracker_error.empty()) {
    throw Error(tracker_error + " (the run's log is kept in " + options.out_dir +
                " with the kinematic TCP and host_time.csv for a later join)");
  }
  return summary;
}

}  // namespace bodyspace::datasets
