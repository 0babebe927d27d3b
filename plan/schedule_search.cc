#include "plan/schedule_search.h"

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <numeric>
#include <optional>
#include <random>
#include <sstream>
#include <unordered_map>

#include "io/stable_sort.h"

namespace bodyspace::plan {

bool LookAheadOptions::IsValid(std::string* error) const {
  const char* what = nullptr;
  if (max_evaluations < 0) what = "max_evaluations: must be >= 0";
  if (restart_after < 1) what = "restart_after: must be >= 1";
  if (what != nullptr && error != nullptr) *error = what;
  return what == nullptr;
}

namespace {

// Per hole, 0 when it belongs to a stand to complete first (per kind, the stands that need the
// fewest parts first, as long as the parts of the kind that some arm can take complete them),
// 1 otherwise.
std::vector<int> HoleTiers(const CycleModel& model) {
  int kinds = 0;
  for (const auto& p : model.parts) kinds = std::max(kinds, p.kind + 1);
  for (const auto& h : model.holes) kinds = std::max(kinds, h.kind + 1);
  std::vector<int> parts_of_kind(kinds, 0);
  for (std::size_t p = 0; p < model.parts.size(); ++p) {
    bool some = false;
    for (int a = 0; a < model.num_arms && !some; ++a) {
      for (std::size_t h = 0; h < model.holes.size() && !some; ++h) {
        some = model.Feasible(a, static_cast<int>(p), static_cast<int>(h));
      }
    }
    if (some) ++parts_of_kind[model.parts[p].kind];
  }
  std::vector<std::vector<int>> free_of_stand(model.stands.size());
  for (std::size_t h = 0; h < model.holes.size(); ++h) {
    free_of_stand[model.holes[h].stand].push_back(static_cast<int>(h));
  }
  std::vector<int> stands(model.stands.size());
  std::iota(stands.begin(), stands.end(), 0);
  io::StableSort(stands.begin(), stands.end(),
                 [&](int x, int y) { return free_of_stand[x].size() < free_of_stand[y].size(); });
  std::vector<int> tier(model.holes.size(), 1);
  for (int s : stands) {
    if (free_of_stand[s].empty()) continue;
    int& left = parts_of_kind[model.holes[free_of_stand[s].front()].kind];
    const int need = static_cast<int>(free_of_stand[s].size());
    if (left < need) continue;
    left -= need;
    for (int h : free_of_stand[s]) tier[h] = 0;
  }
  return tier;
}

}  // namespace

CycleSchedule ConstructSchedule(const CycleModel& model) {
  CycleSchedule schedule;
  schedule.arms.resize(model.num_arms);
  const std::vector<int> tier = HoleTiers(model);
  std::vector<char> part_used(model.parts.size(), 0), hole_used(model.holes.size(), 0);
  std::vector<char> done(model.num_arms, 0);
  Dispatch dispatch(model);
  for (;;) {
    int a = -1;
    for (int k = 0; k < model.num_arms; ++k) {
      if (!done[k] && (a < 0 || dispatch.free(k) < dispatch.free(a))) a = k;
    }
    if (a < 0) break;
    // A stand to complete is filled before the others: the holes of the other tier compete only
    // when the arm can take none of the first into a hole of its kind.
    std::optional<TimedCycle> best;
    for (int t = 0; t < 2 && !best; ++t) {
      for (std::size_t p = 0; p < model.parts.size(); ++p) {
        if (part_used[p]) continue;
        for (std::size_t h = 0; h < model.holes.size(); ++h) {
          if (hole_used[h] || tier[h] != t) continue;
          if (!model.Feasible(a, static_cast<int>(p), static_cast<int>(h))) continue;
          const TimedCycle c = dispatch.Time(a, {static_cast<int>(p), static_cast<int>(h)});
          if (!best || c.end < best->end - 1e-12) best = c;
        }
      }
    }
    if (!best) {
      done[a] = 1;
      continue;
    }
    dispatch.Commit(*best);
    part_used[best->cycle.part] = hole_used[best->cycle.hole] = 1;
    schedule.arms[a].push_back(best->cycle);
  }
  return schedule;
}

namespace {

// One random change to a schedule; false when it does not apply (nothing changed).
class Mover {
 public:
  Mover(const CycleModel& model, unsigned seed) : model_(model), rng_(seed) {}

  bool Apply(CycleSchedule* s) {
    switch (Uniform(5)) {
      case 0:
        return Move(s);
      case 1:
        return Swap(s);
      case 2:
        return Rehole(s);
      case 3:
        return Add(s);
      default:
        return Repart(s);
    }
  }

 private:
  int Uniform(int n) { return std::uniform_int_distribution<int>(0, n - 1)(rng_); }
  bool PickItem(const CycleSchedule& s, int* arm, int* index) {
    const int n = s.size();
    if (n == 0) return false;
    int k = Uniform(n);
    for (int a = 0; a < static_cast<int>(s.arms.size()); ++a) {
      if (k < static_cast<int>(s.arms[a].size())) {
        *arm = a;
        *index = k;
        return true;
      }
      k -= static_cast<int>(s.arms[a].size());
    }
    return false;
  }
  void Used(const CycleSchedule& s, std::vector<char>* parts, std::vector<char>* holes) const {
    parts->assign(model_.parts.size(), 0);
    holes->assign(model_.holes.size(), 0);
    for (const auto& list : s.arms) {
      for (const PlannedCycle& c : list) (*parts)[c.part] = (*holes)[c.hole] = 1;
    }
  }
  bool Move(CycleSchedule* s) {
    int a = 0, i = 0;
    if (!PickItem(*s, &a, &i)) return false;
    const PlannedCycle c = s->arms[a][i];
    const int b = Uniform(model_.num_arms);
    if (!model_.Feasible(b, c.part, c.hole)) return false;
    s->arms[a].erase(s->arms[a].begin() + i);
    const int j = Uniform(static_cast<int>(s->arms[b].size()) + 1);
    s->arms[b].insert(s->arms[b].begin() + j, c);
    return a != b || i != j;
  }
  bool Swap(CycleSchedule* s) {
    int a = 0, i = 0, b = 0, j = 0;
    if (!PickItem(*s, &a, &i) || !PickItem(*s, &b, &j)) return false;
    if (a == b && i == j) return false;
    PlannedCycle& x = s->arms[a][i];
    PlannedCycle& y = s->arms[b][j];
    if (!model_.Feasible(a, y.part, y.hole) || !model_.Feasible(b, x.part, x.hole)) return false;
    std::swap(x, y);
    return true;
  }
  bool Rehole(CycleSchedule* s) {
    int a = 0, i = 0;
    if (!PickItem(*s, &a, &i) || model_.holes.empty()) return false;
    PlannedCycle& x = s->arms[a][i];
    const int h = Uniform(static_cast<int>(model_.holes.size()));
    if (h == x.hole || !model_.Feasible(a, x.part, h)) return false;
    for (int b = 0; b < static_cast<int>(s->arms.size()); ++b) {
      for (PlannedCycle& y : s->arms[b]) {
        if (y.hole != h) continue;
        // Held by another cycle: the two trade holes.
        if (!model_.Feasible(b, y.part, x.hole)) return false;
        y.hole = x.hole;
        x.hole = h;
        return true;
      }
    }
    x.hole = h;
    return true;
  }
  bool Add(CycleSchedule* s) {
    std::vector<char> parts, holes;
    Used(*s, &parts, &holes);
    const int p = Uniform(static_cast<int>(model_.parts.size()));
    const int h = Uniform(static_cast<int>(std::max<std::size_t>(model_.holes.size(), 1)));
    if (model_.holes.empty() || parts[p] || holes[h]) return false;
    const int a = Uniform(model_.num_arms);
    if (!model_.Feasible(a, p, h)) return false;
    const int j = Uniform(static_cast<int>(s->arms[a].size()) + 1);
    s->arms[a].insert(s->arms[a].begin() + j, {p, h});
    return true;
  }
  bool Repart(CycleSchedule* s) {
    int a = 0, i = 0;
    if (!PickItem(*s, &a, &i)) return false;
    std::vector<char> parts, holes;
    Used(*s, &parts, &holes);
    const int p = Uniform(static_cast<int>(model_.parts.size()));
    PlannedCycle& x = s->arms[a][i];
    if (parts[p] || !model_.Feasible(a, p, x.hole)) return false;
    x.part = p;
    return true;
  }

  const CycleModel& model_;
  std::mt19937 rng_;
};

}  // namespace

LookAheadResult ImproveSchedule(const CycleModel& model, const std::vector<CycleSchedule>& starts,
                                const LookAheadOptions& options) {
  LookAheadResult r;
  std::vector<CycleSchedule> all = starts;
  all.push_back(ConstructSchedule(model));
  bool any = false;
  for (const CycleSchedule& s : all) {
    const ScheduleOutcome o = Evaluate(model, s);
    if (!o.valid) continue;
    if (!any || Better(o, r.outcome)) {
      r.schedule = s;
      r.outcome = o;
      any = true;
    }
  }
  if (!any) {
    r.schedule.arms.assign(model.num_arms, {});
    r.outcome = Evaluate(model, r.schedule);
  }
  r.start = r.outcome;
  Mover mover(model, options.seed);
  CycleSchedule current = r.schedule;
  ScheduleOutcome current_outcome = r.outcome;
  int since_best = 0;
  for (int tries = 0;
       r.evaluations < options.max_evaluations && tries < 4 * options.max_evaluations; ++tries) {
    CycleSchedule candidate = current;
    if (!mover.Apply(&candidate)) continue;
    ++r.evaluations;
    ScheduleOutcome o = Evaluate(model, candidate);
    if (!o.valid) continue;
    ++since_best;
    // Sideways moves are taken: plateaus of equal makespan are wide (the arm that ends last
    // decides it, whatever the other does before).
    if (!Better(current_outcome, o)) {
      current = std::move(candidate);
      current_outcome = std::move(o);
      if (Better(current_outcome, r.outcome)) {
        r.schedule = current;
        r.outcome = current_outcome;
        since_best = 0;
      }
    }
    if (since_best >= options.restart_after) {
      current = r.schedule;
      for (int k = 0; k < 3; ++k) mover.Apply(&current);
      current_outcome = Evaluate(model, current);
      if (!current_outcome.valid) {
        current = r.schedule;
        current_outcome = r.outcome;
      }
      since_best = 0;
    }
  }
  return r;
}

}  // namespace bodyspace::plan
