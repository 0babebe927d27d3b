// PMP reaching benchmark and its comparison with the engineered baseline's
// inverse kinematics (PMP's solve rate within 0.5 % of KDL LMA's at 1 mm): random
// top-down targets in the tray per arm, both solvers judged with the true kinematics (hw/), on
// the same targets. Writes JSON and prints a table.
//   bodyspace-bench-pmp --models MODELS_DIR [--targets 10000] [--out pmp.json]
// MODELS_DIR/<arm>/body is each arm's body-model artifact.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <iostream>
#include <nlohmann/json.hpp>
#include <random>

#include "hw/reachability.h"
#include "io/atomic_file.h"
#include "plan/kdl_kinematics.h"
#include "plan/pmp.h"
#include "tests/bench/bench_stats.h"
#include "tests/plan/measured_tcp_sensor.h"

using namespace bodyspace;

namespace {
using bench::Distribution;
using bench::Percentile;

double ThreadCpuSeconds() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}
}  // namespace

int main(int argc, char** argv) {
  std::string models, out = "pmp_bench.json", cell_path = io::ReferenceCellPath();
  int targets = 10000;
  unsigned seed = 2024;
  CLI::App app("PMP reaching benchmark");
  app.add_option("--models", models, "models directory (<arm>/body)")->required();
  app.add_option("--cell", cell_path, "cell file");
  app.add_option("--targets", targets, "random targets per arm");
  app.add_option("--seed", seed, "target seed");
  app.add_option("--out", out, "JSON result file");
  CLI11_PARSE(app, argc, argv);
  try {
    const hw::Cell cell = hw::Cell::Load(cell_path);
    nlohmann::json result = {{"targets_per_arm", targets}, {"arms", nlohmann::json::object()}};
    std::printf("%-8s %9s %9s %9s %9s %10s %10s %9s %9s %9s\n", "arm", "reachable", "reached%",
                "unreach", "flagged%", "closed p99", "open p99", "ms/reach", "kdl%", "kdl ms");
    for (const hw::Arm& arm : cell.arms()) {
      const learn::BodyModel model = learn::BodyModel::Load(models + "/" + arm.name() + "/body");
      plan::PmpReacher reacher(model, arm.description.work_lower, arm.description.work_upper);
      plan::testing::MeasuredTcpSensor sensor(arm);
      const plan::KdlArm kdl(arm);
      std::mt19937_64 rng(seed);
      const auto& tray = cell.tray();
      std::uniform_real_distribution<double> ux(tray.min_xy.x(), tray.max_xy.x());
      std::uniform_real_distribution<double> uy(tray.min_xy.y(), tray.max_xy.y());
      std::uniform_real_distribution<double> uz(0.02, 0.15);
      int reachable = 0, reached = 0, unreachable = 0, flagged = 0;
      std::vector<double> closed_err, open_err, axis_err;
      double seconds = 0, cpu_seconds = 0, reachable_cpu = 0, unreachable_cpu = 0;
      double steps = 0, rounds = 0;
      int kdl_reached = 0, kdl_false = 0;
      double kdl_cpu = 0;
      std::vector<double> kdl_err;
      for (int i = 0; i < targets; ++i) {
        const Eigen::Vector3d p(ux(rng), uy(rng), uz(rng));
        const bool truth = hw::SolveTopDownIk(arm, p).success;
        plan::ReachProblem problem;
        problem.start = arm.description.home;
        problem.target = p;
        problem.tcp_offset = arm.model.tcp_offset();
        // Open loop first (what the internal simulation alone predicts), then closed loop.
        const plan::ReachResult open = reacher.Reach(problem);
        const auto t0 = std::chrono::steady_clock::now();
        const double c0 = ThreadCpuSeconds();
        const plan::ReachResult r = reacher.Reach(problem, &sensor);
        const double cpu = ThreadCpuSeconds() - c0;
        seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        cpu_seconds += cpu;
        (truth ? reachable_cpu : unreachable_cpu) += cpu;
        steps += r.steps;
        rounds += r.feedback_rounds;
        const double err = (arm.TcpInWorld(r.q) - p).norm();
        const double axis = std::acos(std::clamp(-arm.ToolAxisInWorld(r.q).z(), -1.0, 1.0));
        // The baseline from the same start, as the engineered planner seeds it.
        const double k0 = ThreadCpuSeconds();
        const plan::KdlIkResult ik = kdl.SolveTopDown(p, arm.description.home);
        kdl_cpu += ThreadCpuSeconds() - k0;
        const double ik_err = (arm.TcpInWorld(ik.q) - p).norm();
        const double ik_axis = std::acos(std::clamp(-arm.ToolAxisInWorld(ik.q).z(), -1.0, 1.0));
        const bool ik_ok = ik.ok() && ik_err <= 1e-3 && ik_axis <= 2.0 * M_PI / 180.0;
        if (truth) {
          ++reachable;
          closed_err.push_back(err);
          axis_err.push_back(axis);
          open_err.push_back((arm.TcpInWorld(open.q) - p).norm());
          reached += r.IsReached() && err <= 1e-3 && axis <= 2.0 * M_PI / 180.0;
          kdl_reached += ik_ok;
          if (ik.ok()) kdl_err.push_back(ik_err);
        } else {
          kdl_false += ik.ok();
          ++unreachable;
          flagged += !r.IsReached();
        }
      }
      const double reached_share = reachable ? 100.0 * reached / reachable : NAN;
      const double flagged_share = unreachable ? 100.0 * flagged / unreachable : NAN;
      // CPU time of this thread is "on one core" even when the machine is busy; wall time is
      // reported beside it.
      const double ms = 1e3 * cpu_seconds / targets;
      const double kdl_share = reachable ? 100.0 * kdl_reached / reachable : NAN;
      const double kdl_ms = 1e3 * kdl_cpu / targets;
      std::printf("%-8s %9d %9.2f %9d %9.2f %10.3f %10.3f %9.3f %9.2f %9.3f\n", arm.name().c_str(),
                  reachable, reached_share, unreachable, flagged_share,
                  Percentile(closed_err, 0.99) * 1e3, Percentile(open_err, 0.99) * 1e3, ms,
                  kdl_share, kdl_ms);
      result["arms"][arm.name()] = {
          {"reachable", reachable},
          {"reached_within_1mm_2deg_percent", reached_share},
          {"unreachable", unreachable},
          {"reported_unreachable_percent", flagged_share},
          {"closed_loop_error_mm", Distribution(closed_err, 1e3)},
          {"open_loop_error_mm", Distribution(open_err, 1e3)},
          {"closed_loop_axis_deg", Distribution(axis_err, 180.0 / M_PI)},
          {"ms_per_reach_closed_loop", ms},
          {"cpu_ms_per_reachable_target", reachable ? 1e3 * reachable_cpu / reachable : NAN},
          {"cpu_ms_per_unreachable_target",
           unreachable ? 1e3 * unreachable_cpu / unreachable : NAN},
          {"wall_ms_per_reach_closed_loop", 1e3 * seconds / targets},
          {"mean_relaxation_steps", steps / targets},
          {"mean_feedback_rounds", rounds / targets},
          {"kdl_lma",
           {{"reached_within_1mm_2deg_percent", kdl_share},
            {"solved_but_unreachable", kdl_false},
            {"error_mm", Distribution(kdl_err, 1e3)},
            {"cpu_ms_per_target", kdl_ms}}},
          // The floor: PMP's solve rate within 0.5 % (points) of KDL LMA's.
          {"pmp_minus_kdl_percent", reached_share - kdl_share}};
    }
    io::WriteFileAtomic(out, result.dump(2) + "\n");
    std::cout << "wrote " << out << "\n";
  } catch (const std::exception& e) {
    std::cerr << "bench-pmp: error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
