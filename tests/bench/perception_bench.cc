// Detection accuracy and speed of the perception pipeline on simulated Kinect frames
// (the floors): at least 50 generated scenes of every layout kind, seeds from 1000 (the
// tests use seeds below 100), holes filled at random, rendered with the Kinect model and
// perceived. Prints a table and writes it as JSON.
//
//   bodyspace-bench-perception [--scenes 50] [--seed 1000] [--fill 0.35] [--out FILE.json]
//                              [--kind KIND ...] [--keep-failures DIR] [--frames N]
//
// With --frames N every scene is rendered N times with independent noise and perceived from the
// fused depth (perception::FuseDepthFrames); CPU is reported per scene and per frame. The
// "calibration" table checks the stated 99 % bounds (io::PoseUncertainty): the share of objects
// (and of holes, by their bound at the hole's offset) whose true pose lies within them, and the
// scale of the uncalibrated bound that would hold 99 %.
#include <time.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <opencv2/core/utility.hpp>
#include <random>

#include "datasets/scene_generator.h"
#include "hw/cell.h"
#include "hw/render.h"
#include "hw/render_stage.h"
#include "io/atomic_file.h"
#include "io/error.h"
#include "io/frame_format.h"
#include "io/manifest.h"
#include "io/progress.h"
#include "perception/detection_metrics.h"
#include "perception/perceive.h"

namespace {
using namespace bodyspace;

double ThreadCpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

double Quantile(std::vector<double> v, double q) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const double pos = q * static_cast<double>(v.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(pos));
  const auto hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (pos - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

// The share of ratios (error over bound) at most 1.
double Covered(const std::vector<double>& ratios) {
  if (ratios.empty()) return std::nan("");
  return static_cast<double>(
             std::count_if(ratios.begin(), ratios.end(), [](double r) { return r <= 1.0; })) /
         static_cast<double>(ratios.size());
}

double YawDifference(double a, double b) {
  double d = std::fmod(a - b, M_PI);
  if (d > 0.5 * M_PI) d -= M_PI;
  if (d < -0.5 * M_PI) d += M_PI;
  return std::abs(d);
}

constexpr double kNearStand = 0.040;  // m between a fuse's wall and a stand's footprint
constexpr std::size_t kWorstKept = 20;

nlohmann::json WorstFirst(nlohmann::json list) {
  std::sort(list.begin(), list.end(), [](const nlohmann::json& a, const nlohmann::json& b) {
    return a["error_mm"].get<double>() > b["error_mm"].get<double>();
  });
  if (list.size() > kWorstKept) list.erase(list.begin() + kWorstKept, list.end());
  return list;
}

struct Tally {
  int scenes = 0, truth = 0, detected = 0, matched = 0, kind_correct = 0, holes = 0,
      hole_state_correct = 0;
  std::vector<double> part_errors, stand_errors, stand_yaw_errors, hole_errors;
  // Fuses whose wall is within kNearStand of a stand's footprint: the stand hides part of their
  // wall from the camera or the projector, which is where the largest errors were.
  std::vector<double> near_stand_part_errors;
  nlohmann::json worst_parts = nlohmann::json::array();  // the largest fuse errors, with seeds
  std::vector<double> wall_ms, cpu_ms, render_ms;
  std::vector<double> extract_ms, cluster_ms, pose_ms;  // wall time of the pipeline's stages
  std::vector<double> icp_iterations;                   // per object, both passes
  std::vector<double> icp_stand_ms, icp_part_ms;        // wall time of one object's ICP
  nlohmann::json failures = nlohmann::json::array();    // misses, false positives, wrong kinds
  std::vector<double> wall_ms_10, cpu_ms_10;            // scenes of at least 10 objects
  std::vector<double> plane_sigma_mm;
  std::vector<double> cpu_ms_per_frame;  // scene CPU (fusion included) / frames
  // Calibration: error over the stated bound (covered when <= 1) and over the uncalibrated one
  // (its p99 is the scale that would hold 99 %), per class.
  std::vector<double> fuse_ratio, fuse_raw_ratio, stand_ratio, stand_raw_ratio, yaw_ratio,
      yaw_raw_ratio, hole_ratio;
  std::vector<double> fuse_bound_mm, stand_bound_mm, end_hole_bound_mm, yaw_bound_deg;

  void Add(const perception::SceneComparison& c) {
    truth += c.truth_objects;
    detected += c.detected_objects;
    matched += c.matched;
    kind_correct += c.kind_correct;
    holes += c.holes;
    hole_state_correct += c.hole_state_correct;
    auto append = [](std::vector<double>* to, const std::vector<double>& from, double scale) {
      for (double x : from) to->push_back(scale * x);
    };
    append(&part_errors, c.part_errors, 1e3);
    append(&stand_errors, c.stand_errors, 1e3);
    append(&stand_yaw_errors, c.stand_yaw_errors, 180.0 / M_PI);
    append(&hole_errors, c.hole_errors, 1e3);
  }
  void Merge(const Tally& t) {
    scenes += t.scenes;
    truth += t.truth;
    detected += t.detected;
    matched += t.matched;
    kind_correct += t.kind_correct;
    holes += t.holes;
    hole_state_correct += t.hole_state_correct;
    for (const auto& f : t.failures) failures.push_back(f);
    for (const auto& f : t.worst_parts) worst_parts.push_back(f);
    for (auto [to, from] : {std::pair{&part_errors, &t.part_errors},
                            {&stand_errors, &t.stand_errors},
                            {&stand_yaw_errors, &t.stand_yaw_errors},
                            {&hole_errors, &t.hole_errors},
                            {&near_stand_part_errors, &t.near_stand_part_errors},
                            {&wall_ms, &t.wall_ms},
                            {&cpu_ms, &t.cpu_ms},
                            {&render_ms, &t.render_ms},
                            {&wall_ms_10, &t.wall_ms_10},
                            {&cpu_ms_10, &t.cpu_ms_10},
                            {&cpu_ms_per_frame, &t.cpu_ms_per_frame},
                            {&plane_sigma_mm, &t.plane_sigma_mm},
                            {&fuse_ratio, &t.fuse_ratio},
                            {&fuse_raw_ratio, &t.fuse_raw_ratio},
                            {&stand_ratio, &t.stand_ratio},
                            {&stand_raw_ratio, &t.stand_raw_ratio},
                            {&yaw_ratio, &t.yaw_ratio},
                            {&yaw_raw_ratio, &t.yaw_raw_ratio},
                            {&hole_ratio, &t.hole_ratio},
                            {&fuse_bound_mm, &t.fuse_bound_mm},
                            {&stand_bound_mm, &t.stand_bound_mm},
                            {&end_hole_bound_mm, &t.end_hole_bound_mm},
                            {&yaw_bound_deg, &t.yaw_bound_deg},
                            {&extract_ms, &t.extract_ms},
                            {&cluster_ms, &t.cluster_ms},
                            {&pose_ms, &t.pose_ms},
                            {&icp_iterations, &t.icp_iterations},
                            {&icp_stand_ms, &t.icp_stand_ms},
                            {&icp_part_ms, &t.icp_part_ms}}) {
      to->insert(to->end(), from->begin(), from->end());
    }
  }
  nlohmann::json ToJson() const {
    auto share = [](int a, int b) { return b > 0 ? static_cast<double>(a) / b : std::nan(""); };
    nlohmann::json j = {
        {"scenes", scenes},
        {"objects", truth},
        {"detections", detected},
        {"recall", share(matched, truth)},
        {"precision", share(matched, detected)},
        {"kind_correct", share(kind_correct, matched)},
        {"fuse_error_mm",
         {{"median", Quantile(part_errors, 0.5)},
          {"p99", Quantile(part_errors, 0.99)},
          {"max", Quantile(part_errors, 1.0)},
          {"n", part_errors.size()}}},
        {"fuse_near_stand_error_mm",
         {{"median", Quantile(near_stand_part_errors, 0.5)},
          {"p99", Quantile(near_stand_part_errors, 0.99)},
          {"max", Quantile(near_stand_part_errors, 1.0)},
          {"n", near_stand_part_errors.size()}}},
        {"stand_error_mm",
         {{"median", Quantile(stand_errors, 0.5)},
          {"p99", Quantile(stand_errors, 0.99)},
          {"max", Quantile(stand_errors, 1.0)},
          {"n", stand_errors.size()}}},
        {"stand_yaw_error_deg",
         {{"median", Quantile(stand_yaw_errors, 0.5)},
          {"p99", Quantile(stand_yaw_errors, 0.99)},
          {"max", Quantile(stand_yaw_errors, 1.0)}}},
        {"hole_error_mm",
         {{"median", Quantile(hole_errors, 0.5)},
          {"p99", Quantile(hole_errors, 0.99)},
          {"max", Quantile(hole_errors, 1.0)},
          {"n", hole_errors.size()}}},
        {"hole_state_correct", share(hole_state_correct, holes)},
        {"perceive_wall_ms",
         {{"median", Quantile(wall_ms, 0.5)},
          {"p95", Quantile(wall_ms, 0.95)},
          {"max", Quantile(wall_ms, 1.0)}}},
        {"perceive_cpu_ms",
         {{"median", Quantile(cpu_ms, 0.5)},
          {"p95", Quantile(cpu_ms, 0.95)},
          {"max", Quantile(cpu_ms, 1.0)}}},
        {"plane_sigma_mm",
         {{"median", Quantile(plane_sigma_mm, 0.5)}, {"max", Quantile(plane_sigma_mm, 1.0)}}},
        {"perceive_cpu_ms_per_frame",
         {{"median", Quantile(cpu_ms_per_frame, 0.5)},
          {"p95", Quantile(cpu_ms_per_frame, 0.95)},
          {"max", Quantile(cpu_ms_per_frame, 1.0)}}},
        {"calibration",
         {{"fuse_within_bound", Covered(fuse_ratio)},
          {"fuse_scale_for_p99", Quantile(fuse_raw_ratio, 0.99)},
          {"stand_within_bound", Covered(stand_ratio)},
          {"stand_scale_for_p99", Quantile(stand_raw_ratio, 0.99)},
          {"stand_yaw_within_bound", Covered(yaw_ratio)},
          {"stand_yaw_scale_for_p99", Quantile(yaw_raw_ratio, 0.99)},
          {"hole_within_bound", Covered(hole_ratio)},
          {"objects", fuse_ratio.size() + stand_ratio.size()},
          {"holes", hole_ratio.size()},
          {"fuse_bound_mm",
           {{"median", Quantile(fuse_bound_mm, 0.5)}, {"p99", Quantile(fuse_bound_mm, 0.99)}}},
          {"stand_bound_mm",
           {{"median", Quantile(stand_bound_mm, 0.5)}, {"p99", Quantile(stand_bound_mm, 0.99)}}},
          {"stand_yaw_bound_deg",
           {{"median", Quantile(yaw_bound_deg, 0.5)}, {"p99", Quantile(yaw_bound_deg, 0.99)}}},
          {"end_hole_bound_mm",
           {{"median", Quantile(end_hole_bound_mm, 0.5)},
            {"p99", Quantile(end_hole_bound_mm, 0.99)},
            {"max", Quantile(end_hole_bound_mm, 1.0)}}}}},
        {"render_wall_ms", {{"median", Quantile(render_ms, 0.5)}}},
        {"failures", failures},
        {"worst_fuses", WorstFirst(worst_parts)},
        {"stage_wall_ms_median",
         {{"crop_and_plane", Quantile(extract_ms, 0.5)},
          {"cluster_split_classify", Quantile(cluster_ms, 0.5)},
          {"icp_and_holes", Quantile(pose_ms, 0.5)}}},
        {"icp_iterations",
         {{"median", Quantile(icp_iterations, 0.5)}, {"max", Quantile(icp_iterations, 1.0)}}},
        {"icp_wall_ms_median",
         {{"stand", Quantile(icp_stand_ms, 0.5)}, {"part", Quantile(icp_part_ms, 0.5)}}}};
    if (!cpu_ms_10.empty()) {
      j["perceive_10_objects_cpu_ms"] = {{"median", Quantile(cpu_ms_10, 0.5)},
                                         {"p95", Quantile(cpu_ms_10, 0.95)},
                                         {"max", Quantile(cpu_ms_10, 1.0)},
                                         {"n", cpu_ms_10.size()}};
      j["perceive_10_objects_wall_ms"] = {{"median", Quantile(wall_ms_10, 0.5)},
                                          {"p95", Quantile(wall_ms_10, 0.95)}};
    }
    return j;
  }
};

// The gap (m) between a part's wall and the nearest stand's footprint (infinite without stands).
double ClearanceToStands(const io::Scene& scene, const io::Catalogue& catalogue,
                         const io::SceneObject& part) {
  double best = std::numeric_limits<double>::infinity();
  const double r = 0.5 * catalogue.Get(part.kind).diameter;
  for (const io::SceneObject& o : scene.objects) {
    const io::ObjectKind& kind = catalogue.Get(o.kind);
    if (!kind.IsStand()) continue;
    const Eigen::Vector2d d = part.position.head<2>() - o.position.head<2>();
    const double c = std::cos(o.yaw), s = std::sin(o.yaw);
    const double lx = std::abs(c * d.x() + s * d.y()) - 0.5 * kind.length;
    const double ly = std::abs(-s * d.x() + c * d.y()) - 0.5 * kind.width;
    const double outside = std::hypot(std::max(lx, 0.0), std::max(ly, 0.0));
    best = std::min(best, outside - r);
  }
  return best;
}

// Every hole of every stand holds a part with probability `p`.
void FillHoles(const io::Catalogue& catalogue, double p, std::mt19937_64* rng, io::Scene* scene) {
  std::bernoulli_distribution fill(p);
  for (io::SceneObject& o : scene->objects) {
    const io::ObjectKind& kind = catalogue.Get(o.kind);
    if (!kind.IsStand()) continue;
    o.filled.clear();
    for (const io::HoleInWorld& h : io::HolesOf(o, kind)) {
      if (fill(*rng)) o.filled.push_back(h.name);
    }
  }
}

}  // namespace

int main(int argc, char** argv) {
  int scenes = 50;
  unsigned seed0 = 1000;
  double fill = 0.35;
  std::string out = "bench_perception.json";
  std::vector<std::string> only_kinds;
  std::string keep_failures;
  int frames = 1;
  CLI::App app("perception accuracy and speed on simulated Kinect frames");
  app.add_option("--scenes", scenes, "scenes per layout kind")->capture_default_str();
  app.add_option("--seed", seed0, "first seed (tests use seeds below 100)")->capture_default_str();
  app.add_option("--fill", fill, "probability that a hole holds a part")->capture_default_str();
  app.add_option("--out", out, "JSON table to write")->capture_default_str();
  app.add_option("--kind", only_kinds, "only these layout kinds (repeatable; default: all)");
  app.add_option("--keep-failures", keep_failures,
                 "write truth.json, frame/ and detected.json of every scene with a failure here");
  app.add_option("--frames", frames, "depth frames per scene, fused before perception")
      ->capture_default_str()
      ->check(CLI::Range(1, 30));
  CLI11_PARSE(app, argc, argv);
  // The floor is per core: OpenCV would otherwise spread k-means and the distance transform
  // over its thread pool, which the per-thread CPU clock below does not see.
  cv::setNumThreads(1);

  try {
    const hw::Cell cell = hw::Cell::Load();
    const io::CellDescription& desc = cell.description();
    const perception::Perceiver perceiver(desc, perception::PerceptionOptions{});
    hw::RenderOptions render;
    render.noise = hw::DepthNoise::kKinect;
    std::vector<datasets::LayoutKind> kinds = datasets::AllLayoutKinds();
    if (!only_kinds.empty()) {
      kinds.clear();
      for (const std::string& k : only_kinds) kinds.push_back(datasets::LayoutKindFromString(k));
    }
    std::map<std::string, Tally> per_kind;
    io::Progress progress("perception bench", static_cast<std::int64_t>(kinds.size()) * scenes);
    std::int64_t done = 0;
    int generation_failures = 0;
    for (std::size_t ki = 0; ki < kinds.size(); ++ki) {
      Tally& tally = per_kind[datasets::ToString(kinds[ki])];
      for (int k = 0; k < scenes; ++k) {
        const unsigned seed =
            seed0 + 1000 * static_cast<unsigned>(kinds[ki]) + static_cast<unsigned>(k);
        datasets::SceneOptions so;
        so.kind = kinds[ki];
        so.seed = seed;
        if (so.kind == datasets::LayoutKind::kRandom) {
          so.counts = {{"fuse-14x51", 3}, {"fuse-10x38", 3}, {"stand-3x14", 2}, {"stand-4x10", 2}};
        }
        io::Scene truth;
        const datasets::SceneSummary gs = datasets::GenerateScene(cell, so, &truth);
        if (!gs.success) {
          ++generation_failures;
          progress.Update(++done);
          continue;
        }
        std::mt19937_64 rng(seed);
        FillHoles(desc.catalogue, fill, &rng, &truth);
        render.seed = seed;
        io::Frame frame;
        const hw::RenderSummary rs =
            hw::RenderScene(render, hw::SceneMeshOptions{}, desc, truth, {}, &frame);
        if (!rs.IsSuccess()) throw Error(rs.BriefReport());
        for (int f = 2; f <= frames; ++f) {
          hw::RenderOptions more = render;
          more.seed = hw::FrameSeed(seed, f);
          io::Frame next;
          const hw::RenderSummary ms =
              hw::RenderScene(more, hw::SceneMeshOptions{}, desc, truth, {}, &next);
          if (!ms.IsSuccess()) throw Error(ms.BriefReport());
          frame.more_depths.push_back(next.depth);
        }
        const double fuse_cpu0 = ThreadCpuSeconds();
        const io::Points3 points = perception::FramePoints(frame);
        const double fuse_cpu_ms = 1e3 * (ThreadCpuSeconds() - fuse_cpu0);
        io::Scene detected;
        const auto wall0 = std::chrono::steady_clock::now();
        const double cpu0 = ThreadCpuSeconds();
        std::vector<perception::Detection> details;
        const perception::PerceptionSummary ps = perceiver.Run(points, &detected, &details);
        const double cpu_ms = 1e3 * (ThreadCpuSeconds() - cpu0);
        tally.cpu_ms_per_frame.push_back((cpu_ms + fuse_cpu_ms) / frames);
        tally.plane_sigma_mm.push_back(1e3 * ps.plane_sigma);
        const double wall_ms =
            1e3 * std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
        if (!ps.IsSuccess()) throw Error(ps.BriefReport());
        const perception::SceneComparison cmp =
            perception::CompareScenes(truth, detected, desc.catalogue);
        tally.Add(cmp);
        for (const auto& m : cmp.matches) {
          const io::SceneObject& t = truth.objects[static_cast<std::size_t>(m.truth)];
          if (m.detected < 0 || !m.kind_correct || desc.catalogue.Get(t.kind).IsStand()) continue;
          const double clearance = ClearanceToStands(truth, desc.catalogue, t);
          if (clearance <= kNearStand) tally.near_stand_part_errors.push_back(1e3 * m.distance);
          tally.worst_parts.push_back({{"kind", datasets::ToString(kinds[ki])},
                                       {"seed", seed},
                                       {"id", t.id},
                                       {"error_mm", 1e3 * m.distance},
                                       {"clearance_mm", 1e3 * clearance}});
        }
        tally.worst_parts = WorstFirst(tally.worst_parts);
        for (const auto& m : cmp.matches) {
          if (m.detected < 0 || !m.kind_correct) continue;
          const io::SceneObject& t = truth.objects[static_cast<std::size_t>(m.truth)];
          const perception::Detection& det = details[static_cast<std::size_t>(m.detected)];
          const io::PoseUncertainty& u = *det.object.uncertainty;
          const io::ObjectKind& kind = desc.catalogue.Get(t.kind);
          if (!kind.IsStand()) {
            tally.fuse_ratio.push_back(m.distance / u.bound_xy);
            tally.fuse_raw_ratio.push_back(m.distance / det.raw_bound_xy);
            tally.fuse_bound_mm.push_back(1e3 * u.bound_xy);
            continue;
          }
          const double yaw_error = YawDifference(t.yaw, det.object.yaw);
          tally.stand_ratio.push_back(m.distance / u.bound_xy);
          tally.stand_raw_ratio.push_back(m.distance / det.raw_bound_xy);
          tally.yaw_ratio.push_back(yaw_error / u.bound_yaw);
          tally.yaw_raw_ratio.push_back(yaw_error / det.raw_bound_yaw);
          tally.stand_bound_mm.push_back(1e3 * u.bound_xy);
          tally.yaw_bound_deg.push_back(180.0 / M_PI * u.bound_yaw);
          double end = 0.0;
          for (const io::HoleSpec& h : kind.holes) end = std::max(end, std::abs(h.local_x));
          tally.end_hole_bound_mm.push_back(1e3 * u.BoundAt(end));
          const std::vector<io::HoleInWorld> seen = io::HolesOf(det.object, kind);
          std::vector<io::HoleSpec> sorted = kind.holes;
          std::sort(sorted.begin(), sorted.end(), [](const io::HoleSpec& a, const io::HoleSpec& b) {
            return a.local_x < b.local_x;
          });
          const std::vector<io::HoleInWorld> real = io::HolesOf(t, kind);
          for (std::size_t h = 0; h < real.size(); ++h) {
            const io::HoleInWorld* nearest = nullptr;
            for (const io::HoleInWorld& d : seen) {
              if (nearest == nullptr || (d.top - real[h].top).head<2>().norm() <
                                            (nearest->top - real[h].top).head<2>().norm())
                nearest = &d;
            }
            if (nearest == nullptr) continue;
            const double err = (nearest->top - real[h].top).head<2>().norm();
            tally.hole_ratio.push_back(err / u.BoundAt(sorted[h].local_x));
          }
        }
        std::vector<bool> matched(detected.objects.size(), false);
        for (const auto& m : cmp.matches) {
          const io::SceneObject& t = truth.objects[static_cast<std::size_t>(m.truth)];
          if (m.detected >= 0) matched[static_cast<std::size_t>(m.detected)] = true;
          if (m.detected < 0 || !m.kind_correct) {
            tally.failures.push_back({{"seed", seed},
                                      {"what", m.detected < 0 ? "missed" : "wrong kind"},
                                      {"id", t.id},
                                      {"kind", t.kind},
                                      {"position", {t.position.x(), t.position.y()}}});
          }
        }
        const bool failed = cmp.matched < cmp.truth_objects || cmp.kind_correct < cmp.matched ||
                            cmp.false_positives > 0 || cmp.hole_state_correct < cmp.holes;
        if (failed && !keep_failures.empty()) {
          const std::filesystem::path dir =
              std::filesystem::path(keep_failures) /
              (std::string(datasets::ToString(kinds[ki])) + "_" + std::to_string(seed));
          std::filesystem::create_directories(dir);
          io::WriteScene((dir / "truth.json").string(), truth);
          io::WriteScene((dir / "detected.json").string(), detected);
          io::ArtifactWriter w(dir / "frame", io::kFrameKind, true);
          io::WriteFrameFiles(w.PathFor(io::kFrameCameraFile).parent_path(), frame);
          w.Commit();
        }
        for (std::size_t d = 0; d < detected.objects.size(); ++d) {
          if (matched[d]) continue;
          const io::SceneObject& o = detected.objects[d];
          tally.failures.push_back({{"seed", seed},
                                    {"what", "false positive"},
                                    {"kind", o.kind},
                                    {"position", {o.position.x(), o.position.y()}}});
        }
        ++tally.scenes;
        tally.wall_ms.push_back(wall_ms);
        tally.cpu_ms.push_back(cpu_ms);
        tally.render_ms.push_back(1e3 * rs.total_time);
        tally.extract_ms.push_back(1e3 * ps.extract_time);
        tally.cluster_ms.push_back(1e3 * ps.cluster_time);
        tally.pose_ms.push_back(1e3 * ps.pose_time);
        for (const auto& d : details) {
          tally.icp_iterations.push_back(d.fit.iterations);
          (desc.catalogue.Get(d.object.kind).IsStand() ? tally.icp_stand_ms : tally.icp_part_ms)
              .push_back(1e3 * d.fit.time);
        }
        if (truth.objects.size() >= 10) {
          tally.wall_ms_10.push_back(wall_ms);
          tally.cpu_ms_10.push_back(cpu_ms);
        }
        progress.Update(++done);
      }
    }
    progress.Finish();
    Tally all;
    nlohmann::json table = {{"bench", "perception"},
                            {"scenes_per_kind", scenes},
                            {"first_seed", seed0},
                            {"fill_probability", fill},
                            {"generation_failures", generation_failures},
                            {"model_setup_ms", 1e3 * perceiver.setup_time()},
                            {"frames", frames},
                            {"kinds", nlohmann::json::object()}};
    for (const auto& [name, t] : per_kind) {
      table["kinds"][name] = t.ToJson();
      all.Merge(t);
    }
    table["all"] = all.ToJson();
    const nlohmann::json floors = {{"recall", ">= 0.995"},
                                   {"precision", ">= 0.995"},
                                   {"kind_correct", ">= 0.995"},
                                   {"fuse_error_mm", "median <= 1.0, p99 <= 3"},
                                   {"stand_error_mm", "median <= 1.0"},
                                   {"stand_yaw_error_deg", "median <= 1"},
                                   {"hole_error_mm", "median <= 1.5"},
                                   {"hole_state_correct", ">= 0.99"},
                                   {"perceive_10_objects_cpu_ms", "<= 150"}};
    table["floors"] = floors;
    io::WriteFileAtomic(out, table.dump(2) + "\n");

    std::cout << std::fixed << std::setprecision(4);
    std::cout
        << "kind          scenes  recall  precis  kind_ok  fuse_med  fuse_p99  stand_med  yaw_med  "
           "hole_med  holes_ok  cpu_ms_med  cpu_ms_p95\n";
    auto row = [](const std::string& name, const nlohmann::json& j) {
      std::cout << std::left << std::setw(13) << name << std::right << std::setw(7)
                << j["scenes"].get<int>() << std::setw(8) << j["recall"].get<double>()
                << std::setw(8) << j["precision"].get<double>() << std::setw(9)
                << j["kind_correct"].get<double>() << std::setw(10)
                << j["fuse_error_mm"]["median"].get<double>() << std::setw(10)
                << j["fuse_error_mm"]["p99"].get<double>() << std::setw(11)
                << j["stand_error_mm"]["median"].get<double>() << std::setw(9)
                << j["stand_yaw_error_deg"]["median"].get<double>() << std::setw(10)
                << j["hole_error_mm"]["median"].get<double>() << std::setw(10)
                << j["hole_state_correct"].get<double>() << std::setw(12)
                << j["perceive_cpu_ms"]["median"].get<double>() << std::setw(12)
                << j["perceive_cpu_ms"]["p95"].get<double>() << "\n";
    };
    for (const auto& [name, j] : table["kinds"].items()) row(name, j);
    row("all", table["all"]);
    if (table["all"].contains("perceive_10_objects_cpu_ms")) {
      std::cout << "10-object scenes: cpu ms " << table["all"]["perceive_10_objects_cpu_ms"].dump()
                << "\n";
    }
    for (const char* key :
         {"fuse_error_mm", "fuse_near_stand_error_mm", "stand_error_mm", "stand_yaw_error_deg",
          "hole_error_mm", "plane_sigma_mm", "perceive_cpu_ms_per_frame", "calibration"}) {
      std::cout << key << ": " << table["all"][key].dump() << "\n";
    }
    std::cout << "worst fuses:\n";
    for (const auto& w : table["all"]["worst_fuses"]) {
      if (w["error_mm"].get<double>() < 1.5) break;
      std::cout << "  " << w.dump() << "\n";
    }
    std::cout << "stage wall ms (median): " << table["all"]["stage_wall_ms_median"].dump() << "\n";
    std::cout << "model setup " << 1e3 * perceiver.setup_time() << " ms; scene generation failures "
              << generation_failures << "\nwrote " << out << "\n";
  } catch (const std::exception& e) {
    std::cerr << "bodyspace-bench-perception: error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
