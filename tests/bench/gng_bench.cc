// Space model benchmarks and quality floors:
//   * paper strategy on a 10,000-sample babbling log of each arm (simulated cell): 400-550
//     neurons, quantisation error <= 25 mm, topographic error <= 10 %, coverage p95 <= 40 mm,
//     training <= 1 s;
//   * Fritzke's strategy: >= 1 M signals/s with 500 neurons on one core;
//   * value field solve on a ~500-neuron map <= 1 ms after factorisation.
// Counters carry the measured values and floor_ok = 1 when a floor holds.
//
//   cmake --build build --target bodyspace-bench-gng && build/bin/bodyspace-bench-gng

#include <benchmark/benchmark.h>

#include <map>
#include <random>
#include <string>

#include "datasets/babbler.h"
#include "hw/cell.h"
#include "io/cell.h"
#include "learn/gng.h"
#include "learn/space_objects.h"
#include "learn/space_synthetic.h"
#include "learn/space_training.h"
#include "learn/value_field.h"

namespace bodyspace {
namespace {

const char* const kArms[] = {"tx90l", "rx130b"};

// A 10,000-sample babbling log of an arm of the reference cell, made once per arm and seed.
const io::BabbleLog& BabbleLog(const std::string& arm, unsigned seed) {
  static std::map<std::pair<std::string, unsigned>, io::BabbleLog> logs;
  auto it = logs.find({arm, seed});
  if (it == logs.end()) {
    static const hw::Cell cell = hw::Cell::Load(io::ReferenceCellPath());
    datasets::BabbleOptions o;
    o.arm = arm;
    o.samples = 10000;
    o.seed = seed;
    o.show_progress = false;
    io::BabbleLog log;
    const datasets::BabbleSummary s = datasets::RunBabble(cell, o, &log);
    if (!s.IsSuccess()) throw std::runtime_error(s.BriefReport());
    it = logs.emplace(std::make_pair(arm, seed), std::move(log)).first;
  }
  return it->second;
}

// Paper strategy on each arm's log: the quality floors. Args: arm index, babbling seed.
void BM_PaperMapFromBabble(benchmark::State& state) {
  const std::string arm = kArms[state.range(0)];
  const auto seed = static_cast<unsigned>(state.range(1));
  const io::BabbleLog& log = BabbleLog(arm, seed);
  learn::SpaceTrainingOptions o;
  o.show_progress = false;
  o.gng.seed = seed;
  learn::SpaceTrainingSummary s;
  for (auto _ : state) {
    learn::SpaceMap map;
    s = learn::RunSpaceTraining(o, log.tcp, &map);
    benchmark::DoNotOptimize(map);
  }
  const learn::SpaceMapMetrics& t = s.training_metrics;
  state.SetLabel(arm + " seed " + std::to_string(seed));
  state.counters["neurons"] = t.neurons;
  state.counters["edges"] = t.edges;
  state.counters["median_edge_mm"] = 1e3 * t.median_edge_length;
  state.counters["qe_mm"] = 1e3 * t.quantisation_error;
  state.counters["te_pct"] = 100.0 * t.topographic_error;
  state.counters["p95_mm"] = 1e3 * s.holdout_metrics.coverage_p95;
  state.counters["holdout_te_pct"] = 100.0 * s.holdout_metrics.topographic_error;
  state.counters["layer_points"] = s.layer_points;
  state.counters["passes"] = s.epochs;
  state.counters["train_s"] = s.training_time_s;
  const bool ok = s.IsUsable() && t.neurons >= 400 && t.neurons <= 550 &&
                  t.quantisation_error <= 0.025 && t.topographic_error <= 0.10 &&
                  s.holdout_metrics.coverage_p95 <= 0.040 && s.training_time_s <= 1.0;
  state.counters["floor_ok"] = ok ? 1 : 0;
}
BENCHMARK(BM_PaperMapFromBabble)
    ->ArgsProduct({{0, 1}, {1, 2, 3}})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);

// The same on the synthetic stand-in of the original maps' extent (cell.md), for reference.
void BM_PaperMapSynthetic(benchmark::State& state) {
  learn::SyntheticBabbleOptions b;
  b.box = state.range(0) == 0 ? learn::OriginalTxMapBox() : learn::OriginalRxMapBox();
  b.num_points = 10000;
  const learn::Points3 points = learn::SyntheticBabble(b);
  learn::SpaceTrainingOptions o;
  o.show_progress = false;
  learn::SpaceTrainingSummary s;
  for (auto _ : state) {
    learn::SpaceMap map;
    s = learn::RunSpaceTraining(o, points, &map);
  }
  state.SetLabel(state.range(0) == 0 ? "original TX extent" : "original RX extent");
  state.counters["neurons"] = s.training_metrics.neurons;
  state.counters["median_edge_mm"] = 1e3 * s.training_metrics.median_edge_length;
  state.counters["qe_mm"] = 1e3 * s.training_metrics.quantisation_error;
  state.counters["te_pct"] = 100.0 * s.training_metrics.topographic_error;
  state.counters["p95_mm"] = 1e3 * s.holdout_metrics.coverage_p95;
}
BENCHMARK(BM_PaperMapSynthetic)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->Iterations(1);

learn::Points3 UniformInBox(const Eigen::AlignedBox3d& box, int n, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  learn::Points3 p(n, 3);
  for (int i = 0; i < n; ++i) {
    for (int a = 0; a < 3; ++a) p(i, a) = box.min()[a] + u(rng) * box.sizes()[a];
  }
  return p;
}

// Fritzke's GNG at a fixed size: signals per second on one core. Arg: neurons.
void BM_FritzkeSignals(benchmark::State& state) {
  const int neurons = static_cast<int>(state.range(0));
  learn::GngOptions o;
  o.strategy = learn::GngStrategy::kFritzke;
  o.fritzke.max_neurons = neurons;
  const learn::Points3 points = UniformInBox(learn::OriginalTxMapBox(), 1 << 16, 1);
  std::unique_ptr<learn::GngLearner> gng = learn::GngLearner::Create(o);
  gng->Initialise(points);
  // Grow to the size first; the timed signals then run at that size.
  Eigen::Index k = 0;
  while (gng->num_neurons() < neurons) {
    gng->Present(points.row(k).transpose());
    k = (k + 1) % points.rows();
  }
  for (auto _ : state) {
    gng->Present(points.row(k).transpose());
    k = (k + 1) % points.rows();
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["neurons"] = gng->num_neurons();
  state.counters["signals_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_FritzkeSignals)->Arg(500)->Arg(1000)->MinTime(1.0);

const learn::SpaceMap& FiveHundredNeuronMap() {
  static const learn::SpaceMap map = [] {
    learn::SpaceTrainingOptions o;
    o.show_progress = false;
    o.gng.strategy = learn::GngStrategy::kFritzke;
    o.gng.fritzke.max_neurons = 500;
    learn::SyntheticBabbleOptions b;
    b.num_points = 10000;
    learn::SpaceMap m;
    learn::RunSpaceTraining(o, learn::SyntheticBabble(b), &m);
    return m;
  }();
  return map;
}

// One value-field solve after factorisation (two triangular solves).
void BM_ValueFieldSolve(benchmark::State& state) {
  const learn::SpaceMap& map = FiveHundredNeuronMap();
  learn::ValueField field(map);
  Eigen::VectorXd r = Eigen::VectorXd::Zero(map.num_neurons());
  r[map.num_neurons() / 2] = 1.0;
  // The solve alone (the triangular solves, without copying the reward in and out), averaged:
  // single calls on a shared machine are preempted now and then.
  double total = 0.0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(field.Solve(r));
    total += field.stats().last_solve_time_s;
  }
  const double mean = total / static_cast<double>(state.iterations());
  state.counters["neurons"] = map.num_neurons();
  state.counters["solve_us"] = 1e6 * mean;
  state.counters["floor_ok"] = mean <= 1e-3 ? 1 : 0;
}
BENCHMARK(BM_ValueFieldSolve)->Unit(benchmark::kMicrosecond);

// Factorisation of the map's system from scratch.
void BM_ValueFieldFactorise(benchmark::State& state) {
  const learn::SpaceMap& map = FiveHundredNeuronMap();
  for (auto _ : state) {
    learn::ValueField field(map);
    benchmark::DoNotOptimize(field);
  }
}
BENCHMARK(BM_ValueFieldFactorise)->Unit(benchmark::kMicrosecond);

// A scene change: an object occupies a stand's worth of neurons (row deletions), the field is
// solved, and the object leaves again (row additions).
void BM_ValueFieldOccupancyChange(benchmark::State& state) {
  const learn::SpaceMap& map = FiveHundredNeuronMap();
  learn::ValueFieldOptions o;
  o.refactor_interval = 1 << 30;  // measure the modifications alone
  learn::ValueField field(map, o);
  const std::vector<int> occupied = learn::OccupiedNeurons(map, {{{0.1, 0.25, 0.0}, 0.079}}, 0.0);
  Eigen::VectorXd r = Eigen::VectorXd::Constant(map.num_neurons(), 1.0 / map.num_neurons());
  for (auto _ : state) {
    field.SetOccupied(occupied);
    benchmark::DoNotOptimize(field.Solve(r));
    field.SetOccupied({});
    benchmark::DoNotOptimize(field.Solve(r));
  }
  state.counters["occupied"] = static_cast<double>(occupied.size());
}
BENCHMARK(BM_ValueFieldOccupancyChange)->Unit(benchmark::kMicrosecond);

// A via-point path across the map (solve and climb).
void BM_ValueFieldClimb(benchmark::State& state) {
  const learn::SpaceMap& map = FiveHundredNeuronMap();
  learn::ValueField field(map);
  const int from = map.Nearest(Eigen::Vector3d(-0.15, 0.05, 0.05));
  const int to = map.Nearest(Eigen::Vector3d(0.38, 0.47, 0.1));
  size_t via = 0;
  for (auto _ : state) via = field.Climb(from, to).neurons.size();
  state.counters["via_points"] = static_cast<double>(via);
}
BENCHMARK(BM_ValueFieldClimb)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace bodyspace

BENCHMARK_MAIN();
