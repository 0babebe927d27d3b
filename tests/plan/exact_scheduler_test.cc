// The exact reference scheduler against brute force on tiny instances.
#include "plan/exact_scheduler.h"

#include <gtest/gtest.h>

#include <functional>

#include "datasets/scene_generator.h"
#include "plan/engineered_planner.h"
#include "tests/plan/layout.h"

namespace bodyspace::plan {
namespace {

const hw::Cell& Reference() {
  static const hw::Cell cell = hw::Cell::Load();
  return cell;
}

io::Scene Layout(datasets::LayoutKind kind, unsigned seed) {
  return testing::Layout(Reference(), kind, seed);
}

// The scene with its stands and only the first `fuses` fuses.
io::Scene Fewer(const io::Scene& scene, int fuses) {
  io::Scene out = scene;
  out.objects.clear();
  int kept = 0;
  for (const io::SceneObject& o : scene.objects) {
    if (Reference().catalogue().Get(o.kind).IsStand()) {
      out.objects.push_back(o);
    } else if (kept < fuses) {
      out.objects.push_back(o);
      ++kept;
    }
  }
  return out;
}

struct Best {
  int insertions = -1, completed = -1;
  double makespan = 1e300;
};

// Every dispatch sequence of the exact scheduler's space, scored without any bound.
Best BruteForce(EngineeredCell& cell) {
  const int np = static_cast<int>(cell.parts().size());
  const int nh = static_cast<int>(cell.holes().size());
  // Per part: a task and, for a relocation, the holes its arm could use directly.
  std::vector<std::vector<std::pair<CellTask, std::vector<int>>>> options(np);
  std::vector<const MotionCycle*> cycles;
  std::string why;
  for (int p = 0; p < np; ++p) {
    for (int a = 0; a < cell.num_arms(); ++a) {
      if (!cell.UsablePart(a, p)) continue;
      std::vector<int> direct;
      for (int h = 0; h < nh; ++h) {
        const CellTask t{a, p, h, -1};
        if (cell.UsableHole(a, h, *cell.parts()[p].kind) && cell.TaskCycles(t, &cycles, &why)) {
          direct.push_back(h);
          options[p].push_back({t, {}});
        }
      }
      if (!cell.HandoverReached(a)) continue;
      for (int b = 0; b < cell.num_arms(); ++b) {
        if (b == a || !cell.HandoverReached(b)) continue;
        for (int h = 0; h < nh; ++h) {
          if (cell.UsableHole(b, h, *cell.parts()[p].kind))
            options[p].push_back({{a, p, h, b}, direct});
        }
      }
    }
  }
  Best best;
  std::vector<CellTask> seq;
  std::vector<char> done(np, 0), taken(nh, 0);
  std::function<void()> rec = [&]() {
    CellSchedule s;
    std::string why;
    if (!ScheduleTasks(cell, seq, &s, &why)) return;
    // Arms take their tasks in the order they become free.
    double last = 0.0;
    for (int k = 0; k < static_cast<int>(s.cycles.size()); ++k) {
      if (k > 0 && s.task_of[k] == s.task_of[k - 1]) continue;
      if (s.cycles[k].start < last - 1e-9) return;
      last = s.cycles[k].start;
    }
    int ins = static_cast<int>(seq.size()), completed = 0;
    for (const auto& st : cell.stands()) {
      bool full = true;
      for (int h : st.holes) full = full && (taken[h] || cell.holes()[h].filled);
      completed += full;
    }
    if (ins > best.insertions || (ins == best.insertions && completed > best.completed) ||
        (ins == best.insertions && completed == best.completed && s.makespan < best.makespan)) {
      best = {ins, completed, s.makespan};
    }
    for (int p = 0; p < np; ++p) {
      if (done[p]) continue;
      for (const auto& [t, direct] : options[p]) {
        if (taken[t.hole] || cell.holes()[t.hole].filled) continue;
        bool direct_free = false;
        for (int h : direct) direct_free = direct_free || !taken[h];
        if (direct_free) continue;
        done[p] = 1, taken[t.hole] = 1;
        seq.push_back(t);
        rec();
        seq.pop_back();
        done[p] = 0, taken[t.hole] = 0;
      }
    }
  };
  rec();
  return best;
}

TEST(ExactScheduler, MatchesBruteForceOnTinyInstances) {
  struct Case {
    datasets::LayoutKind kind;
    unsigned seed;
    int fuses;
  };
  for (const Case& c : {Case{datasets::LayoutKind::kStructured, 101, 3},
                        Case{datasets::LayoutKind::kScattered, 102, 3},
                        Case{datasets::LayoutKind::kCooperation, 104, 2}}) {
    const io::Scene scene = Fewer(Layout(c.kind, c.seed), c.fuses);
    const ExactSummary exact = SolveExact(Reference(), scene);
    std::cerr << exact.BriefReport() << "\n";
    ASSERT_EQ(exact.status, ExactStatus::kOptimal) << exact.BriefReport();
    EngineeredCell cell(Reference(), scene, {});
    const Best brute = BruteForce(cell);
    EXPECT_EQ(exact.insertions, brute.insertions) << datasets::ToString(c.kind);
    EXPECT_EQ(exact.completed_stands, brute.completed) << datasets::ToString(c.kind);
    EXPECT_NEAR(exact.makespan, brute.makespan, 1e-6) << datasets::ToString(c.kind);
    EXPECT_NEAR(exact.plan.makespan, exact.makespan, 1e-3);
  }
}

TEST(ExactScheduler, NeverWorseThanTheEngineeredBaseline) {
  const io::Scene scene = Fewer(Layout(datasets::LayoutKind::kStructured, 101), 4);
  ExactSchedulerOptions o;
  o.time_limit = 10.0;
  const ExactSummary exact = SolveExact(Reference(), scene, o);
  EngineeredPlanner engineered(Reference(), {});
  AssemblyProblem problem;
  problem.scene = scene;
  const PlanResult e = engineered.Solve(problem);
  std::cerr << exact.BriefReport() << "\n" << e.BriefReport() << "\n";
  ASSERT_GE(exact.insertions, e.insertions);
  if (exact.insertions == e.insertions) {
    EXPECT_LE(exact.makespan, e.makespan + 1e-6);
  }
  EXPECT_LE(exact.lower_bound, exact.makespan + 1e-9);
}

TEST(ExactScheduler, RefusesLargeLayouts) {
  const io::Scene scene = Layout(datasets::LayoutKind::kScattered, 102);
  ExactSchedulerOptions o;
  o.max_parts = 2;
  const ExactSummary exact = SolveExact(Reference(), scene, o);
  EXPECT_EQ(exact.status, ExactStatus::kTooLarge);
  EXPECT_FALSE(exact.proven());
}

TEST(ExactScheduler, ReportsTimeout) {
  const io::Scene scene = Layout(datasets::LayoutKind::kScattered, 102);
  ExactSchedulerOptions o;
  o.max_nodes = 1;
  const ExactSummary exact = SolveExact(Reference(), scene, o);
  // One node may already be the last; otherwise the search says it stopped.
  if (!exact.proven()) {
    EXPECT_EQ(exact.status, ExactStatus::kTimeout);
    EXPECT_FALSE(exact.message.empty());
  }
}

}  // namespace
}  // namespace bodyspace::plan
