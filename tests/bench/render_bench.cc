// Ray casting and rendering speed of the simulated Kinect on one core: a 640 x 480 frame of a
// ten-object scene (goal: <= 5 ms of ray casting), with 16-wide coherent packets and, for
// comparison, one ray at a time.
//
//   bodyspace-bench-render [--benchmark_out=render.json --benchmark_out_format=json]
#include <benchmark/benchmark.h>

#include "datasets/scene_generator.h"
#include "hw/cell.h"
#include "hw/render.h"

namespace {
using namespace bodyspace;

struct Fixture {
  hw::Cell cell = hw::Cell::Load();
  io::Scene scene;
  std::vector<hw::ScenePart> parts;
  std::unique_ptr<hw::EmbreeScene> embree;

  Fixture() {
    datasets::SceneOptions so;
    so.kind = datasets::LayoutKind::kRandom;
    so.seed = 2024;
    so.counts = {{"fuse-14x51", 3}, {"fuse-10x38", 3}, {"stand-3x14", 2}, {"stand-4x10", 2}};
    const auto s = datasets::GenerateScene(cell, so, &scene);
    if (!s.success) throw std::runtime_error(s.message);
    // One filled hole per stand, so the inserted parts are part of the cost.
    for (io::SceneObject& o : scene.objects) {
      if (cell.catalogue().Get(o.kind).IsStand()) o.filled = {o.id + "/h1"};
    }
    parts = hw::BuildSceneParts(cell.description(), scene, hw::ArmCapsulesAtHome(cell));
    embree = std::make_unique<hw::EmbreeScene>(parts);
  }
};

Fixture& Get() {
  static Fixture f;
  return f;
}

void BM_PrimaryRaysPacket16(benchmark::State& state) {
  Fixture& f = Get();
  const hw::CameraModel camera(f.cell.description().camera);
  hw::PixelHits hits;
  for (auto _ : state) {
    f.embree->CastPrimary(camera, nullptr, nullptr, &hits);
    benchmark::DoNotOptimize(hits.depth.data());
  }
  state.counters["triangles"] = static_cast<double>(f.embree->triangles());
  state.counters["rays/s"] =
      benchmark::Counter(640.0 * 480.0, benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_PrimaryRaysPacket16)->Unit(benchmark::kMillisecond);

void BM_PrimaryRaysSingle(benchmark::State& state) {
  Fixture& f = Get();
  const hw::CameraModel camera(f.cell.description().camera);
  hw::PixelHits hits;
  for (auto _ : state) {
    f.embree->CastPrimarySingle(camera, &hits);
    benchmark::DoNotOptimize(hits.depth.data());
  }
  state.counters["rays/s"] =
      benchmark::Counter(640.0 * 480.0, benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_PrimaryRaysSingle)->Unit(benchmark::kMillisecond);

void RenderWith(benchmark::State& state, hw::DepthNoise noise) {
  Fixture& f = Get();
  hw::RenderOptions o;
  o.noise = noise;
  io::Frame frame;
  double rays = 0.0, shadow = 0.0;
  for (auto _ : state) {
    const hw::RenderSummary s =
        hw::RenderFrame(o, f.cell.description().camera, *f.embree, f.parts, &frame);
    rays += s.primary_time;
    shadow += s.shadow_time;
    benchmark::DoNotOptimize(frame.depth.data);
  }
  state.counters["primary_ms"] = 1e3 * rays / static_cast<double>(state.iterations());
  state.counters["shadow_ms"] = 1e3 * shadow / static_cast<double>(state.iterations());
}

void BM_RenderFrameExact(benchmark::State& state) { RenderWith(state, hw::DepthNoise::kNone); }
BENCHMARK(BM_RenderFrameExact)->Unit(benchmark::kMillisecond);

void BM_RenderFrameKinect(benchmark::State& state) { RenderWith(state, hw::DepthNoise::kKinect); }
BENCHMARK(BM_RenderFrameKinect)->Unit(benchmark::kMillisecond);

void BM_BuildScene(benchmark::State& state) {
  Fixture& f = Get();
  for (auto _ : state) {
    const auto parts =
        hw::BuildSceneParts(f.cell.description(), f.scene, hw::ArmCapsulesAtHome(f.cell));
    hw::EmbreeScene embree(parts);
    benchmark::DoNotOptimize(embree.triangles());
  }
}
BENCHMARK(BM_BuildScene)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
