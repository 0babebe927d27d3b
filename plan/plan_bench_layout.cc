#include <time.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>
#include <sstream>

#include "hw/interlock.h"
#include "hw/render.h"
#include "hw/render_stage.h"
#include "hw/scene_matching.h"
#include "hw/sim.h"
#include "io/error.h"
#include "io/statistics.h"
#include "plan/plan_bench_internal.h"
#include "plan/uncertainty_screen.h"
#include "plan/verified_planning.h"

// One layout of `bodyspace bench plan` through every planner and the simulator's judgement, and
// the planning-time-against-size rows.
namespace bodyspace::plan::bench {
namespace {

// Searches of the exact reference, each without the sub-tasks the judge rejected before.
constexpr int kMaxExactRounds = 6;

using io::Median;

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
}  // namespace

std::vector<PlanBenchRun> BenchLayout(const BenchContext& context, datasets::LayoutKind kind,
                                      unsigned seed, LayoutCounts* counts) {
  const PlanBenchOptions& options = *context.options;
  const hw::Cell& cell = *context.cell;
  const bool neural = context.space != nullptr;
  const PlanningSpace* space = context.space;
  const PlanningSpace* learnt_space = context.learnt_space;
  perception::Perceiver* perceiver = context.perceiver;
  const VerifiedPlanningOptions& neural_options = context.neural_options;
  const VerifiedPlanningOptions& field_options = context.field_options;
  const EngineeredVerifiedOptions& engineered_options = context.engineered_options;
  int& perception_failures = counts->perception_failures;
  int& unseen = counts->unseen;
  int& phantoms = counts->phantoms;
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
        std::sort(sorted.begin(), sorted.end(), [](const io::HoleSpec& a, const io::HoleSpec& b) {
          return a.local_x < b.local_x;
        });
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
        SetDetectionMargins(cell.catalogue(), seen, options.detection_margin, &field_on_seen.sim);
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
      // The reference over what the engineered cell can do at all: a sub-task the judge
      // rejects on its own (fingers closing beside a packed neighbour, a carried part against a
      // stand) is left out and the search runs again, so that the optimum is of a program
      // that passes. It is the bench's oracle, never emitted: it may ask the judge.
      std::set<std::string> excluded;
      std::string left_out;
      ExactSummary e;
      double search_time = 0.0;
      for (int round = 0;; ++round) {
        e = SolveExact(cell, seen, options.exact, excluded);
        search_time += e.search_time;
        if (e.status != ExactStatus::kOptimal && e.status != ExactStatus::kTimeout) break;
        const hw::SimulationSummary sim = hw::Simulate(cell, judged, e.plan.program, judge);
        const io::SimViolation* v = sim.FirstViolation();
        if (sim.ok() || v == nullptr || round >= kMaxExactRounds ||
            v->kind == io::ViolationKind::kArmArm || v->kind == io::ViolationKind::kDeadlock) {
          break;
        }
        const SubTask* culprit = ViolatingSubTask(e.plan, *v);
        if (culprit == nullptr) break;
        const std::string key = AssemblyProblem::Key(culprit->arm_name, culprit->part);
        if (!excluded.insert(key).second) break;
        left_out += (left_out.empty() ? "" : ", ") + key;
      }
      r.note = seen_note + e.BriefReport() +
               (left_out.empty() ? "" : "; without " + left_out + ", which the judge rejected");
      r.planning_time = search_time;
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
  return runs;
}

nlohmann::json ScalingRows(const BenchContext& context, io::Progress* progress, int done) {
  const PlanBenchOptions& options = *context.options;
  const hw::Cell& cell = *context.cell;
  const PlanningSpace* space = context.space;
  nlohmann::json rows = nlohmann::json::array();
  if (space == nullptr) return rows;
  // Planning time against layout size, on the true scene: the planner's own time for the
  // accepted plan (verification apart), look-ahead and reward field.
  VerifiedPlanningOptions ahead = options.neural, field = context.field_options;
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
    rows.push_back({{"fuses", fuses},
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
    progress->Update(done, "scaling " + std::to_string(fuses) + " fuses");
  }
  return rows;
}

}  // namespace bodyspace::plan::bench
