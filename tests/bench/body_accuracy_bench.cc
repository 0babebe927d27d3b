// bodyspace-bench-body-accuracy: how well each body a planner could use knows the arm AS BUILT.
//
// For seeded uncalibrated true arms of each arm type (hw::DrawDeviation), the arm babbles in
// the simulated cell, measured by the tracker (datasets::RunBabble), and four bodies are
// compared with the true arm on held-out configurations over the planner's workspace (top-down
// TCP poses in the tray, 10-150 mm high, solved with the description's IK: what a planner
// commands):
//   nominal     the URDF, what an integrator has before calibrating;
//   calibrated  hw::CalibrateArm's identified geometric deviations (the classical rival);
//   learnt      the paper's body model, an MLP trained by LM on the log (learn::RunTrainBody);
//   hybrid      the calibrated description plus an MLP trained on its residual.
// Errors: TCP position (RMSE, p95, p99, max) and the approach-axis direction (from TCP and
// flange for the learnt bodies). Sweeps over the sample count and the tracker noise, compliance
// on and off. Writes JSON (--out) and a figure (--figure).
#include <CLI/CLI.hpp>
#include <chrono>
#include <cmath>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include "datasets/babbler.h"
#include "hw/arm_perturbation.h"
#include "hw/kinematic_calibration.h"
#include "io/atomic_file.h"
#include "io/cell.h"
#include "io/plot.h"
#include "learn/body_training.h"
#include "tests/bench/bench_stats.h"

namespace bodyspace {
namespace {

using hw::Joints;

struct Case {
  std::string arm;
  unsigned seed = 1;
  int samples = 10000;
  double tracker_noise = 5e-5;
  bool compliance = true;
};

struct Settings {
  double budget_s = 150;
  double residual_budget_s = 60;
  int eval_samples = 2000;
};

struct BodyErrors {
  std::vector<double> tcp, axis;
};

nlohmann::json Report(const BodyErrors& e) {
  double sum = 0.0;
  for (double d : e.tcp) sum += d * d;
  const double rmse = e.tcp.empty() ? NAN : std::sqrt(sum / static_cast<double>(e.tcp.size()));
  return {{"tcp_rmse_mm", rmse * 1e3},
          {"tcp_p95_mm", bench::Percentile(e.tcp, 0.95) * 1e3},
          {"tcp_p99_mm", bench::Percentile(e.tcp, 0.99) * 1e3},
          {"tcp_max_mm", bench::Percentile(e.tcp, 1.0) * 1e3},
          {"axis_rms_deg",
           [&] {
             double s = 0.0;
             for (double a : e.axis) s += a * a;
             return e.axis.empty() ? NAN
                                   : std::sqrt(s / static_cast<double>(e.axis.size())) * 180 / M_PI;
           }()},
          {"axis_max_deg", bench::Percentile(e.axis, 1.0) * 180 / M_PI}};
}

double Angle(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b));
}

nlohmann::json RunCase(const io::CellDescription& reference, const Case& c, const Settings& s) {
  const auto start = std::chrono::steady_clock::now();
  io::CellDescription description = reference;
  for (io::ArmDescription& a : description.arms) a.deviation.reset();
  const hw::Cell described = hw::Cell::FromDescription(description);
  const hw::Arm& nominal = described.arm(c.arm);
  hw::PerturbOptions po;
  po.seed = c.seed;
  po.compliance = c.compliance;
  const io::ArmDeviation truth_deviation = hw::DrawDeviation(nominal, po);
  for (io::ArmDescription& a : description.arms) {
    if (a.name == c.arm) a.deviation = truth_deviation;
  }
  const hw::Cell cell = hw::Cell::FromDescription(description);
  const hw::Arm& truth = cell.true_arm(c.arm);

  datasets::BabbleOptions bo;
  bo.arm = c.arm;
  bo.samples = c.samples;
  bo.seed = c.seed;
  bo.tracker.noise = c.tracker_noise;
  bo.show_progress = false;
  io::BabbleLog log;
  const datasets::BabbleSummary babble = datasets::RunBabble(cell, bo, &log);
  if (!babble.IsSuccess()) throw std::runtime_error("babble: " + babble.message);

  learn::TrainBodyOptions to;
  to.time_budget_s = s.budget_s;
  to.show_progress = false;
  to.seed = c.seed;
  learn::BodyModel learnt;
  const learn::TrainBodySummary trained = learn::RunTrainBody(to, log, c.arm, &learnt);

  const hw::CalibrationSummary calibration = hw::CalibrateArm(nominal, log);
  const hw::Arm calibrated = hw::ApplyDeviation(nominal, calibration.deviation);

  // The residual of the calibrated description, learnt by the same MLP and LM.
  Eigen::MatrixXd q(6, log.size()), residual(6, log.size());
  for (int i = 0; i < log.size(); ++i) {
    q.col(i) = log.q.row(i).transpose();
    const hw::RobotModel::EndPoints e = calibrated.EndPointsInWorld(q.col(i));
    residual.col(i).head<3>() = log.tcp.row(i).transpose() - e.tcp;
    residual.col(i).tail<3>() = log.flange.row(i).transpose() - e.flange;
  }
  learn::TrainBodyOptions ro = to;
  ro.time_budget_s = s.residual_budget_s;
  // The residual is small and smooth (compliance, what the identification left): a small net
  // learns it in a fraction of the paper-sized one's epoch time.
  ro.hidden = {16, 16};
  learn::BodyModel correction;
  learn::TrainBodyModel(ro, q, residual,
                        {"tcp_x", "tcp_y", "tcp_z", "flange_x", "flange_y", "flange_z"}, c.arm,
                        &correction);

  const std::vector<Joints> eval =
      hw::TrayWorkspaceConfigurations(nominal, s.eval_samples, 90000 + c.seed);
  BodyErrors e_nominal, e_calibrated, e_learnt, e_hybrid;
  for (const Joints& x : eval) {
    const hw::RobotModel::EndPoints t = truth.EndPointsInWorld(x);
    const hw::RobotModel::EndPoints n = nominal.EndPointsInWorld(x);
    const hw::RobotModel::EndPoints k = calibrated.EndPointsInWorld(x);
    e_nominal.tcp.push_back((n.tcp - t.tcp).norm());
    e_nominal.axis.push_back(Angle(n.tool_axis, t.tool_axis));
    e_calibrated.tcp.push_back((k.tcp - t.tcp).norm());
    e_calibrated.axis.push_back(Angle(k.tool_axis, t.tool_axis));
    const Eigen::VectorXd l = learnt.Predict(x);
    e_learnt.tcp.push_back((l.head<3>() - t.tcp).norm());
    if (l.size() >= 6)
      e_learnt.axis.push_back(Angle((l.head<3>() - l.segment<3>(3)).normalized(), t.tool_axis));
    const Eigen::VectorXd r = correction.Predict(x);
    const Eigen::Vector3d h_tcp = k.tcp + r.head<3>(), h_flange = k.flange + r.segment<3>(3);
    e_hybrid.tcp.push_back((h_tcp - t.tcp).norm());
    e_hybrid.axis.push_back(Angle((h_tcp - h_flange).normalized(), t.tool_axis));
  }
  nlohmann::json j = {{"arm", c.arm},
                      {"seed", c.seed},
                      {"samples", c.samples},
                      {"tracker_noise_mm", c.tracker_noise * 1e3},
                      {"compliance", c.compliance},
                      {"eval_samples", eval.size()},
                      {"calibration_parameters", calibration.identified.size()},
                      {"learnt_epochs", trained.TotalEpochs()},
                      {"nominal", Report(e_nominal)},
                      {"calibrated", Report(e_calibrated)},
                      {"learnt", Report(e_learnt)},
                      {"hybrid", Report(e_hybrid)}};
  j["seconds"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::cerr << "body-accuracy " << c.arm << " seed " << c.seed << " n " << c.samples << " noise "
            << c.tracker_noise * 1e3 << " mm compliance " << c.compliance << ": TCP RMSE nominal "
            << j["nominal"]["tcp_rmse_mm"] << " calibrated " << j["calibrated"]["tcp_rmse_mm"]
            << " learnt " << j["learnt"]["tcp_rmse_mm"] << " hybrid " << j["hybrid"]["tcp_rmse_mm"]
            << " mm (" << j["seconds"] << " s)\n";
  return j;
}

void Figure(const nlohmann::json& main_cases, const std::string& path) {
  io::FigureOptions fo;
  fo.title = "TCP RMSE on the arm as built (10k samples, compliance on), per true arm";
  fo.x_label = "true arm (rx130b seeds, then tx90l seeds)";
  fo.y_label = "TCP RMSE (mm, log)";
  fo.log_y = true;
  io::Figure f(fo);
  const std::vector<std::pair<std::string, io::Color>> bodies = {
      {"nominal", io::Color{200, 60, 60}},
      {"calibrated", io::Color{40, 120, 200}},
      {"learnt", io::Color{40, 160, 40}},
      {"hybrid", io::Color{160, 40, 160}}};
  for (const auto& [name, colour] : bodies) {
    std::vector<double> x, y;
    int i = 0;
    for (const auto& c : main_cases) {
      if (!c["compliance"].get<bool>()) continue;
      x.push_back(i++);
      y.push_back(c[name]["tcp_rmse_mm"].get<double>());
    }
    f.AddLine(x, y, colour, name);
    f.AddScatter(x, y, colour, "", 4);
  }
  f.AddHorizontalLine(0.2, io::Color{0, 0, 0}, "0.2 mm floor");
  f.SavePng(path);
}

}  // namespace
}  // namespace bodyspace

int main(int argc, char** argv) {
  using namespace bodyspace;
  CLI::App app(
      "bodyspace-bench-body-accuracy: nominal, calibrated, learnt and hybrid bodies on true arms");
  int arms_per_type = 10, sweep_arms = 3;
  bool no_sweeps = false, no_rigid = false;
  Settings settings;
  std::string out = "body_accuracy.json", figure = "body_accuracy.png";
  std::vector<std::string> types = {"rx130b", "tx90l"};
  app.add_option("--arms-per-type", arms_per_type, "seeded true arms per arm type")
      ->capture_default_str();
  app.add_option("--types", types, "arm types (names in the reference cell)")
      ->capture_default_str();
  app.add_option("--budget", settings.budget_s, "s of training per learnt model")
      ->capture_default_str();
  app.add_option("--residual-budget", settings.residual_budget_s,
                 "s of training per residual model")
      ->capture_default_str();
  app.add_option("--eval-samples", settings.eval_samples, "held-out workspace configurations")
      ->capture_default_str();
  app.add_option("--sweep-arms", sweep_arms, "arms per type in the sample-count and noise sweeps")
      ->capture_default_str();
  app.add_flag("--no-sweeps", no_sweeps, "skip the sample-count and tracker-noise sweeps");
  app.add_flag("--no-rigid", no_rigid, "skip the runs without compliance");
  app.add_option("--out", out, "JSON to write")->capture_default_str();
  app.add_option("--figure", figure, "PNG to write")->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  try {
    const io::CellDescription reference = io::ReadCellDescription(io::ReferenceCellPath());
    nlohmann::json j;
    j["bench"] = "body-accuracy";
    j["planner_uses"] =
        "learnt body model for PMP's internal simulation; its loop closed on the calibrated "
        "description plus the learnt correction (the hybrid), verified on the calibrated one";
    j["settings"] = {{"budget_s", settings.budget_s},
                     {"residual_budget_s", settings.residual_budget_s},
                     {"eval_samples", settings.eval_samples}};
    j["main"] = nlohmann::json::array();
    for (const std::string& arm : types) {
      for (int s = 1; s <= arms_per_type; ++s) {
        for (bool compliance : {true, false}) {
          if (!compliance && no_rigid) continue;
          j["main"].push_back(RunCase(
              reference, {arm, static_cast<unsigned>(s), 10000, 5e-5, compliance}, settings));
        }
      }
    }
    j["sweeps"] = nlohmann::json::array();
    if (!no_sweeps) {
      for (const std::string& arm : types) {
        for (int s = 1; s <= sweep_arms; ++s) {
          for (int n : {1000, 3000, 30000}) {
            j["sweeps"].push_back(
                RunCase(reference, {arm, static_cast<unsigned>(s), n, 5e-5, true}, settings));
          }
          for (double noise : {2e-5, 1e-4, 5e-4}) {
            j["sweeps"].push_back(
                RunCase(reference, {arm, static_cast<unsigned>(s), 10000, noise, true}, settings));
          }
        }
      }
    }
    io::WriteFileAtomic(out, j.dump(2) + "\n");
    Figure(j["main"], figure);
    std::cout << "wrote " << out << " and " << figure << "\n";
  } catch (const std::exception& e) {
    std::cerr << "bodyspace-bench-body-accuracy: error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
