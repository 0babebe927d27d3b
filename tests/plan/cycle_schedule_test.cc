// The look-ahead's model: how a schedule plays out, the look-ahead's search and the own optimum
// against brute force.
#include "plan/cycle_schedule.h"

#include <gtest/gtest.h>

#include <functional>
#include <random>

#include "plan/own_optimum.h"
#include "plan/schedule_search.h"

namespace bodyspace::plan {
namespace {

// `parts` parts and `stand_sizes` stands of one kind; every cycle of arm a takes
// `cycle[a]` s (a quarter each phase but the transit, which takes none), no footprints of
// different arms near each other.
CycleModel Uniform(int arms, int parts, const std::vector<int>& stand_sizes,
                   const std::vector<double>& cycle) {
  CycleModel m;
  m.num_arms = arms;
  for (int p = 0; p < parts; ++p) m.parts.push_back({"f" + std::to_string(p), 0});
  for (std::size_t s = 0; s < stand_sizes.size(); ++s) {
    m.stands.push_back({stand_sizes[s], 0});
    for (int h = 0; h < stand_sizes[s]; ++h) {
      m.holes.push_back(
          {"s" + std::to_string(s) + "/h" + std::to_string(h + 1), 0, static_cast<int>(s)});
    }
  }
  m.Allocate();
  for (int a = 0; a < arms; ++a) {
    const CycleModel::Phase quarter{0.25 * cycle[a], {Eigen::Vector3d(10.0 * a, 0, 0)}, {}};
    for (int p = 0; p < parts; ++p) {
      m.pick[m.PickIndex(a, p)] = {quarter, quarter};
      for (std::size_t h = 0; h < m.holes.size(); ++h) {
        m.transit[m.TransitIndex(a, p, h)] = {0.0, quarter.footprint, {}};
      }
    }
    for (std::size_t h = 0; h < m.holes.size(); ++h)
      m.place[m.PlaceIndex(a, h)] = {quarter, quarter};
  }
  return m;
}

TEST(CycleSchedule, ArmsRunInParallelWithoutConflicts) {
  const CycleModel m = Uniform(2, 4, {4}, {2.0, 3.0});
  CycleSchedule s;
  s.arms = {{{0, 0}, {1, 1}}, {{2, 2}, {3, 3}}};
  const ScheduleOutcome o = Evaluate(m, s);
  ASSERT_TRUE(o.valid) << o.why;
  EXPECT_EQ(o.insertions, 4);
  EXPECT_EQ(o.completed, 1);
  EXPECT_DOUBLE_EQ(o.makespan, 6.0);
  EXPECT_DOUBLE_EQ(o.wait, 0.0);
}

TEST(CycleSchedule, RefusesAPartOrHoleUsedTwiceAndAWrongKind) {
  CycleModel m = Uniform(2, 2, {2}, {2.0, 2.0});
  CycleSchedule s;
  s.arms = {{{0, 0}}, {{0, 1}}};
  EXPECT_FALSE(Evaluate(m, s).valid);
  s.arms = {{{0, 0}}, {{1, 0}}};
  EXPECT_FALSE(Evaluate(m, s).valid);
  m.parts[1].kind = 1;
  s.arms = {{{0, 0}}, {{1, 1}}};
  const ScheduleOutcome o = Evaluate(m, s);
  EXPECT_FALSE(o.valid);
  EXPECT_NE(o.why.find("cannot take f1"), std::string::npos) << o.why;
}

TEST(CycleSchedule, AConflictingPhaseWaitsForTheOthersEnd) {
  CycleModel m = Uniform(2, 2, {2}, {4.0, 4.0});
  // Arm 1 comes near arm 0 only down in its hole: it goes down there only after arm 0 is up.
  m.place[m.PlaceIndex(0, 0)][0].footprint = {Eigen::Vector3d(5, 0, 0)};
  m.place[m.PlaceIndex(1, 1)][0].footprint = {Eigen::Vector3d(5.1, 0, 0)};
  CycleSchedule s;
  s.arms = {{{0, 0}}, {{1, 1}}};
  const ScheduleOutcome o = Evaluate(m, s);
  ASSERT_TRUE(o.valid) << o.why;
  // Arm 0 goes first (both free at 0, the lower index) and is in its hole over [2, 3]; arm 1
  // would be in its own over [t + 2, t + 3], so it starts at 1.
  EXPECT_DOUBLE_EQ(o.timed[1].start, 1.0);
  EXPECT_DOUBLE_EQ(o.timed[1].waited, 1.0);
  EXPECT_DOUBLE_EQ(o.makespan, 5.0);
  // Serialised, every phase waits for every overlapping one.
  m.serialise_all = true;
  EXPECT_DOUBLE_EQ(Evaluate(m, s).makespan, 8.0);
  m.serialise_all = false;
  m.place[m.PlaceIndex(0, 0)][0].footprint = {Eigen::Vector3d(0, 0, 0)};
  EXPECT_DOUBLE_EQ(Evaluate(m, s).makespan, 4.0);
}

TEST(ScheduleSearch, TheFasterArmTakesMoreParts) {
  // Six parts: an equal split leaves the fast arm idle for half the makespan.
  const CycleModel m = Uniform(2, 6, {3, 3}, {2.0, 5.0});
  CycleSchedule equal;
  equal.arms = {{{0, 0}, {1, 1}, {2, 2}}, {{3, 3}, {4, 4}, {5, 5}}};
  ASSERT_DOUBLE_EQ(Evaluate(m, equal).makespan, 15.0);
  const LookAheadResult r = ImproveSchedule(m, {equal});
  ASSERT_TRUE(r.outcome.valid);
  EXPECT_EQ(r.outcome.insertions, 6);
  EXPECT_EQ(r.outcome.completed, 2);
  EXPECT_DOUBLE_EQ(r.outcome.makespan, 10.0);
  const OwnOptimum best = SolveOwnOptimum(m, r.schedule);
  EXPECT_TRUE(best.proven()) << best.BriefReport();
  EXPECT_DOUBLE_EQ(best.outcome.makespan, 10.0);
  EXPECT_DOUBLE_EQ(best.lower_bound, 10.0);
}

TEST(ScheduleSearch, ConstructionCompletesTheStandItCan) {
  // Three parts, a stand of three and a stand of two holes: both stands cannot be completed;
  // the two-hole one first, the last part into the other.
  const CycleModel m = Uniform(1, 3, {3, 2}, {1.0});
  const ScheduleOutcome o = Evaluate(m, ConstructSchedule(m));
  ASSERT_TRUE(o.valid);
  EXPECT_EQ(o.insertions, 3);
  EXPECT_EQ(o.completed, 1);
}

TEST(ScheduleSearch, NeverWorseThanItsStart) {
  CycleModel m = Uniform(2, 5, {3, 3}, {3.0, 3.0});
  CycleSchedule start = ConstructSchedule(m);
  LookAheadOptions o;
  o.max_evaluations = 0;
  const LookAheadResult r = ImproveSchedule(m, {start}, o);
  EXPECT_FALSE(Better(Evaluate(m, start), r.outcome));
  EXPECT_EQ(r.evaluations, 0);
}

// Every schedule of a tiny model: each part skipped or given to an arm and a hole, in every
// order per arm.
ScheduleOutcome BruteForce(const CycleModel& m) {
  ScheduleOutcome best;
  CycleSchedule s;
  s.arms.assign(m.num_arms, {});
  std::vector<char> hole_used(m.holes.size(), 0);
  std::function<void(int)> rec = [&](int p) {
    if (p == static_cast<int>(m.parts.size())) {
      // Every order of each arm's list.
      std::function<void(int)> orders = [&](int a) {
        if (a == m.num_arms) {
          const ScheduleOutcome o = Evaluate(m, s);
          if (Better(o, best)) best = o;
          return;
        }
        std::vector<PlannedCycle>& list = s.arms[a];
        std::sort(list.begin(), list.end(),
                  [](const PlannedCycle& x, const PlannedCycle& y) { return x.part < y.part; });
        do {
          orders(a + 1);
        } while (std::next_permutation(
            list.begin(), list.end(),
            [](const PlannedCycle& x, const PlannedCycle& y) { return x.part < y.part; }));
      };
      orders(0);
      return;
    }
    rec(p + 1);
    for (int a = 0; a < m.num_arms; ++a) {
      for (std::size_t h = 0; h < m.holes.size(); ++h) {
        if (hole_used[h] || !m.Feasible(a, p, static_cast<int>(h))) continue;
        hole_used[h] = 1;
        s.arms[a].push_back({p, static_cast<int>(h)});
        rec(p + 1);
        s.arms[a].pop_back();
        hole_used[h] = 0;
      }
    }
  };
  rec(0);
  return best;
}

TEST(OwnOptimum, MatchesBruteForceOnRandomModels) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> time(0.5, 3.0), place(0.0, 1.0);
  for (int trial = 0; trial < 12; ++trial) {
    const int parts = 3 + trial % 2;
    CycleModel m = Uniform(
        2, parts, trial % 3 == 0 ? std::vector<int>{2, 2} : std::vector<int>{3, 1}, {1.0, 1.0});
    if (trial % 4 == 1) m.parts[0].kind = 1, m.holes[0].kind = 1;
    auto phase = [&](double y) {
      return CycleModel::Phase{time(rng), {Eigen::Vector3d(place(rng), y, 0)}, {}};
    };
    for (int a = 0; a < 2; ++a) {
      for (int p = 0; p < parts; ++p) {
        m.pick[m.PickIndex(a, p)] = {phase(0.0), phase(0.0)};
        // Not every arm takes every part.
        if ((p + a + trial) % 5 == 0) m.pick[m.PickIndex(a, p)][1].duration = CycleModel::kNever;
        for (std::size_t h = 0; h < m.holes.size(); ++h)
          m.transit[m.TransitIndex(a, p, h)] = phase(1.0);
      }
      for (std::size_t h = 0; h < m.holes.size(); ++h) {
        m.place[m.PlaceIndex(a, h)] = {phase(0.5), phase(0.5)};
      }
    }
    m.threshold = 0.25;
    const ScheduleOutcome brute = BruteForce(m);
    const LookAheadResult ahead = ImproveSchedule(m, {});
    const OwnOptimum best = SolveOwnOptimum(m, ahead.schedule);
    ASSERT_TRUE(best.proven()) << best.BriefReport();
    EXPECT_EQ(best.outcome.insertions, brute.insertions) << "trial " << trial;
    EXPECT_EQ(best.outcome.completed, brute.completed) << "trial " << trial;
    EXPECT_NEAR(best.outcome.makespan, brute.makespan, 1e-9) << "trial " << trial;
    EXPECT_GE(ahead.outcome.makespan + 1e-9, best.outcome.makespan) << "trial " << trial;
  }
}

TEST(OwnOptimum, LargeModelsAreNotAttempted) {
  const CycleModel m = Uniform(2, 10, {3, 3, 3, 1}, {2.0, 2.0});
  const OwnOptimum best = SolveOwnOptimum(m, ConstructSchedule(m));
  EXPECT_EQ(best.status, OwnOptimumStatus::kTooLarge);
  EXPECT_EQ(best.outcome.insertions, 10);
}

}  // namespace
}  // namespace bodyspace::plan
