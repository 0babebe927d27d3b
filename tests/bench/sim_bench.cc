// Speed of the cell simulator on realistic programs: the structured layout (paper Fig. 1b),
// each arm inserting its three fuses into its stand with scripted top-down moves (about 12 s of
// cell time at 30 % speed override with both arms at once; about a minute at 5 % with one arm
// after the other). Goal: well under 100 ms per simulation, since
// the planner verifies every program it writes.
//
//   cmake --build build --target bodyspace-bench-sim && build/bin/bodyspace-bench-sim

#include <benchmark/benchmark.h>

#include <cstdio>
#include <stdexcept>

#include "datasets/scene_generator.h"
#include "hw/cell.h"
#include "hw/sim.h"
#include "hw/sim_program_builder.h"
#include "hw/world.h"
#include "io/error.h"

namespace bodyspace {
namespace {

// `speed_override` for the moves; `sequential`: the tx90l waits until the rx130b is done (one
// arm at a time, as when the arms share a region), which doubles the cell time.
struct Fixture {
  hw::Cell cell = hw::Cell::Load();
  io::Scene scene;
  io::Program program;
  int fuses = 0;

  Fixture(double speed_override, bool sequential) {
    // Scripted top-down moves need every approach point reachable; not every layout allows it
    // near the edges of the arms' reach, so take the first seed that does.
    for (unsigned seed = 1; seed < 50; ++seed) {
      if (TryBuild(seed, speed_override, sequential)) return;
    }
    throw std::runtime_error("no structured layout could be scripted");
  }

  bool TryBuild(unsigned seed, double speed_override, bool sequential) {
    datasets::SceneOptions so;
    so.kind = datasets::LayoutKind::kStructured;
    so.seed = seed;
    if (!datasets::GenerateScene(cell, so, &scene).success) return false;
    hw::TrajectoryTimingOptions timing;
    timing.speed_override = speed_override;
    hw::ProgramBuilder b(cell, scene, timing);
    const io::Catalogue& catalogue = cell.catalogue();
    const Eigen::Vector3d up(0, 0, 0.05);
    fuses = 0;
    try {
      std::string previous;
      for (const hw::Arm& arm : cell.arms()) {
        // Its stand and its fuses: what only this arm reaches.
        const io::SceneObject* stand = nullptr;
        std::vector<const io::SceneObject*> parts;
        for (const io::SceneObject& o : scene.objects) {
          const auto reach = datasets::ReachOf(cell, o);
          if (reach.arms.size() != 1 || reach.arms[0] != arm.name()) continue;
          if (catalogue.Get(o.kind).IsStand()) {
            stand = &o;
          } else {
            parts.push_back(&o);
          }
        }
        if (stand == nullptr) return false;
        if (sequential && !previous.empty()) {
          b.WaitFor(arm.name(), previous, static_cast<int>(b.ArmSteps(previous).steps.size()) - 1);
        }
        const auto holes = io::HolesOf(*stand, catalogue.Get(stand->kind));
        const double across = stand->yaw + M_PI / 2;  // jaws across the stand
        for (std::size_t i = 0; i < parts.size() && i < holes.size(); ++i) {
          const io::ObjectKind& kind = catalogue.Get(parts[i]->kind);
          const Eigen::Vector3d grasp = hw::GraspPointOf(*parts[i], kind);
          const Eigen::Vector3d insert = hw::InsertionPointOf(holes[i], kind);
          b.MoveToTcp(arm.name(), grasp + up);
          b.MoveLineTo(arm.name(), grasp);
          b.Grasp(arm.name(), parts[i]->id, grasp);
          b.MoveLineTo(arm.name(), grasp + up);
          b.MoveToTcp(arm.name(), insert + up, across);
          b.MoveLineTo(arm.name(), insert);
          b.Release(arm.name(), parts[i]->id, holes[i].name, insert);
          b.MoveLineTo(arm.name(), insert + up);
          ++fuses;
        }
        b.MoveTo(arm.name(), arm.home());
        previous = arm.name();
      }
    } catch (const Error&) {
      return false;
    }
    program = b.Build();
    return true;
  }
};

const Fixture& Get(int variant) {
  static const Fixture parallel(0.3, false);
  static const Fixture sequential_slow(0.05, true);
  return variant == 0 ? parallel : sequential_slow;
}

void BM_SimulateStructuredSixFuses(benchmark::State& state) {
  const Fixture& f = Get(static_cast<int>(state.range(0)));
  hw::SimOptions options;
  options.record_traces = state.range(1) != 0;
  hw::SimulationSummary s;
  for (auto _ : state) {
    s = hw::Simulate(f.cell, f.scene, f.program, options);
    benchmark::DoNotOptimize(s.report.samples);
  }
  std::size_t samples = 0;
  for (const auto& arm : f.program.arms) {
    for (const auto& step : arm.steps) samples += step.trajectory.t.size();
  }
  state.counters["program_s"] = f.program.Makespan();
  state.counters["fuses"] = f.fuses;
  state.counters["trajectory_samples"] = static_cast<double>(samples);
  state.counters["grid_samples"] = s.report.samples;
  state.counters["distance_queries"] = s.distance_queries;
  state.counters["violations"] = static_cast<double>(s.report.violations.size());
  state.counters["inserted"] = s.report.parts_inserted;
  state.SetLabel(s.BriefReport().substr(0, s.BriefReport().find(',')));
}
// Args: variant (0: both arms at once at 30 %, 1: one after the other at 5 %), record traces.
BENCHMARK(BM_SimulateStructuredSixFuses)
    ->ArgNames({"variant", "traces"})
    ->Args({0, 1})
    ->Args({0, 0})
    ->Args({1, 1})
    ->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace bodyspace

BENCHMARK_MAIN();
