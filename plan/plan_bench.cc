#include "plan/plan_bench.h"

#include <algorithm>
#include <chrono>
#include <limits>
#include <map>
#include <regex>
#include <set>
#include <sstream>

#include "io/atomic_file.h"
#include "io/cell.h"
#include "io/error.h"
#include "io/json_fields.h"
#include "io/json_flatten.h"
#include "io/manifest.h"
#include "plan/plan_bench_internal.h"

// `bodyspace bench plan`: the options, the run of the whole bench or of one shard, and the merge
// of shards. One layout is plan_bench_layout.cc's, the aggregates and files
// plan_bench_report.cc's.
namespace bodyspace::plan {
namespace bench {

// Doubles as results.json wrote them (shortest round-trip digits, so read back bit for bit);
// null stands for "none" (`none`).
double NumberOr(const io::JsonFields& f, const std::string& key, double none) {
  return f.raw().at(key).is_null() ? none : f.Number(key);
}

PlanBenchRun RunFromJson(const io::JsonFields& f) {
  PlanBenchRun r;
  r.kind = f.String("kind");
  r.seed = static_cast<unsigned>(f.Int("seed"));
  r.strategy = f.String("strategy");
  r.ran = f.Bool("ran");
  r.verified = f.Bool("verified");
  r.verdict = f.String("verdict");
  r.note = f.String("note");
  r.parts = f.Int("parts");
  r.inserted = f.Int("parts_inserted");
  r.completed = f.Int("assemblies_completed");
  r.waits = f.Int("waits");
  r.relocations = f.Int("relocations");
  r.makespan = f.Number("makespan_s");
  r.ratio = NumberOr(f, "makespan_over_optimal", 0.0);
  r.planning_time = f.Number("planning_time_s");
  r.min_clearance = f.Number("min_arm_clearance_m");
  const nlohmann::json& busy = f.raw().at("busy_share");
  if (!busy.is_array()) f.Fail("busy_share", "expected an array of numbers");
  for (const nlohmann::json& b : busy) {
    if (!b.is_number()) f.Fail("busy_share", "expected an array of numbers");
    r.busy_share.push_back(b.get<double>());
  }
  r.proven = f.Bool("proven_optimal");
  r.own_optimum = NumberOr(f, "own_optimum_s", 0.0);
  r.own_proven = f.Bool("own_optimum_proven");
  r.own_ratio = NumberOr(f, "makespan_over_own_optimum", 0.0);
  r.lookahead_kept = f.Bool("lookahead_kept");
  r.planned_makespan = f.Number("planned_makespan_s");
  r.planner_time = f.Number("planner_time_s");
  r.emitted = f.Bool("emitted");
  r.unsafe = f.Bool("unsafe");
  r.failed_grasps = f.Int("failed_grasps");
  r.failed_releases = f.Int("failed_releases");
  r.refused_parts = f.Int("refused_parts");
  r.refused_holes = f.Int("refused_holes");
  r.inserted_true = static_cast<int>(NumberOr(f, "inserted_planning_on_truth", -1));
  r.frames = f.Int("frames");
  r.perception_cpu = f.Number("perception_cpu_s");
  r.bounded = f.Int("objects_bounded");
  r.within_bound = f.Int("objects_within_bound");
  r.holes_bounded = f.Int("holes_bounded");
  r.holes_within_bound = f.Int("holes_within_bound");
  r.slowed_arm_arm = static_cast<int>(NumberOr(f, "slowed_2x_arm_arm_violations", -1));
  return r;
}

ShardRecord ReadShard(const std::filesystem::path& dir) {
  io::ReadAndVerifyArtifact(dir, "bench-plan");
  const std::string path = (dir / "results.json").string();
  const nlohmann::json j = io::ReadJsonFile(path);
  const io::JsonFields f(j, path);
  f.RequireFormat("bodyspace.bench-plan/1");
  ShardRecord s;
  if (!f.Has("shard")) f.Fail("shard", "missing: not a shard (run bench plan with --shard I/N)");
  const io::JsonFields shard = f.Child("shard");
  s.index = shard.Int("index");
  s.count = shard.Int("count");
  if (s.count < 1 || s.index < 1 || s.index > s.count)
    shard.Fail("index", "expected 1 <= index <= count");
  s.record.kinds = f.Strings("kinds");
  s.record.counts.perception_failures = f.Int("perception_failures");
  s.record.counts.unseen = f.Int("unseen_objects");
  s.record.counts.phantoms = f.Int("phantom_detections");
  s.record.wall_time = f.Number("wall_time_s");
  s.record.scaling = j.at("scaling");
  for (const io::JsonFields& r : f.Array("runs")) s.record.runs.push_back(RunFromJson(r));
  for (const auto& [key, value] : j.items()) {
    if (key != "format" && key != "shard" && key != "kinds" && key != "perception_failures" &&
        key != "unseen_objects" && key != "phantom_detections" && key != "wall_time_s" &&
        key != "scaling" && key != "runs" && key != "aggregates")
      s.record.setup[key] = value;
  }
  return s;
}

}  // namespace bench

namespace {

// What every shard of one bench shares and results.json records: a shard with other values is
// another bench.
nlohmann::json Setup(const PlanBenchOptions& o, bool neural, const std::string& learnt_seen) {
  return {{"code_version", io::CodeVersion()},
          {"seeds", o.seeds},
          {"first_seed", o.first_seed},
          {"neural", neural},
          {"exact_time_limit_s", o.exact.time_limit},
          {"learnt_reward", o.learnt_reward},
          {"learnt_reward_seen_layouts", learnt_seen},
          {"scenes", o.detected_scenes ? "detected" : "true"},
          {"detection_margin_m", o.detection_margin},
          {"frames", o.detected_scenes ? o.frames : 0},
          {"planners",
           {{"run_exact", o.run_exact},
            {"exact_max_parts", o.exact.max_parts},
            {"field_too", o.field_too},
            {"own_optimum", o.own_optimum},
            {"plan_true_too", o.plan_true_too},
            {"hand_over", ToString(o.neural.planner.hand_over)},
            {"engineered_kinematics", ToString(o.engineered.planner.cell.kinematics)},
            {"scaling_fuses", o.scaling_fuses},
            {"scaling_seeds", o.scaling_seeds}}}};
}

// A shard's results.json: its runs and the setup, no aggregates (they need every layout).
void WriteShard(const bench::BenchRecord& record, int index, int count,
                io::ArtifactWriter* writer) {
  nlohmann::json runs = nlohmann::json::array();
  for (const PlanBenchRun& r : record.runs) runs.push_back(r.ToJson());
  nlohmann::json results = record.setup;
  results["format"] = "bodyspace.bench-plan/1";
  results["shard"] = {{"index", index}, {"count", count}};
  results["kinds"] = record.kinds;
  results["perception_failures"] = record.counts.perception_failures;
  results["unseen_objects"] = record.counts.unseen;
  results["phantom_detections"] = record.counts.phantoms;
  results["wall_time_s"] = record.wall_time;
  results["scaling"] = record.scaling;
  results["runs"] = runs;
  io::WriteFileAtomic(writer->PathFor("results.json"), results.dump(2) + "\n");
}

double SecondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace

bool PlanBenchOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& what) {
    if (error != nullptr) *error = what;
    return false;
  };
  if (kinds.empty()) return fail("kinds: at least one layout kind");
  for (datasets::LayoutKind k : kinds) {
    if (k == datasets::LayoutKind::kRandom)
      return fail("kinds: 'random' needs counts; not benched");
  }
  if (seeds < 1) return fail("seeds: must be >= 1, got " + std::to_string(seeds));
  if (frames < 1 || frames > 30) return fail("frames: must be in 1..30");
  for (int f : scaling_fuses) {
    if (f < 1 || f > 64)
      return fail("scaling_fuses: each must be in 1..64, got " + std::to_string(f));
  }
  if (scaling_seeds < 1) return fail("scaling_seeds: must be >= 1");
  if (!(detection_margin >= 0.0 && detection_margin <= 0.05))
    return fail("detection_margin: must be in [0, 0.05] m");
  if (out_dir.empty()) return fail("out_dir: an output directory is required");
  if (shard_count < 1) return fail("shard_count: must be >= 1");
  if (shard_index < 0 || shard_index > shard_count)
    return fail("shard_index: must be in 1.." + std::to_string(shard_count) + " (0: no shards)");
  if (learnt_reward && models_dir.empty())
    return fail("learnt_reward: needs models_dir (the learnt fields are MODELS_DIR/<arm>/reward)");
  std::string nested;
  if (!neural.IsValid(&nested)) return fail("neural." + nested);
  if (!engineered.IsValid(&nested)) return fail("engineered." + nested);
  if (!exact.IsValid(&nested)) return fail("exact." + nested);
  return true;
}

bool PlanBenchMergeOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& what) {
    if (error != nullptr) *error = what;
    return false;
  };
  if (shard_dirs.empty()) return fail("shards: at least one shard directory");
  if (out_dir.empty()) return fail("out_dir: an output directory is required");
  return true;
}

nlohmann::json PlanBenchRun::ToJson() const {
  return {
      {"kind", kind},
      {"seed", seed},
      {"strategy", strategy},
      {"ran", ran},
      {"verified", verified},
      {"verdict", verdict},
      {"note", note},
      {"parts", parts},
      {"parts_inserted", inserted},
      {"assemblies_completed", completed},
      {"waits", waits},
      {"relocations", relocations},
      {"makespan_s", makespan},
      {"makespan_over_optimal", ratio > 0.0 ? nlohmann::json(ratio) : nlohmann::json(nullptr)},
      {"planning_time_s", planning_time},
      {"min_arm_clearance_m", min_clearance},
      {"busy_share", busy_share},
      {"proven_optimal", proven},
      {"own_optimum_s", own_optimum > 0.0 ? nlohmann::json(own_optimum) : nlohmann::json()},
      {"own_optimum_proven", own_proven},
      {"makespan_over_own_optimum", own_ratio > 0.0 ? nlohmann::json(own_ratio) : nlohmann::json()},
      {"lookahead_kept", lookahead_kept},
      {"planned_makespan_s", planned_makespan},
      {"planner_time_s", planner_time},
      {"emitted", emitted},
      {"unsafe", unsafe},
      {"failed_grasps", failed_grasps},
      {"failed_releases", failed_releases},
      {"refused_parts", refused_parts},
      {"refused_holes", refused_holes},
      {"inserted_planning_on_truth",
       inserted_true >= 0 ? nlohmann::json(inserted_true) : nlohmann::json(nullptr)},
      {"frames", frames},
      {"perception_cpu_s", perception_cpu},
      {"objects_bounded", bounded},
      {"objects_within_bound", within_bound},
      {"holes_bounded", holes_bounded},
      {"holes_within_bound", holes_within_bound},
      {"slowed_2x_arm_arm_violations",
       slowed_arm_arm >= 0 ? nlohmann::json(slowed_arm_arm) : nlohmann::json(nullptr)}};
}

PlanBenchSummary RunPlanBench(const PlanBenchOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  PlanBenchSummary summary;
  std::string error;
  if (!options.IsValid(&error)) {
    summary.status = PlanBenchStatus::kInvalidOptions;
    summary.message = error;
    return summary;
  }
  const std::string cell_path =
      options.cell_path.empty() ? io::ReferenceCellPath() : options.cell_path;
  const hw::Cell cell = hw::Cell::Load(cell_path);
  const bool neural = !options.models_dir.empty();
  const std::vector<ArmModels> models =
      neural ? LoadArmModels(cell, options.models_dir) : std::vector<ArmModels>{};
  std::unique_ptr<PlanningSpace> space;
  if (neural) space = std::make_unique<PlanningSpace>(cell, models);
  // The same body models and maps with the learnt fields (read once, not the models again).
  // Layouts the fields were learnt on are not unseen: say so.
  std::vector<ArmModels> learnt_models;
  std::unique_ptr<PlanningSpace> learnt_space;
  std::string learnt_seen;
  if (options.learnt_reward) {
    const unsigned last = options.first_seed + static_cast<unsigned>(options.seeds) - 1;
    learnt_models = models;
    for (ArmModels& m : learnt_models) {
      io::Manifest manifest;
      m.reward = LoadLearntReward(m.arm, std::filesystem::path(options.models_dir) / m.arm, m.map,
                                  &manifest);
      const nlohmann::json seeds = manifest.metrics.is_object()
                                       ? manifest.metrics.value("layout_seeds", nlohmann::json())
                                       : nlohmann::json();
      if (!seeds.is_array() || seeds.size() != 2) continue;
      const auto lo = seeds[0].get<unsigned>(), hi = seeds[1].get<unsigned>();
      if (lo <= last && options.first_seed <= hi) {
        learnt_seen = m.arm + "'s field was learnt on layout seeds " + std::to_string(lo) + "-" +
                      std::to_string(hi) + ", which overlap the bench's";
      }
    }
    learnt_space = std::make_unique<PlanningSpace>(cell, learnt_models);
  }

  io::ArtifactWriter writer(options.out_dir, "bench-plan", options.overwrite);

  std::unique_ptr<perception::Perceiver> perceiver;
  if (options.detected_scenes) {
    perceiver = std::make_unique<perception::Perceiver>(cell.description(),
                                                        perception::PerceptionOptions{});
  }
  VerifiedPlanningOptions neural_options = options.neural;
  neural_options.planner.own_optimum = options.own_optimum;
  bench::BenchContext context;
  context.options = &options;
  context.cell = &cell;
  context.space = space.get();
  context.learnt_space = learnt_space.get();
  context.perceiver = perceiver.get();
  context.neural_options = neural_options;
  context.field_options = options.neural;
  context.field_options.planner.assignment = AssemblyPlannerOptions::Assignment::kRewardField;
  context.engineered_options = options.engineered;

  bench::BenchRecord record;
  record.setup = Setup(options, neural, learnt_seen);
  for (datasets::LayoutKind kind : options.kinds) record.kinds.push_back(datasets::ToString(kind));
  // This shard's layouts, dealt round the shards in the whole run's order.
  const bool sharded = options.shard_index > 0;
  std::vector<std::pair<datasets::LayoutKind, unsigned>> layouts;
  int layout = 0;
  for (datasets::LayoutKind kind : options.kinds) {
    for (int k = 0; k < options.seeds; ++k, ++layout) {
      if (sharded && layout % options.shard_count != options.shard_index - 1) continue;
      layouts.emplace_back(kind, options.first_seed + static_cast<unsigned>(k));
    }
  }
  io::Progress progress(sharded ? "bench plan shard " + std::to_string(options.shard_index) + "/" +
                                      std::to_string(options.shard_count)
                                : std::string("bench plan"),
                        static_cast<std::int64_t>(layouts.size()));
  int done = 0;
  for (const auto& [kind, seed] : layouts) {
    const std::vector<PlanBenchRun> runs = bench::BenchLayout(context, kind, seed, &record.counts);
    record.runs.insert(record.runs.end(), runs.begin(), runs.end());
    ++done;
    progress.Update(done, std::string(datasets::ToString(kind)) + " seed " + std::to_string(seed));
  }
  progress.Finish();
  if (!sharded || options.shard_index == 1) {
    record.scaling = bench::ScalingRows(context, &progress, done);
  }
  record.wall_time = SecondsSince(start);

  if (sharded) {
    WriteShard(record, options.shard_index, options.shard_count, &writer);
    summary.runs = record.runs;
    summary.scaling = record.scaling;
    summary.wall_time = record.wall_time;
    summary.message = "shard " + std::to_string(options.shard_index) + " of " +
                      std::to_string(options.shard_count) + ", " + std::to_string(layouts.size()) +
                      " layouts (bodyspace bench merge combines the shards)";
  } else {
    bench::WriteResults(record, options.figures, &writer, &summary);
  }
  summary.status = PlanBenchStatus::kSuccess;
  writer.AddInput("cell", cell_path);
  // What the neural rows planned with, so the store's lineage reaches the training runs.
  for (const hw::Arm& arm : cell.arms()) {
    if (!neural) break;
    for (const char* part : {"body", "space", "calibration", "correction", "reward"}) {
      const std::filesystem::path dir =
          std::filesystem::path(options.models_dir) / arm.name() / part;
      if (std::string(part) == "reward" && !options.learnt_reward) continue;
      if (std::filesystem::exists(dir / io::kManifestFileName))
        writer.AddInput(arm.name() + "/" + part, dir);
    }
  }
  writer.manifest().metrics = {{"runs", summary.runs.size()}, {"wall_time_s", summary.wall_time}};
  if (sharded) {
    writer.manifest().metrics["shard"] = {{"index", options.shard_index},
                                          {"count", options.shard_count}};
  }
  writer.Commit();
  return summary;
}

PlanBenchSummary MergePlanBench(const PlanBenchMergeOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  PlanBenchSummary summary;
  auto fail = [&](const std::string& why) {
    summary.status = PlanBenchStatus::kInvalidOptions;
    summary.message = why;
    return summary;
  };
  std::string error;
  if (!options.IsValid(&error)) return fail(error);
  std::vector<bench::ShardRecord> shards;
  std::vector<io::Manifest> manifests;
  for (const std::string& dir : options.shard_dirs) {
    manifests.push_back(io::ReadAndVerifyArtifact(dir, "bench-plan"));
    shards.push_back(bench::ReadShard(dir));
  }
  const int count = shards[0].count;
  if (static_cast<int>(shards.size()) != count) {
    return fail("the shards are " + std::to_string(count) + " of one bench, " +
                std::to_string(shards.size()) + " given");
  }
  std::vector<std::string> by_index(count);
  for (std::size_t s = 0; s < shards.size(); ++s) {
    const bench::ShardRecord& shard = shards[s];
    const std::string& dir = options.shard_dirs[s];
    if (shard.count != count) {
      return fail(dir + " is shard " + std::to_string(shard.index) + " of " +
                  std::to_string(shard.count) + ", not of " + std::to_string(count));
    }
    if (!by_index[shard.index - 1].empty()) {
      return fail(dir + " and " + by_index[shard.index - 1] + " are both shard " +
                  std::to_string(shard.index));
    }
    by_index[shard.index - 1] = dir;
    if (shard.record.setup != shards[0].record.setup ||
        shard.record.kinds != shards[0].record.kinds) {
      nlohmann::json mine = shard.record.setup, first = shards[0].record.setup;
      mine["kinds"] = shard.record.kinds;
      first["kinds"] = shards[0].record.kinds;
      const std::vector<std::string> diff = CompareBenchResults(mine, first);
      return fail(dir + " is a shard of another bench than " + options.shard_dirs[0] + " (" +
                  (diff.empty() ? std::string("its timing setup differs") : diff.front()) + ")");
    }
    auto same_inputs = [](const io::Manifest& a, const io::Manifest& b) {
      if (a.inputs.size() != b.inputs.size()) return false;
      for (std::size_t i = 0; i < a.inputs.size(); ++i) {
        if (a.inputs[i].role != b.inputs[i].role || a.inputs[i].sha256 != b.inputs[i].sha256)
          return false;
      }
      return true;
    };
    if (!same_inputs(manifests[s], manifests[0])) {
      return fail(dir + " was made from other inputs (cell or models) than " +
                  options.shard_dirs[0]);
    }
  }
  // The runs layout by layout in the whole run's order: kind by kind, seed by seed.
  bench::BenchRecord record;
  record.setup = shards[0].record.setup;
  record.kinds = shards[0].record.kinds;
  std::map<std::pair<std::size_t, unsigned>, std::vector<PlanBenchRun>> layouts;
  for (const bench::ShardRecord& shard : shards) {
    record.counts.perception_failures += shard.record.counts.perception_failures;
    record.counts.unseen += shard.record.counts.unseen;
    record.counts.phantoms += shard.record.counts.phantoms;
    record.wall_time += shard.record.wall_time;
    if (shard.index == 1) record.scaling = shard.record.scaling;
    std::set<std::pair<std::size_t, unsigned>> mine;
    for (const PlanBenchRun& r : shard.record.runs) {
      const auto kind = std::find(record.kinds.begin(), record.kinds.end(), r.kind);
      if (kind == record.kinds.end())
        return fail("a run of kind " + r.kind + " the bench does not have");
      const std::pair<std::size_t, unsigned> key(kind - record.kinds.begin(), r.seed);
      if (layouts.count(key) && !mine.count(key)) {
        return fail(r.kind + " seed " + std::to_string(r.seed) + " is in two shards");
      }
      mine.insert(key);
      layouts[key].push_back(r);
    }
  }
  const std::size_t expected = record.kinds.size() * record.setup.value("seeds", 0u);
  if (layouts.size() != expected) {
    return fail("the shards hold " + std::to_string(layouts.size()) + " layouts, the bench " +
                std::to_string(expected));
  }
  for (const auto& [key, runs] : layouts)
    record.runs.insert(record.runs.end(), runs.begin(), runs.end());

  io::ArtifactWriter writer(options.out_dir, "bench-plan", options.overwrite);
  bench::WriteResults(record, options.figures, &writer, &summary);
  for (int i = 0; i < count; ++i) {
    writer.AddInput("shard-" + std::to_string(i + 1) + "-of-" + std::to_string(count), by_index[i]);
  }
  summary.status = PlanBenchStatus::kSuccess;
  summary.message = "merged " + std::to_string(count) + " shards in " +
                    bench::Fixed(SecondsSince(start), 1) + " s";
  writer.manifest().metrics = {
      {"runs", summary.runs.size()}, {"wall_time_s", summary.wall_time}, {"shards", count}};
  writer.Commit();
  return summary;
}

std::vector<std::string> CompareBenchResults(const nlohmann::json& a, const nlohmann::json& b) {
  // Timings, and what follows from a timing (a floor on perception CPU time).
  static const std::set<std::string> kTiming = {"wall_time_s",
                                                "planning_time_s",
                                                "planner_time_s",
                                                "perception_cpu_s",
                                                "planning_time_median_s",
                                                "planning_time_max_s",
                                                "planner_time_median_s",
                                                "planner_time_max_s",
                                                "field_planning_time_median_s",
                                                "perception_cpu_ms_per_frame_median",
                                                "perception_cpu_ms_per_frame_max",
                                                "perception_150ms_cpu_per_frame"};
  // Timings inside texts: the exact reference's search time in its note, the simulator's own
  // run time in its verdict.
  static const std::regex kSearchTime(" nodes in [-+.0-9e]+ s");
  static const std::regex kSimTime(" samples, [-+.0-9e]+ ms\\)");
  auto flat = [](const nlohmann::json& j) {
    std::map<std::string, std::string> out;
    for (const auto& [key, leaf] :
         io::FlattenJson(j, "", std::numeric_limits<std::size_t>::max())) {
      const std::size_t dot = key.find_last_of('.');
      std::string last = dot == std::string::npos ? key : key.substr(dot + 1);
      if (kTiming.count(last.substr(0, last.find('[')))) continue;
      std::string text = leaf.dump();
      if (leaf.is_string()) {
        text = std::regex_replace(text, kSearchTime, " nodes in - s");
        text = std::regex_replace(text, kSimTime, " samples, - ms)");
      }
      out[key] = text;
    }
    return out;
  };
  const std::map<std::string, std::string> fa = flat(a), fb = flat(b);
  std::vector<std::string> differences;
  for (const auto& [key, va] : fa) {
    const auto it = fb.find(key);
    if (it == fb.end()) {
      differences.push_back(key + ": " + va + " vs (none)");
    } else if (it->second != va) {
      differences.push_back(key + ": " + va + " vs " + it->second);
    }
  }
  for (const auto& [key, vb] : fb) {
    if (!fa.count(key)) differences.push_back(key + ": (none) vs " + vb);
  }
  return differences;
}

}  // namespace bodyspace::plan
