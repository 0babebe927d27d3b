#include "plan/own_optimum.h"

#include <algorithm>
#include <bit>
#include <chrono>
#include <cstdint>
#include <sstream>
#include <unordered_map>

namespace bodyspace::plan {

bool OwnOptimumOptions::IsValid(std::string* error) const {
  const char* what = nullptr;
  if (max_parts < 1 || max_parts > 16) what = "max_parts: must be in [1, 16]";
  if (!(time_limit > 0.0)) what = "time_limit: must be > 0 s";
  if (max_nodes < 1) what = "max_nodes: must be >= 1";
  if (what != nullptr && error != nullptr) *error = what;
  return what == nullptr;
}

const char* ToString(OwnOptimumStatus status) {
  switch (status) {
    case OwnOptimumStatus::kNotRun:
      return "not-run";
    case OwnOptimumStatus::kOptimal:
      return "optimal";
    case OwnOptimumStatus::kTimeout:
      return "timeout";
    case OwnOptimumStatus::kTooLarge:
      return "too-large";
    case OwnOptimumStatus::kNothingToDo:
      return "nothing-to-do";
  }
  return "unknown";
}

std::string OwnOptimum::BriefReport() const {
  std::ostringstream s;
  s.precision(4);
  s << "own optimum " << ToString(status) << ": " << outcome.insertions << " insertions, "
    << outcome.completed << " stands, makespan " << outcome.makespan << " s (lower bound "
    << lower_bound << " s), " << nodes << " nodes in " << search_time << " s";
  return s.str();
}

namespace {

using Clock = std::chrono::steady_clock;

struct StateKey {
  std::uint32_t parts = 0;
  std::uint64_t holes = 0;
  std::uint32_t active = 0;
  bool operator==(const StateKey&) const = default;
};
struct StateKeyHash {
  std::size_t operator()(const StateKey& k) const {
    std::uint64_t h = k.holes * 0x9E3779B97F4A7C15ull;
    h ^= (static_cast<std::uint64_t>(k.parts) << 32 | k.active) + 0x7F4A7C15ull + (h << 6) +
         (h >> 2);
    return static_cast<std::size_t>(h);
  }
};

class Search {
 public:
  Search(const CycleModel& model, const OwnOptimumOptions& options)
      : model_(model), options_(options), start_(Clock::now()) {}

  OwnOptimum Run(const CycleSchedule& incumbent) {
    OwnOptimum r;
    best_outcome_ = Evaluate(model_, incumbent);
    if (best_outcome_.valid) {
      best_ = incumbent;
    } else {
      best_.arms.assign(model_.num_arms, {});
      best_outcome_ = Evaluate(model_, best_);
    }
    const int na = model_.num_arms;
    Dispatch dispatch(model_);
    const std::uint32_t all = na >= 32 ? ~0u : (1u << na) - 1u;
    root_bound_ = MakespanBound(dispatch, 0, all, 0);
    Dfs(dispatch, 0, 0, all);
    r.schedule = best_;
    r.outcome = best_outcome_;
    r.nodes = nodes_;
    r.search_time = std::chrono::duration<double>(Clock::now() - start_).count();
    if (stopped_) {
      r.status = OwnOptimumStatus::kTimeout;
      r.lower_bound = std::min(root_bound_, best_outcome_.makespan);
    } else {
      r.status = OwnOptimumStatus::kOptimal;
      r.lower_bound = best_outcome_.makespan;
    }
    return r;
  }

 private:
  // Parts left that an arm still working takes into a hole still free, per kind, and the
  // cheapest such cycle of each.
  struct Left {
    std::vector<int> parts_of_kind;
    std::vector<int> holes_of_kind;
    std::vector<double> cheapest;  // of the parts left
  };
  Left LeftOver(std::uint32_t parts, std::uint64_t holes, std::uint32_t active) const {
    Left l;
    int kinds = 0;
    for (const auto& p : model_.parts) kinds = std::max(kinds, p.kind + 1);
    for (const auto& h : model_.holes) kinds = std::max(kinds, h.kind + 1);
    l.parts_of_kind.assign(kinds, 0);
    l.holes_of_kind.assign(kinds, 0);
    for (std::size_t h = 0; h < model_.holes.size(); ++h) {
      if (!(holes >> h & 1u)) ++l.holes_of_kind[model_.holes[h].kind];
    }
    for (std::size_t p = 0; p < model_.parts.size(); ++p) {
      if (parts >> p & 1u) continue;
      double c = CycleModel::kNever;
      for (int a = 0; a < model_.num_arms; ++a) {
        if (!(active >> a & 1u)) continue;
        for (std::size_t h = 0; h < model_.holes.size(); ++h) {
          if (holes >> h & 1u) continue;
          c = std::min(c, model_.Duration(a, static_cast<int>(p), static_cast<int>(h)));
        }
      }
      if (c == CycleModel::kNever) continue;
      ++l.parts_of_kind[model_.parts[p].kind];
      l.cheapest.push_back(c);
    }
    std::sort(l.cheapest.begin(), l.cheapest.end());
    return l;
  }

  // The most insertions and completed stands the parts and holes left can still give.
  void Upper(const Left& l, std::uint64_t holes, int done, int* insertions, int* stands) const {
    *insertions = done;
    for (std::size_t k = 0; k < l.parts_of_kind.size(); ++k) {
      *insertions += std::min(l.parts_of_kind[k], l.holes_of_kind[k]);
    }
    std::vector<int> free_in(model_.stands.size(), 0);
    for (std::size_t h = 0; h < model_.holes.size(); ++h) {
      if (!(holes >> h & 1u)) ++free_in[model_.holes[h].stand];
    }
    *stands = 0;
    std::vector<std::vector<int>> by_kind(l.parts_of_kind.size());
    for (std::size_t s = 0; s < model_.stands.size(); ++s) {
      const int filled_now = model_.stands[s].holes - free_in[s];
      if (filled_now == model_.stands[s].holes) {
        ++*stands;
        continue;
      }
      int kind = -1;
      for (const auto& h : model_.holes) {
        if (h.stand == static_cast<int>(s)) kind = h.kind;
      }
      if (kind >= 0) by_kind[kind].push_back(free_in[s]);
    }
    for (std::size_t k = 0; k < by_kind.size(); ++k) {
      std::sort(by_kind[k].begin(), by_kind[k].end());
      int left = l.parts_of_kind[k];
      for (int need : by_kind[k]) {
        if (need > left) break;
        left -= need;
        ++*stands;
      }
    }
  }

  double MakespanBound(const Dispatch& d, std::uint32_t parts, std::uint32_t active,
                       std::uint64_t holes) const {
    const Left l = LeftOver(parts, holes, active);
    const int needed = best_outcome_.insertions - std::popcount(parts);
    double bound = d.makespan();
    if (needed <= 0) return bound;
    if (static_cast<int>(l.cheapest.size()) < needed) return CycleModel::kNever;
    double work = 0.0;
    for (int k = 0; k < needed; ++k) work += l.cheapest[k];
    double free_sum = 0.0, earliest = CycleModel::kNever;
    int n = 0;
    for (int a = 0; a < model_.num_arms; ++a) {
      if (!(active >> a & 1u)) continue;
      free_sum += d.free(a);
      earliest = std::min(earliest, d.free(a));
      ++n;
    }
    if (n == 0) return CycleModel::kNever;
    return std::max({bound, (free_sum + work) / n, earliest + l.cheapest.front()});
  }

  bool Dominated(const StateKey& key, const Dispatch& d) {
    auto& entries = memo_[key];
    const int na = model_.num_arms;
    for (const Dispatch& e : entries) {
      bool no_worse = true;
      for (int b = 0; b < na && no_worse; ++b) {
        if (e.free(b) > d.free(b) + 1e-12) no_worse = false;
        const TimedCycle* el = e.last(b);
        if (!no_worse || el == nullptr) continue;
        double others = CycleModel::kNever;
        for (int a = 0; a < na; ++a) {
          if (a != b && (key.active >> a & 1u)) others = std::min(others, e.free(a));
        }
        if (el->end <= others + 1e-12) continue;  // it can overlap nothing to come
        const TimedCycle* sl = d.last(b);
        no_worse = sl != nullptr && sl->cycle == el->cycle && el->start <= sl->start + 1e-12;
      }
      if (no_worse) return true;
    }
    if (entries.size() < kEntriesPerState && memo_size_ < kMaxMemo) {
      entries.push_back(d);
      ++memo_size_;
    }
    return false;
  }

  void Leaf(const Dispatch& d) {
    CycleSchedule s;
    s.arms.assign(model_.num_arms, {});
    for (const auto& [arm, cycle] : path_) s.arms[arm].push_back(cycle);
    ScheduleOutcome o = Evaluate(model_, s);
    (void)d;
    if (Better(o, best_outcome_)) {
      best_ = std::move(s);
      best_outcome_ = std::move(o);
    }
  }

  void Dfs(const Dispatch& d, std::uint32_t parts, std::uint64_t holes, std::uint32_t active) {
    if (stopped_) return;
    if (++nodes_ >= options_.max_nodes ||
        ((nodes_ & 1023) == 0 &&
         std::chrono::duration<double>(Clock::now() - start_).count() > options_.time_limit)) {
      stopped_ = true;
      return;
    }
    const int done = std::popcount(parts);
    const Left left = LeftOver(parts, holes, active);
    int ub_insertions = 0, ub_stands = 0;
    Upper(left, holes, done, &ub_insertions, &ub_stands);
    if (ub_insertions < best_outcome_.insertions) return;
    if (ub_insertions == best_outcome_.insertions) {
      if (ub_stands < best_outcome_.completed) return;
      if (ub_stands == best_outcome_.completed &&
          MakespanBound(d, parts, active, holes) >= best_outcome_.makespan - 1e-9)
        return;
    }
    if (Dominated({parts, holes, active}, d)) return;
    int a = -1;
    for (int k = 0; k < model_.num_arms; ++k) {
      if ((active >> k & 1u) && (a < 0 || d.free(k) < d.free(a))) a = k;
    }
    if (a < 0) {
      Leaf(d);
      return;
    }
    std::vector<TimedCycle> children;
    for (std::size_t p = 0; p < model_.parts.size(); ++p) {
      if (parts >> p & 1u) continue;
      for (std::size_t h = 0; h < model_.holes.size(); ++h) {
        if (holes >> h & 1u) continue;
        if (!model_.Feasible(a, static_cast<int>(p), static_cast<int>(h))) continue;
        children.push_back(d.Time(a, {static_cast<int>(p), static_cast<int>(h)}));
      }
    }
    std::sort(children.begin(), children.end(),
              [](const TimedCycle& x, const TimedCycle& y) { return x.end < y.end; });
    for (const TimedCycle& c : children) {
      Dispatch next = d;
      next.Commit(c);
      path_.emplace_back(a, c.cycle);
      Dfs(next, parts | 1u << c.cycle.part, holes | std::uint64_t{1} << c.cycle.hole, active);
      path_.pop_back();
      if (stopped_) return;
    }
    // The arm stops for good: the others may do the rest sooner than with it in their way.
    Dfs(d, parts, holes, active & ~(1u << a));
  }

  static constexpr std::size_t kEntriesPerState = 12;
  static constexpr std::size_t kMaxMemo = 400'000;

  const CycleModel& model_;
  const OwnOptimumOptions& options_;
  Clock::time_point start_;
  CycleSchedule best_;
  ScheduleOutcome best_outcome_;
  std::vector<std::pair<int, PlannedCycle>> path_;
  std::unordered_map<StateKey, std::vector<Dispatch>, StateKeyHash> memo_;
  std::size_t memo_size_ = 0;
  double root_bound_ = 0.0;
  long nodes_ = 0;
  bool stopped_ = false;
};

}  // namespace

OwnOptimum SolveOwnOptimum(const CycleModel& model, const CycleSchedule& incumbent,
                           const OwnOptimumOptions& options) {
  OwnOptimum r;
  const auto start = Clock::now();
  if (static_cast<int>(model.parts.size()) > options.max_parts || model.holes.size() > 64 ||
      model.num_arms > 31) {
    r.status = OwnOptimumStatus::kTooLarge;
    r.schedule = incumbent;
    r.outcome = Evaluate(model, incumbent);
    return r;
  }
  bool any = false;
  for (int a = 0; a < model.num_arms && !any; ++a) {
    for (std::size_t p = 0; p < model.parts.size() && !any; ++p) {
      for (std::size_t h = 0; h < model.holes.size() && !any; ++h) {
        any = model.Feasible(a, static_cast<int>(p), static_cast<int>(h));
      }
    }
  }
  if (!any) {
    r.status = OwnOptimumStatus::kNothingToDo;
    r.schedule.arms.assign(model.num_arms, {});
    r.outcome = Evaluate(model, r.schedule);
    r.search_time = std::chrono::duration<double>(Clock::now() - start).count();
    return r;
  }
  Search search(model, options);
  return search.Run(incumbent);
}

}  // namespace bodyspace::plan
