#include "plan/plan_bench.h"

#include <time.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iomanip>
#include <limits>
#include <map>
#include <sstream>

#include "hw/interlock.h"
#include "hw/render.h"
#include "hw/render_stage.h"
#include "hw/scene_matching.h"
#include "hw/sim.h"
#include "io/atomic_file.h"
#include "io/error.h"
#include "io/manifest.h"
#include "io/plot.h"
#include "io/progress.h"
#include "io/statistics.h"
#include "perception/perceive.h"
#include "plan/arm_models.h"
#include "plan/uncertainty_screen.h"

namespace bodyspace::plan {
namespace {

using io::Median;
using io::Quantile;

double ThreadCpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

// The simulator's numbers of an accepted (or rejected) program.
void FromSimulation(const hw::SimulationSummary& sim, PlanBenchRun* r) {
  const io::SimReport& report = sim.report;
  r->verdict = sim.BriefReport();
  r->inserted = report.parts_inserted;
  r->completed = report.assemblies_completed;
  r->makespan = report.makespan;
  r->min_clearance = report.min_arm_clearance.measured ? report.min_arm_clearance.distance : 0.0;
  r->failed_grasps = 0;
  r->failed_releases = 0;
  for (const io::SimViolation& v : report.violations) {
    r->failed_grasps += v.kind == io::ViolationKind::kGrasp;
    r->failed_releases += v.kind == io::ViolationKind::kRelease;
  }
  r->busy_share.clear();
  for (const io::SimArmRecord& a : report.arms) {
    r->busy_share.push_back(report.makespan > 0.0 ? a.busy / report.makespan : 0.0);
  }
}

void FromPlan(const VerifiedPlan& v, PlanBenchRun* r) {
  r->ran = true;
  r->verified = v.verified;
  r->waits = v.plan.waits;
  r->relocations = v.plan.relocations;
  r->planning_time = v.total_time;
  r->emitted = v.verified;
  r->refused_parts = static_cast<int>(v.refused_parts.size());
  r->refused_holes = static_cast<int>(v.refused_holes.size());
  if (v.verified) {
    FromSimulation(v.verification, r);
  } else {
    r->verdict = v.plan.message;
  }
}

std::string Fixed(double x, int digits = 2) {
  if (!std::isfinite(x)) return "-";
  std::ostringstream s;
  s << std::fixed << std::setprecision(digits) << x;
  return s.str();
}

// A share as "99.2 %", "-" when there is none.
std::string Percent(const nlohmann::json& share) {
  return share.is_number() ? Fixed(100.0 * share.get<double>(), 1) + " %" : std::string("-");
}

// A box plot: per group the box from the first to the third quartile, the median, whiskers to
// the extremes.
void BoxPlot(const std::vector<std::string>& labels, const std::vector<std::vector<double>>& groups,
             const io::FigureOptions& options, const std::string& path,
             std::optional<double> reference = std::nullopt) {
  io::Figure f(options);
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const auto& g : groups) {
    for (double v : g) lo = std::min(lo, v), hi = std::max(hi, v);
  }
  if (!std::isfinite(lo)) lo = 0.0, hi = 1.0;
  if (reference) lo = std::min(lo, *reference), hi = std::max(hi, *reference);
  const double pad = 0.08 * std::max(hi - lo, 1e-3);
  f.SetXRange(-0.5, static_cast<double>(groups.size()) - 0.5);
  f.SetYRange(lo - pad, hi + pad);
  for (std::size_t i = 0; i < groups.size(); ++i) {
    const io::Color c = io::PaletteColor(static_cast<int>(i));
    const double x = static_cast<double>(i);
    if (!groups[i].empty()) {
      const double q1 = Quantile(groups[i], 0.25), q2 = Quantile(groups[i], 0.5),
                   q3 = Quantile(groups[i], 0.75);
      const double mn = Quantile(groups[i], 0.0), mx = Quantile(groups[i], 1.0);
      f.AddRect(x - 0.25, q1, x + 0.25, std::max(q3, q1 + 1e-6), c, labels[i]);
      f.AddSegment(x - 0.25, q2, x + 0.25, q2, {0, 0, 0}, 3);
      f.AddSegment(x, mn, x, q1, {0, 0, 0}, 1);
      f.AddSegment(x, q3, x, mx, {0, 0, 0}, 1);
      f.AddSegment(x - 0.1, mn, x + 0.1, mn, {0, 0, 0}, 1);
      f.AddSegment(x - 0.1, mx, x + 0.1, mx, {0, 0, 0}, 1);
    }
    f.AddText(x - 0.3, lo - 0.6 * pad, labels[i] + " (" + std::to_string(groups[i].size()) + ")");
  }
  if (reference) f.AddHorizontalLine(*reference, {120, 120, 120}, "optimal");
  f.SavePng(path);
}

// Every strategy a bench may run, in the tables' order; "learnt" only with learnt_reward.
const char* kStrategies[] = {"neural", "field", "learnt", "engineered", "exact"};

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
  if (learnt_reward && models_dir.empty())
    return fail("learnt_reward: needs models_dir (the learnt fields are MODELS_DIR/<arm>/reward)");
  std::string nested;
  if (!neural.IsValid(&nested)) return fail("neural." + nested);
  if (!engineered.IsValid(&nested)) return fail("engineered." + nested);
  if (!exact.IsValid(&nested)) return fail("exact." + nested);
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

std::string PlanBenchSummary::BriefReport() const {
  std::ostringstream s;
  s.precision(3);
  s << "bench plan: " << runs.size() << " runs in " << wall_time << " s";
  if (!message.empty()) s << "; " << message;
  return s.str();
}

std::string PlanBenchSummary::FullReport() const {
  std::ostringstream s;
  for (const auto& [kind, per] : aggregates.items()) {
    s << "\n### " << kind << "\n\n";
    s << "| planner | completed / possible | inserted | makespan (s, median) | makespan / optimal "
         "(median) | waits (median) | relocations | busy share per arm (median) | min clearance "
         "(mm) | planning time (s, median) | verdict | unsafe (failed grasps / releases) | "
         "refused parts / holes | "
         "inserted vs on the truth | frames | perception CPU per frame (ms, median / max) | "
         "within the stated 99 % bound (objects / holes) |\n";
    s << "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
    for (const char* name : kStrategies) {
      if (!per.contains(name)) continue;
      const nlohmann::json& a = per[name];
      std::string busy;
      for (const auto& b : a["busy_share_median"]) {
        busy += (busy.empty() ? "" : " / ") + Fixed(b.get<double>());
      }
      s << "| " << name << " | " << a["completed"].get<int>() << " / " << a["possible"].get<int>()
        << " | " << a["inserted"].get<int>() << " | " << Fixed(a["makespan_median_s"].get<double>())
        << " | " << Fixed(a["ratio_median"].get<double>(), 3) << " (" << a["ratio_count"].get<int>()
        << ") | " << Fixed(a["waits_median"].get<double>(), 1) << " | "
        << a["relocations"].get<int>() << " | " << (busy.empty() ? "-" : busy) << " | "
        << Fixed(a["min_clearance_m"].get<double>() * 1e3, 1) << " | "
        << Fixed(a["planning_time_median_s"].get<double>(), 3) << " | " << a["verified"].get<int>()
        << "/" << a["runs"].get<int>() << " passed | " << a["unsafe"].get<int>() << " ("
        << a["failed_grasps"].get<int>() << " / " << a["failed_releases"].get<int>() << ") | "
        << a["refused_parts"].get<int>() << " / " << a["refused_holes"].get<int>() << " | "
        << (a.contains("inserted_planning_on_truth")
                ? std::to_string(a["inserted"].get<int>()) + " / " +
                      std::to_string(a["inserted_planning_on_truth"].get<int>()) + " (" +
                      Fixed(100.0 * a["inserted_over_truth"].get<double>(), 1) + " %)"
                : std::string("-"))
        << " | " << a["frames_max"].get<int>() << " | "
        << Fixed(a["perception_cpu_ms_per_frame_median"].get<double>(), 0) << " / "
        << Fixed(a["perception_cpu_ms_per_frame_max"].get<double>(), 0) << " | "
        << Percent(a["objects_within_stated_bound"]) << " / "
        << Percent(a["holes_within_stated_bound"]) << " |\n";
    }
    if (per.contains("floors")) {
      if (per.contains("neural") && per["neural"].contains("seeds_comparable_with_engineered")) {
        const nlohmann::json& n = per["neural"];
        s << "\nNeural completes fewer stands than engineered on "
          << n["seeds_completing_fewer_than_engineered"].get<int>()
          << " seeds and fewer than exact on " << n["seeds_completing_fewer_than_exact"].get<int>()
          << "; on the " << n["seeds_comparable_with_engineered"].get<int>()
          << " seeds where both did as much, median makespan neural "
          << Fixed(n["makespan_median_on_comparable_s"].get<double>()) << " s vs engineered "
          << Fixed(per["engineered"]["makespan_median_on_comparable_s"].get<double>()) << " s.\n";
      }
      if (per.contains("learnt") && per["learnt"].contains("makespan_over_default_median")) {
        const nlohmann::json& l = per["learnt"];
        s << "\nLearnt reward field vs default: median makespan "
          << Fixed(l["makespan_median_s"].get<double>()) << " s vs "
          << Fixed(
                 per[per.contains("field") ? "field" : "neural"]["makespan_median_s"].get<double>())
          << " s (ratio of medians "
          << Fixed(l["makespan_median_over_default_median"].get<double>(), 3)
          << ", median of per-layout ratios "
          << Fixed(l["makespan_over_default_median"].get<double>(), 3) << "); fewer stands on "
          << l["seeds_completing_fewer_than_default"].get<int>() << " layouts.\n";
      }
      if (per.contains("field") && per["neural"].contains("makespan_median_over_field_median")) {
        const nlohmann::json& n = per["neural"];
        s << "\nLook-ahead vs the reward field's assignment: median makespan "
          << Fixed(n["makespan_median_s"].get<double>()) << " s vs "
          << Fixed(per["field"]["makespan_median_s"].get<double>()) << " s (ratio of medians "
          << Fixed(n["makespan_median_over_field_median"].get<double>(), 3)
          << ", median of per-layout ratios "
          << Fixed(n["makespan_over_field_median"].get<double>(), 3) << "); fewer stands on "
          << n["seeds_completing_fewer_than_field"].get<int>()
          << " layouts; the look-ahead's plan kept on " << n["lookahead_kept"].get<int>()
          << ". Makespan / own optimum (the model's): median "
          << Fixed(n["own_ratio_median"].get<double>(), 3) << ", p90 "
          << Fixed(n["own_ratio_p90"].get<double>(), 3) << " over "
          << n["own_ratio_count"].get<int>() << " layouts, " << n["own_optima_proven"].get<int>()
          << " optima proven.\n";
      }
      s << "\nFloors: ";
      for (const auto& [floor, ok] : per["floors"].items()) {
        s << floor << " " << (ok.is_null() ? "n/a" : ok.get<bool>() ? "met" : "MISSED") << "; ";
      }
      s << "\n";
    }
  }
  return s.str();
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
  VerifiedPlanningOptions field_options = options.neural;
  field_options.planner.assignment = AssemblyPlannerOptions::Assignment::kRewardField;
  EngineeredVerifiedOptions engineered_options = options.engineered;

  int perception_failures = 0, unseen = 0, phantoms = 0;

  const int total = static_cast<int>(options.kinds.size()) * options.seeds;
  io::Progress progress("bench plan", total);
  int done = 0;
  for (datasets::LayoutKind kind : options.kinds) {
    for (int k = 0; k < options.seeds; ++k) {
      const unsigned seed = options.first_seed + static_cast<unsigned>(k);
      datasets::SceneOptions so;
      so.kind = kind;
      so.seed = seed;
      io::Scene truth;
      datasets::SceneSummary layout = datasets::GenerateScene(cell, so, &truth);
      PlanBenchRun base;
      base.kind = datasets::ToString(kind);
      base.seed = seed;
      if (layout.success) {
        for (const io::SceneObject& o : truth.objects)
          base.parts += !cell.catalogue().Get(o.kind).IsStand();
      }
      // What the planners see, and the true layout under the names they use.
      io::Scene seen = truth, judged = truth;
      std::string seen_note;
      if (layout.success && perceiver) {
        hw::RenderOptions render;
        render.noise = hw::DepthNoise::kKinect;
        render.seed = seed;
        io::Frame frame;
        hw::RenderSummary rs =
            hw::RenderScene(render, hw::SceneMeshOptions{}, cell.description(), truth, {}, &frame);
        // Further frames of the same view, each with its own noise (as `render --frames`).
        for (int f = 2; f <= options.frames && rs.IsSuccess(); ++f) {
          hw::RenderOptions more = render;
          more.seed = hw::FrameSeed(seed, f);
          io::Frame next;
          rs = hw::RenderScene(more, hw::SceneMeshOptions{}, cell.description(), truth, {}, &next);
          frame.more_depths.push_back(next.depth);
        }
        perception::PerceptionSummary ps;
        if (rs.IsSuccess()) {
          seen = io::Scene{};
          const double cpu0 = ThreadCpuSeconds();
          try {
            ps = perceiver->Run(perception::FramePoints(frame), &seen);
          } catch (const Error& e) {
            ps.message = e.what();
          }
          base.perception_cpu = ThreadCpuSeconds() - cpu0;
          base.frames = frame.frames();
        }
        if (!rs.IsSuccess() || !ps.IsSuccess()) {
          ++perception_failures;
          layout.success = false;
          layout.message = "perception: " + (rs.IsSuccess() ? ps.BriefReport() : rs.BriefReport());
        } else {
          const hw::SceneMatch match = hw::MatchToPlannedScene(truth, seen, cell.catalogue());
          judged = match.truth_as_planned;
          // The stated bounds against the truth: the object's centre (and a stand's yaw), and
          // every hole of a stand at its offset.
          for (const io::SceneObject& d : seen.objects) {
            const io::SceneObject* t = judged.Find(d.id);
            if (t == nullptr || !d.uncertainty) continue;
            const io::ObjectKind& k = cell.catalogue().Get(d.kind);
            const io::PoseUncertainty& u = *d.uncertainty;
            ++base.bounded;
            double yaw_error = std::fmod(std::abs(d.yaw - t->yaw), M_PI);
            yaw_error = std::min(yaw_error, M_PI - yaw_error);
            base.within_bound += (d.position - t->position).head<2>().norm() <= u.bound_xy &&
                                 (!k.IsStand() || yaw_error <= u.bound_yaw);
            if (!k.IsStand()) continue;
            std::vector<io::HoleSpec> sorted = k.holes;
            std::sort(
                sorted.begin(), sorted.end(),
                [](const io::HoleSpec& a, const io::HoleSpec& b) { return a.local_x < b.local_x; });
            const std::vector<io::HoleInWorld> seen_holes = io::HolesOf(d, k);
            const std::vector<io::HoleInWorld> true_holes = io::HolesOf(*t, k);
            for (std::size_t h = 0; h < seen_holes.size(); ++h) {
              double err = std::numeric_limits<double>::infinity();
              for (const io::HoleInWorld& th : true_holes)
                err = std::min(err, (th.top - seen_holes[h].top).head<2>().norm());
              ++base.holes_bounded;
              base.holes_within_bound += err <= u.BoundAt(sorted[h].local_x);
            }
          }
          unseen += static_cast<int>(match.unseen.size());
          phantoms += static_cast<int>(match.phantoms.size());
          std::ostringstream n;
          n << "detected " << seen.objects.size() << " of " << truth.objects.size() << " objects";
          if (!match.unseen.empty()) n << ", " << match.unseen.size() << " unseen";
          if (!match.phantoms.empty()) n << ", " << match.phantoms.size() << " phantom";
          seen_note = n.str() + "; ";
        }
      }
      // The simulator's last word, on the true layout.
      hw::SimOptions judge = options.engineered.sim;
      if (perceiver) judge.check_scene_digest = false;  // the program is for the detected scene
      auto judge_program = [&](const io::Program& program, PlanBenchRun* r) {
        const hw::SimulationSummary sim = hw::Simulate(cell, judged, program, judge);
        r->verified = sim.ok();
        FromSimulation(sim, r);
        // An accepted program must stay clear of the other arm when either arm runs twice
        // slower than planned (its interlocks, not its timing, keep the arms apart).
        if (r->verified) {
          r->slowed_arm_arm =
              hw::SimulateSlowedArms(cell, judged, program, 2.0, judge).arm_arm_violations;
        }
      };
      std::vector<PlanBenchRun> runs;
      for (const char* name : kStrategies) {
        if (std::string(name) == "learnt" && !options.learnt_reward) continue;
        if (std::string(name) == "field" && !options.field_too) continue;
        PlanBenchRun r = base;
        r.strategy = name;
        if (!layout.success) {
          r.note = "no layout: " + layout.message;
          runs.push_back(r);
          continue;
        }
        const std::string strategy = name;
        if (strategy == "neural" || strategy == "field" || strategy == "learnt" ||
            strategy == "engineered") {
          if ((strategy == "neural" || strategy == "field") && !neural) {
            r.note = "no models given";
          } else {
            // Verification on a detected scene allows for each object's pose bound; the final
            // judgement on the true layout does not.
            VerifiedPlanningOptions on_seen = strategy == "field" ? field_options : neural_options;
            // A learnt field is judged where it decides: in the paper's assignment.
            VerifiedPlanningOptions field_on_seen = field_options;
            SetDetectionMargins(cell.catalogue(), seen, options.detection_margin,
                                &field_on_seen.sim);
            EngineeredVerifiedOptions engineered_on_seen = engineered_options;
            SetDetectionMargins(cell.catalogue(), seen, options.detection_margin, &on_seen.sim);
            SetDetectionMargins(cell.catalogue(), seen, options.detection_margin,
                                &engineered_on_seen.sim);
            const VerifiedPlan v =
                strategy == "neural" || strategy == "field" ? PlanAndVerify(*space, seen, on_seen)
                : strategy == "learnt" ? PlanAndVerify(*learnt_space, seen, field_on_seen)
                                       : PlanAndVerifyEngineered(cell, seen, engineered_on_seen);
            FromPlan(v, &r);
            const AssignmentReport& assigned = v.plan.assignment;
            r.lookahead_kept = assigned.kept_lookahead;
            r.planned_makespan = v.plan.makespan_before_interlocks;
            r.planner_time = v.plan.planning_time;
            if (assigned.optimum == OwnOptimumStatus::kOptimal ||
                assigned.optimum == OwnOptimumStatus::kTimeout) {
              r.own_optimum = assigned.optimum_makespan;
              r.own_proven = assigned.optimum == OwnOptimumStatus::kOptimal;
              // The search's time is the reference's, not the planner's.
              r.planning_time -= assigned.optimum_time;
              r.planner_time -= assigned.optimum_time;
            }
            // Verified on what the planner believes (the detected scene, the arms' belief);
            // judged on the true layout by the arms as built.
            if (v.verified) {
              judge_program(v.plan.program, &r);
              r.unsafe = !r.verified;
              // On the planner's own timing, as the optimum is: the interlocks the
              // verification adds would delay the optimum's schedule too.
              if (r.verified && r.own_optimum > 0.0 &&
                  assigned.optimum_insertions == v.plan.insertions && v.plan.relocations == 0)
                r.own_ratio = v.plan.makespan_before_interlocks / r.own_optimum;
            }
            // The reference: the same planner on the true layout.
            if (perceiver && options.plan_true_too && strategy == "neural") {
              VerifiedPlanningOptions on_truth = options.neural;
              const VerifiedPlan t = PlanAndVerify(*space, truth, on_truth);
              r.inserted_true = t.verified ? t.verification.report.parts_inserted : 0;
            }
            r.note = seen_note + r.note;
          }
        } else if (options.run_exact) {
          const ExactSummary e = SolveExact(cell, seen, options.exact);
          r.note = seen_note + e.BriefReport();
          r.planning_time = e.search_time;
          if (e.status == ExactStatus::kOptimal || e.status == ExactStatus::kTimeout) {
            r.ran = true;
            r.proven = e.proven();
            r.relocations = e.plan.relocations;
            r.waits = e.plan.waits;
            judge_program(e.plan.program, &r);
          }
        }
        runs.push_back(r);
      }
      // Ratios to the proven optimum, for runs that did as much as it.
      const PlanBenchRun& exact = runs.back();
      if (exact.strategy == "exact" && exact.ran && exact.verified && exact.proven &&
          exact.makespan > 0.0) {
        for (PlanBenchRun& r : runs) {
          if (r.ran && r.verified && r.inserted == exact.inserted && r.completed == exact.completed)
            r.ratio = r.makespan / exact.makespan;
        }
      }
      summary.runs.insert(summary.runs.end(), runs.begin(), runs.end());
      ++done;
      std::ostringstream note;
      note << base.kind << " seed " << seed;
      progress.Update(done, note.str());
    }
  }
  progress.Finish();

  // Aggregates per kind and strategy.
  nlohmann::json aggregates = nlohmann::json::object();
  std::map<std::string, std::vector<std::vector<double>>> makespans;
  std::map<std::string, std::vector<double>> ratios;
  for (datasets::LayoutKind kind : options.kinds) {
    const std::string kname = datasets::ToString(kind);
    // Possible per seed: what the exact reference proved, else the best any planner did.
    std::map<unsigned, int> possible;
    for (const PlanBenchRun& r : summary.runs) {
      if (r.kind != kname) continue;
      int& p = possible[r.seed];
      if (r.strategy == "exact" && r.proven && r.verified) {
        p = std::max(p, r.completed);
      } else if (r.verified) {
        p = std::max(p, r.completed);
      }
    }
    int possible_sum = 0;
    for (const auto& [seed, p] : possible) possible_sum += p;
    nlohmann::json per = nlohmann::json::object();
    std::map<std::string, std::map<unsigned, int>> completed_by;
    for (const char* name : kStrategies) {
      std::vector<double> ms, ratio, waits, plan_s, planner_s, clearance;
      std::vector<std::vector<double>> busy;
      int runs = 0, verified = 0, completed = 0, inserted = 0, relocations = 0, slowed = 0;
      int unsafe = 0, failed_grasps = 0, failed_releases = 0, refused_parts = 0, refused_holes = 0,
          inserted_true = 0, inserted_compared = 0, max_frames = 0, bounded = 0, within = 0,
          holes_bounded = 0, holes_within = 0;
      std::vector<double> cpu_per_frame_ms;
      for (const PlanBenchRun& r : summary.runs) {
        if (r.kind != kname || r.strategy != name || !r.ran) continue;
        ++runs;
        unsafe += r.unsafe;
        failed_grasps += r.failed_grasps;
        failed_releases += r.failed_releases;
        refused_parts += r.refused_parts;
        refused_holes += r.refused_holes;
        max_frames = std::max(max_frames, r.frames);
        bounded += r.bounded;
        within += r.within_bound;
        holes_bounded += r.holes_bounded;
        holes_within += r.holes_within_bound;
        if (r.frames > 0) cpu_per_frame_ms.push_back(1e3 * r.perception_cpu / r.frames);
        if (r.inserted_true >= 0) {
          inserted_true += r.inserted_true;
          inserted_compared += r.verified ? r.inserted : 0;
        }
        completed_by[name][r.seed] = r.verified ? r.completed : 0;
        plan_s.push_back(r.planning_time);
        if (r.planner_time > 0.0) planner_s.push_back(r.planner_time);
        if (!r.verified) continue;
        ++verified;
        completed += r.completed;
        inserted += r.inserted;
        relocations += r.relocations;
        slowed += std::max(0, r.slowed_arm_arm);
        ms.push_back(r.makespan);
        waits.push_back(r.waits);
        if (r.ratio > 0.0) ratio.push_back(r.ratio);
        if (r.min_clearance > 0.0) clearance.push_back(r.min_clearance);
        busy.resize(std::max(busy.size(), r.busy_share.size()));
        for (std::size_t a = 0; a < r.busy_share.size(); ++a) busy[a].push_back(r.busy_share[a]);
      }
      if (runs == 0) continue;
      nlohmann::json busy_median = nlohmann::json::array();
      for (const auto& b : busy) busy_median.push_back(Median(b));
      per[name] = {
          {"runs", runs},
          {"verified", verified},
          {"completed", completed},
          {"possible", possible_sum},
          {"inserted", inserted},
          {"relocations", relocations},
          {"makespan_median_s", Median(ms)},
          {"ratio_median", Median(ratio)},
          {"ratio_count", ratio.size()},
          {"waits_median", Median(waits)},
          {"busy_share_median", busy_median},
          {"min_clearance_m",
           clearance.empty() ? 0.0 : *std::min_element(clearance.begin(), clearance.end())},
          {"planning_time_median_s", Median(plan_s)},
          {"planner_time_median_s", Median(planner_s)},
          {"planner_time_max_s",
           planner_s.empty() ? 0.0 : *std::max_element(planner_s.begin(), planner_s.end())},
          {"unsafe", unsafe},
          {"slowed_2x_arm_arm_violations", slowed},
          {"failed_grasps", failed_grasps},
          {"failed_releases", failed_releases},
          {"refused_parts", refused_parts},
          {"refused_holes", refused_holes},
          {"frames_max", max_frames},
          {"objects_within_stated_bound",
           bounded > 0 ? nlohmann::json(static_cast<double>(within) / bounded) : nlohmann::json()},
          {"objects_bounded", bounded},
          {"holes_within_stated_bound",
           holes_bounded > 0 ? nlohmann::json(static_cast<double>(holes_within) / holes_bounded)
                             : nlohmann::json()},
          {"holes_bounded", holes_bounded},
          {"perception_cpu_ms_per_frame_median", Median(cpu_per_frame_ms)},
          {"perception_cpu_ms_per_frame_max",
           cpu_per_frame_ms.empty()
               ? 0.0
               : *std::max_element(cpu_per_frame_ms.begin(), cpu_per_frame_ms.end())}};
      if (inserted_true > 0 || inserted_compared > 0) {
        per[name]["inserted_planning_on_truth"] = inserted_true;
        per[name]["inserted_over_truth"] =
            inserted_true > 0 ? static_cast<double>(inserted_compared) / inserted_true : 1.0;
      }
      makespans[kname].push_back(ms);
      ratios[name].insert(ratios[name].end(), ratio.begin(), ratio.end());
    }
    // Seeds on which `strategy` completed fewer stands than `other`.
    auto seeds_fewer = [&](const std::string& strategy, const std::string& other) {
      int below = 0;
      for (const auto& [seed, c] : completed_by[strategy]) {
        if (completed_by[other].count(seed) && c < completed_by[other][seed]) ++below;
      }
      return below;
    };
    // What the neural planner must achieve against the engineered baseline on this kind.
    if (per.contains("neural")) {
      nlohmann::json floors = nlohmann::json::object();
      auto seeds_below = [&](const std::string& other) { return seeds_fewer("neural", other); };
      floors["completes_as_many_as_engineered"] =
          per.contains("engineered") ? nlohmann::json(seeds_below("engineered") == 0)
                                     : nlohmann::json();
      floors["completes_as_many_as_exact"] =
          per.contains("exact") ? nlohmann::json(seeds_below("exact") == 0) : nlohmann::json();
      const double r = per["neural"]["ratio_median"].get<double>();
      floors["median_ratio_within_1.15"] =
          std::isfinite(r) ? nlohmann::json(r <= 1.15) : nlohmann::json();
      // Makespans compared on the seeds where both did as much (else the shorter one did less).
      std::vector<double> mn, me;
      for (const PlanBenchRun& n : summary.runs) {
        if (n.kind != kname || n.strategy != "neural" || !n.verified) continue;
        for (const PlanBenchRun& e : summary.runs) {
          if (e.kind == kname && e.seed == n.seed && e.strategy == "engineered" && e.verified &&
              e.inserted == n.inserted && e.completed == n.completed) {
            mn.push_back(n.makespan);
            me.push_back(e.makespan);
          }
        }
      }
      per["neural"]["seeds_comparable_with_engineered"] = mn.size();
      per["neural"]["makespan_median_on_comparable_s"] = Median(mn);
      if (per.contains("engineered"))
        per["engineered"]["makespan_median_on_comparable_s"] = Median(me);
      floors["median_makespan_not_above_engineered"] =
          mn.empty() ? nlohmann::json() : nlohmann::json(Median(mn) <= Median(me));
      if (options.detected_scenes) {
        const nlohmann::json& n = per["neural"];
        floors["no_unsafe_program"] = n["unsafe"].get<int>() == 0;
        floors["insertions_99pct_of_truth"] =
            n.contains("inserted_over_truth")
                ? nlohmann::json(n["inserted_over_truth"].get<double>() >= 0.99)
                : nlohmann::json();
        floors["at_most_5_frames"] = n["frames_max"].get<int>() <= 5;
        floors["perception_150ms_cpu_per_frame"] =
            n["perception_cpu_ms_per_frame_max"].get<double>() <= 150.0;
        floors["stated_bound_holds_for_99pct"] =
            n["objects_within_stated_bound"].is_number()
                ? nlohmann::json(n["objects_within_stated_bound"].get<double>() >= 0.99)
                : nlohmann::json();
      }
      per["floors"] = floors;
      per["neural"]["seeds_completing_fewer_than_engineered"] = seeds_below("engineered");
      per["neural"]["seeds_completing_fewer_than_exact"] = seeds_below("exact");
    }
    // What the learnt field must achieve against the default one on the same scenes.
    if (per.contains("learnt") && (per.contains("field") || per.contains("neural"))) {
      // The learnt field against the default one, both in the paper's assignment by field.
      const std::string base = per.contains("field") ? "field" : "neural";
      const int fewer = seeds_fewer("learnt", base);
      std::vector<double> paired;
      for (const PlanBenchRun& l : summary.runs) {
        if (l.kind != kname || l.strategy != "learnt" || !l.verified) continue;
        for (const PlanBenchRun& n : summary.runs) {
          if (n.kind == kname && n.seed == l.seed && n.strategy == base && n.verified &&
              n.makespan > 0.0)
            paired.push_back(l.makespan / n.makespan);
        }
      }
      nlohmann::json& l = per["learnt"];
      l["seeds_completing_fewer_than_default"] = fewer;
      l["makespan_over_default_median"] = Median(paired);
      l["makespan_median_over_default_median"] =
          l["makespan_median_s"].get<double>() / per[base]["makespan_median_s"].get<double>();
      nlohmann::json& floors = per["floors"];
      if (!floors.is_object()) floors = nlohmann::json::object();
      floors["learnt_completes_as_many_as_default"] = fewer == 0;
      if (kname == "scattered" || kname == "redundant") {
        floors["learnt_median_makespan_5pct_below_default"] =
            l["makespan_median_over_default_median"].get<double>() <= 0.95;
      }
    }
    // What the look-ahead must achieve against the paper's assignment by reward field.
    if (per.contains("neural") && per.contains("field")) {
      std::vector<double> own, paired;
      int proven = 0, fewer = 0, kept = 0;
      for (const PlanBenchRun& n : summary.runs) {
        if (n.kind != kname || n.strategy != "neural" || !n.verified) continue;
        if (n.own_ratio > 0.0) {
          own.push_back(n.own_ratio);
          proven += n.own_proven;
        }
        kept += n.lookahead_kept;
        for (const PlanBenchRun& f : summary.runs) {
          if (f.kind != kname || f.seed != n.seed || f.strategy != "field" || !f.verified) continue;
          fewer += n.completed < f.completed;
          if (f.makespan > 0.0) paired.push_back(n.makespan / f.makespan);
        }
      }
      nlohmann::json& n = per["neural"];
      n["own_ratio_median"] = Median(own);
      n["own_ratio_p90"] = own.empty() ? std::nan("") : Quantile(own, 0.9);
      n["own_ratio_count"] = own.size();
      n["own_optima_proven"] = proven;
      n["lookahead_kept"] = kept;
      n["seeds_completing_fewer_than_field"] = fewer;
      n["makespan_over_field_median"] = Median(paired);
      const double of_medians =
          n["makespan_median_s"].get<double>() / per["field"]["makespan_median_s"].get<double>();
      n["makespan_median_over_field_median"] = of_medians;
      nlohmann::json& floors = per["floors"];
      if (!floors.is_object()) floors = nlohmann::json::object();
      floors["lookahead_completes_as_many_as_field"] = fewer == 0;
      floors["lookahead_median_makespan_not_above_field"] =
          std::isfinite(of_medians) ? nlohmann::json(of_medians <= 1.0 + 1e-12) : nlohmann::json();
      if (kname == "scattered" || kname == "two-types") {
        floors["lookahead_median_makespan_8pct_below_field"] =
            std::isfinite(of_medians) ? nlohmann::json(of_medians <= 0.92) : nlohmann::json();
      }
      floors["own_ratio_median_within_1.03"] =
          own.empty() ? nlohmann::json() : nlohmann::json(Median(own) <= 1.03);
    }
    aggregates[kname] = per;
  }
  summary.aggregates = aggregates;
  summary.status = PlanBenchStatus::kSuccess;
  summary.wall_time =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

  summary.scaling = nlohmann::json::array();
  if (neural) {
    // Planning time against layout size, on the true scene: the planner's own time for the
    // accepted plan (verification apart), look-ahead and reward field.
    VerifiedPlanningOptions ahead = options.neural, field = field_options;
    for (int fuses : options.scaling_fuses) {
      std::vector<double> ahead_s, field_s, ahead_ms, field_ms;
      int layouts = 0, passed = 0, inserted = 0, field_inserted = 0;
      std::string note;
      for (int k = 0; k < options.scaling_seeds; ++k) {
        datasets::SceneOptions so;
        so.kind = datasets::LayoutKind::kRandom;
        so.seed = options.first_seed + static_cast<unsigned>(k);
        so.counts = {{"fuse-14x51", fuses}, {"stand-3x14", (fuses + 2) / 3}};
        so.min_gap = 0.02;  // 48 fuses and 16 stands fill the tray
        io::Scene scene;
        const datasets::SceneSummary made = datasets::GenerateScene(cell, so, &scene);
        if (!made.success) {
          note = made.message;
          continue;
        }
        ++layouts;
        const VerifiedPlan a = PlanAndVerify(*space, scene, ahead);
        const VerifiedPlan f = PlanAndVerify(*space, scene, field);
        ahead_s.push_back(a.plan.planning_time);
        field_s.push_back(f.plan.planning_time);
        passed += a.verified;
        inserted += a.verified ? a.plan.insertions : 0;
        field_inserted += f.verified ? f.plan.insertions : 0;
        if (a.verified) ahead_ms.push_back(a.verification.report.makespan);
        if (f.verified) field_ms.push_back(f.verification.report.makespan);
      }
      auto max = [](const std::vector<double>& v) {
        return v.empty() ? std::nan("") : *std::max_element(v.begin(), v.end());
      };
      summary.scaling.push_back({{"fuses", fuses},
                                 {"layouts", layouts},
                                 {"passed", passed},
                                 {"inserted", inserted},
                                 {"field_inserted", field_inserted},
                                 {"planning_time_median_s", Median(ahead_s)},
                                 {"planning_time_max_s", max(ahead_s)},
                                 {"field_planning_time_median_s", Median(field_s)},
                                 {"makespan_median_s", Median(ahead_ms)},
                                 {"field_makespan_median_s", Median(field_ms)},
                                 {"note", note}});
      progress.Update(done, "scaling " + std::to_string(fuses) + " fuses");
    }
  }

  nlohmann::json runs = nlohmann::json::array();
  for (const PlanBenchRun& r : summary.runs) runs.push_back(r.ToJson());
  nlohmann::json results = {{"format", "bodyspace.bench-plan/1"},
                            {"code_version", io::CodeVersion()},
                            {"seeds", options.seeds},
                            {"first_seed", options.first_seed},
                            {"neural", neural},
                            {"exact_time_limit_s", options.exact.time_limit},
                            {"learnt_reward", options.learnt_reward},
                            {"learnt_reward_seen_layouts", learnt_seen},
                            {"scenes", options.detected_scenes ? "detected" : "true"},
                            {"detection_margin_m", options.detection_margin},
                            {"frames", options.detected_scenes ? options.frames : 0},
                            {"perception_failures", perception_failures},
                            {"unseen_objects", unseen},
                            {"phantom_detections", phantoms},
                            {"wall_time_s", summary.wall_time},
                            {"aggregates", aggregates},
                            {"scaling", summary.scaling},
                            {"runs", runs}};
  io::WriteFileAtomic(writer.PathFor("results.json"), results.dump(2) + "\n");
  std::ostringstream md;
  md << "# bodyspace bench plan\n\n"
     << "Code " << io::CodeVersion() << ", " << options.seeds << " seeds per kind (from "
     << options.first_seed << "), exact time limit " << options.exact.time_limit << " s, "
     << Fixed(summary.wall_time, 0) << " s in all.\n\n"
     << (options.detected_scenes
             ? "Every planner planned on the scene perceived from a simulated Kinect frame of the "
               "layout and was judged by the simulator on the true layout (" +
                   std::to_string(perception_failures) + " perception failures, " +
                   std::to_string(unseen) + " unseen objects, " + std::to_string(phantoms) +
                   " phantom detections over all layouts).\n\n"
             : std::string("Every planner planned on the true layout.\n\n"))
     << "completed / possible: stands completed (simulator) over the seeds / what the exact "
        "reference proved possible (else the best any planner did). makespan / optimal: only "
        "runs that did as much as the proven optimum (their count in brackets). The exact "
        "reference uses the engineered cell's motion-time model (KDL, static zones, mutex band, "
        "hand-over spot).\n"
     << (learnt_seen.empty() ? std::string() : "\n**Not unseen layouts:** " + learnt_seen + ".\n")
     << summary.FullReport();
  if (!summary.scaling.empty()) {
    md << "\n### Planning time against layout size\n\nRandom layouts on the true scene, one "
          "thread; the planner's time for the accepted plan (verification apart).\n\n"
       << "| fuses | layouts | passed | inserted (look-ahead / field) | planning time look-ahead "
          "(s, median / max) | planning time field (s, median) | makespan look-ahead / field (s, "
          "median) |\n|---|---|---|---|---|---|---|\n";
    for (const nlohmann::json& row : summary.scaling) {
      md << "| " << row["fuses"].get<int>() << " | " << row["layouts"].get<int>() << " | "
         << row["passed"].get<int>() << " | " << row["inserted"].get<int>() << " / "
         << row["field_inserted"].get<int>() << " | "
         << Fixed(row["planning_time_median_s"].get<double>(), 3) << " / "
         << Fixed(row["planning_time_max_s"].get<double>(), 3) << " | "
         << Fixed(row["field_planning_time_median_s"].get<double>(), 3) << " | "
         << Fixed(row["makespan_median_s"].get<double>(), 1) << " / "
         << Fixed(row["field_makespan_median_s"].get<double>(), 1) << " |\n";
    }
  }
  io::WriteFileAtomic(writer.PathFor("results.md"), md.str());
  if (options.figures) {
    std::filesystem::create_directories(writer.PathFor("figures"));
    for (const auto& [kname, groups] : makespans) {
      std::vector<std::string> labels;
      for (const char* name : kStrategies) {
        if (aggregates[kname].contains(name)) labels.push_back(name);
      }
      io::FigureOptions fo;
      fo.title = "makespan, " + kname;
      fo.y_label = "makespan (s)";
      BoxPlot(labels, groups, fo, writer.PathFor("figures/makespan_" + kname + ".png").string());
    }
    std::vector<std::string> labels;
    std::vector<std::vector<double>> groups;
    for (const char* name : {"neural", "learnt", "engineered"}) {
      if (ratios.count(name)) labels.push_back(name), groups.push_back(ratios[name]);
    }
    io::FigureOptions fo;
    fo.title = "makespan / proven optimum, all kinds";
    fo.y_label = "ratio";
    BoxPlot(labels, groups, fo, writer.PathFor("figures/ratio.png").string(), 1.0);
  }
  writer.AddInput("cell", cell_path);
  writer.manifest().metrics = {{"runs", summary.runs.size()}, {"wall_time_s", summary.wall_time}};
  writer.Commit();
  return summary;
}

}  // namespace bodyspace::plan
