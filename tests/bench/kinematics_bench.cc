// Speed of hw/'s true kinematics: forward kinematics (all frames, end points only), the TCP
// Jacobian, the table clearance and the top-down IK that decides reachability for scene
// generation (goal: < 0.2 ms per reachable point, a fast reject for far points).
//
//   cmake --build build --target bodyspace-bench-kinematics && build/bin/bodyspace-bench-kinematics
#include <benchmark/benchmark.h>

#include <random>
#include <vector>

#include "hw/cell.h"
#include "hw/reachability.h"

namespace bodyspace::hw {
namespace {

const Cell& Reference() {
  static const Cell cell = Cell::Load(io::ReferenceCellPath());
  return cell;
}

const Arm& ArmOf(const benchmark::State& state) {
  return Reference().arms()[static_cast<size_t>(state.range(0))];
}

std::vector<Joints> RandomConfigurations(const Arm& arm, int n) {
  std::mt19937_64 rng(1);
  std::vector<Joints> qs(static_cast<size_t>(n));
  for (Joints& q : qs) {
    for (int i = 0; i < 6; ++i) {
      q[i] = std::uniform_real_distribution<double>(arm.work_lower()[i], arm.work_upper()[i])(rng);
    }
  }
  return qs;
}

// Reachable top-down targets over the arm's part of the tray (grasp heights 0.02 .. 0.30 m).
std::vector<Eigen::Vector3d> ReachableTargets(const Arm& arm, int n) {
  std::mt19937_64 rng(2);
  const io::TrayDescription& tray = Reference().tray();
  std::uniform_real_distribution<double> ux(tray.min_xy.x(), tray.max_xy.x()),
      uy(tray.min_xy.y(), tray.max_xy.y()), uz(0.02, 0.30);
  std::vector<Eigen::Vector3d> targets;
  while (static_cast<int>(targets.size()) < n) {
    const Eigen::Vector3d p(ux(rng), uy(rng), uz(rng));
    if (SolveTopDownIk(arm, p).success) targets.push_back(p);
  }
  return targets;
}

void BM_ForwardKinematicsAllFrames(benchmark::State& state) {
  const Arm& arm = ArmOf(state);
  const std::vector<Joints> qs = RandomConfigurations(arm, 1024);
  RobotModel::Frames frames;
  size_t i = 0;
  for (auto _ : state) {
    arm.model.ForwardKinematics(qs[i++ & 1023], &frames);
    benchmark::DoNotOptimize(frames);
  }
  state.SetItemsProcessed(state.iterations());
}

void BM_EndPoints(benchmark::State& state) {
  const Arm& arm = ArmOf(state);
  const std::vector<Joints> qs = RandomConfigurations(arm, 1024);
  size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(arm.model.EndPointsAt(qs[i++ & 1023]));
  }
  state.SetItemsProcessed(state.iterations());
}

void BM_TcpJacobian(benchmark::State& state) {
  const Arm& arm = ArmOf(state);
  const std::vector<Joints> qs = RandomConfigurations(arm, 1024);
  size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(arm.model.TcpJacobian(qs[i++ & 1023]));
  }
  state.SetItemsProcessed(state.iterations());
}

void BM_TableClearance(benchmark::State& state) {
  const Arm& arm = ArmOf(state);
  const std::vector<Joints> qs = RandomConfigurations(arm, 1024);
  size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(TableClearance(arm, qs[i++ & 1023]));
  }
  state.SetItemsProcessed(state.iterations());
}

void BM_TopDownIkReachable(benchmark::State& state) {
  const Arm& arm = ArmOf(state);
  const std::vector<Eigen::Vector3d> targets = ReachableTargets(arm, 256);
  size_t i = 0;
  long iterations = 0, starts = 0;
  for (auto _ : state) {
    const TopDownIkResult r = SolveTopDownIk(arm, targets[i++ & 255]);
    iterations += r.iterations;
    starts += r.starts;
    benchmark::DoNotOptimize(r);
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["lm_iterations"] =
      benchmark::Counter(static_cast<double>(iterations), benchmark::Counter::kAvgIterations);
  state.counters["starts"] =
      benchmark::Counter(static_cast<double>(starts), benchmark::Counter::kAvgIterations);
}

// Over the whole tray box: reachable and unreachable points mixed, as scene generation asks.
void BM_TopDownIkTrayMix(benchmark::State& state) {
  const Arm& arm = ArmOf(state);
  std::mt19937_64 rng(3);
  const io::TrayDescription& tray = Reference().tray();
  std::uniform_real_distribution<double> ux(tray.min_xy.x(), tray.max_xy.x()),
      uy(tray.min_xy.y(), tray.max_xy.y()), uz(0.02, 0.30);
  std::vector<Eigen::Vector3d> targets(256);
  for (auto& p : targets) p = Eigen::Vector3d(ux(rng), uy(rng), uz(rng));
  size_t i = 0;
  long solved = 0;
  for (auto _ : state) solved += SolveTopDownIk(arm, targets[i++ & 255]).success;
  state.SetItemsProcessed(state.iterations());
  state.counters["solved"] =
      benchmark::Counter(static_cast<double>(solved), benchmark::Counter::kAvgIterations);
}

// Far away: rejected by the reach bound before any iteration.
void BM_TopDownIkFarAway(benchmark::State& state) {
  const Arm& arm = ArmOf(state);
  const Eigen::Vector3d target = arm.world_from_base * Eigen::Vector3d(2.0, 1.0, 0.3);
  for (auto _ : state) benchmark::DoNotOptimize(SolveTopDownIk(arm, target));
  state.SetItemsProcessed(state.iterations());
}

// Within reach but only outside the working range (behind the arm): every start runs out.
void BM_TopDownIkOutsideWorkingRange(benchmark::State& state) {
  const Arm& arm = ArmOf(state);
  const double j1 = 0.5 * (arm.work_lower()[0] + arm.work_upper()[0]) + 150 * M_PI / 180;
  const Eigen::Vector3d target =
      arm.world_from_base * Eigen::Vector3d(0.8 * std::cos(j1), 0.8 * std::sin(j1), 0.4);
  for (auto _ : state) benchmark::DoNotOptimize(SolveTopDownIk(arm, target));
  state.SetItemsProcessed(state.iterations());
}

// Argument: the arm's index in the reference cell (0 = rx130b, 1 = tx90l).
BENCHMARK(BM_ForwardKinematicsAllFrames)->Arg(0)->Arg(1);
BENCHMARK(BM_EndPoints)->Arg(0)->Arg(1);
BENCHMARK(BM_TcpJacobian)->Arg(0)->Arg(1);
BENCHMARK(BM_TableClearance)->Arg(0)->Arg(1);
BENCHMARK(BM_TopDownIkReachable)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_TopDownIkTrayMix)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_TopDownIkFarAway)->Arg(0)->Arg(1);
BENCHMARK(BM_TopDownIkOutsideWorkingRange)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace bodyspace::hw

BENCHMARK_MAIN();
