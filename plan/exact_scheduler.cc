#include "plan/exact_scheduler.h"

#include <algorithm>
#include <bit>
#include <chrono>
#include <cstdint>
#include <limits>
#include <map>
#include <sstream>

#include "io/error.h"

namespace bodyspace::plan {

bool ExactSchedulerOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& what) {
    if (error != nullptr) *error = what;
    return false;
  };
  std::string nested;
  if (!cell.IsValid(&nested)) return fail("cell." + nested);
  if (max_parts < 1 || max_parts > 16) return fail("max_parts: must be in [1, 16]");
  if (!(time_limit > 0.0)) return fail("time_limit: must be > 0 s");
  if (max_nodes < 1) return fail("max_nodes: must be >= 1");
  return true;
}

const char* ToString(ExactStatus status) {
  switch (status) {
    case ExactStatus::kNotRun:
      return "not-run";
    case ExactStatus::kOptimal:
      return "optimal";
    case ExactStatus::kTimeout:
      return "timeout";
    case ExactStatus::kTooLarge:
      return "too-large";
    case ExactStatus::kNothingToDo:
      return "nothing-to-do";
    case ExactStatus::kInvalidOptions:
      return "invalid-options";
  }
  return "unknown";
}

std::string ExactSummary::BriefReport() const {
  std::ostringstream s;
  s.precision(4);
  s << "exact " << ToString(status) << ": " << insertions << " insertions, " << completed_stands
    << " stands completed, " << relocations << " relocations, makespan " << makespan
    << " s (lower bound " << lower_bound << " s), " << nodes << " nodes in " << search_time << " s";
  if (!message.empty()) s << "; " << message;
  return s.str();
}

namespace {

using Clock = std::chrono::steady_clock;

// A branch: a task and its cycles.
struct Option {
  CellTask task;
  // A relocation is a branch only while its arm may use no free hole for the part (the
  // baseline's rule): the holes of the arm's direct options for the part.
  std::vector<int> direct_holes;
  std::vector<const MotionCycle*> cycles;
  double work = 0.0;  // s, summed cycle durations
};

struct Score {
  int insertions = -1;
  int completed = -1;
  double makespan = std::numeric_limits<double>::infinity();
  // Strictly better than `o`.
  bool Beats(const Score& o) const {
    if (insertions != o.insertions) return insertions > o.insertions;
    if (completed != o.completed) return completed > o.completed;
    return makespan < o.makespan - 1e-9;
  }
};

struct Memo {
  std::vector<double> arm_free;
  double mutex_free = 0.0;
  double last = 0.0;
};

class Search {
 public:
  Search(EngineeredCell& cell, const ExactSchedulerOptions& options,
         const std::set<std::string>& excluded)
      : cell_(cell), options_(options), n_(cell.num_arms()) {
    const auto& parts = cell.parts();
    const int np = static_cast<int>(parts.size());
    const int nh = static_cast<int>(cell.holes().size());
    options_by_part_.assign(np, {});
    min_work_.assign(np, std::numeric_limits<double>::infinity());
    std::string why;
    for (int p = 0; p < np; ++p) {
      for (int a = 0; a < n_; ++a) {
        if (excluded.count(AssemblyProblem::Key(cell.ArmName(a), parts[p].id))) continue;
        if (!cell.UsablePart(a, p)) continue;
        std::vector<int> direct;
        for (int h = 0; h < nh; ++h) {
          if (!cell.UsableHole(a, h, *parts[p].kind)) continue;
          if (Add(p, CellTask{a, p, h, -1}, {})) direct.push_back(h);
        }
        // Relocation while the arm may use none of these holes (decided per node).
        if (!cell.HandoverReached(a)) continue;
        for (int b = 0; b < n_; ++b) {
          if (b == a || !cell.HandoverReached(b)) continue;
          if (excluded.count(AssemblyProblem::Key(cell.ArmName(b), parts[p].id))) continue;
          for (int h = 0; h < nh; ++h) {
            if (cell.UsableHole(b, h, *parts[p].kind)) Add(p, CellTask{a, p, h, b}, direct);
          }
        }
      }
    }
    for (int h = 0; h < nh; ++h) {
      if (cell.holes()[h].filled) initially_taken_ |= (uint64_t{1} << h);
    }
  }

  bool TooManyHoles() const { return cell_.holes().size() > 64; }
  int PlaceableParts() const {
    int k = 0;
    for (const auto& o : options_by_part_) k += !o.empty();
    return k;
  }

  void Run(ExactSummary* out) {
    start_ = Clock::now();
    CellClock clock;
    clock.arm_free.assign(n_, 0.0);
    std::vector<CellTask> path;
    root_bound_ = Bound(0, initially_taken_, clock, 0.0);
    Dfs(0, initially_taken_, clock, 0.0, 0, &path);
    out->nodes = nodes_;
    out->search_time = std::chrono::duration<double>(Clock::now() - start_).count();
    out->lower_bound = stopped_ ? root_bound_.makespan : best_.makespan;
    out->status = stopped_ ? ExactStatus::kTimeout : ExactStatus::kOptimal;
    if (best_.insertions < 0) best_ = Score{0, Completed(initially_taken_), 0.0};
    out->insertions = best_.insertions;
    out->completed_stands = best_.completed;
    out->makespan = best_.makespan;
    best_tasks_out_ = best_tasks_;
  }
  const std::vector<CellTask>& best_tasks() const { return best_tasks_out_; }

 private:
  bool Add(int p, const CellTask& t, std::vector<int> direct_holes) {
    Option o;
    o.task = t;
    o.direct_holes = std::move(direct_holes);
    std::string why;
    if (!cell_.TaskCycles(t, &o.cycles, &why)) return false;
    for (const MotionCycle* c : o.cycles) o.work += c->duration;
    min_work_[p] = std::min(min_work_[p], o.work);
    options_by_part_[p].push_back(std::move(o));
    return true;
  }

  int Completed(uint64_t taken) const {
    int k = 0;
    for (const EngineeredCell::Stand& s : cell_.stands()) {
      bool full = true;
      for (int h : s.holes) full = full && (taken >> h & 1);
      k += full;
    }
    return k;
  }

  // An optimistic score of every completion of this state.
  Score Bound(uint32_t done, uint64_t taken, const CellClock& clock, double last) const {
    Score s;
    const int np = static_cast<int>(options_by_part_.size());
    std::map<std::string, std::vector<double>> works;  // per kind: the remaining parts' cheapest
    std::map<std::string, int> free_holes;
    for (int p = 0; p < np; ++p) {
      if (done >> p & 1 || options_by_part_[p].empty()) continue;
      works[cell_.parts()[p].kind->name].push_back(min_work_[p]);
    }
    for (int h = 0; h < static_cast<int>(cell_.holes().size()); ++h) {
      if (!(taken >> h & 1)) ++free_holes[cell_.holes()[h].accepts];
    }
    int insert = std::popcount(taken & ~initially_taken_);
    double work = 0.0, cheapest = std::numeric_limits<double>::infinity();
    std::map<std::string, int> to_place;
    for (auto& [kind, w] : works) {
      const int k = std::min(static_cast<int>(w.size()), free_holes[kind]);
      std::sort(w.begin(), w.end());
      for (int i = 0; i < k; ++i) work += w[i];
      if (k > 0) cheapest = std::min(cheapest, w[0]);
      insert += k;
      to_place[kind] = k;
    }
    s.insertions = insert;
    // Stands that could still be completed: per kind, the open ones with the fewest free holes
    // first, as long as the parts to place last.
    int completed = 0;
    std::map<std::string, std::vector<int>> open;
    for (const EngineeredCell::Stand& st : cell_.stands()) {
      int free = 0;
      for (int h : st.holes) free += !(taken >> h & 1);
      if (free == 0) {
        ++completed;
      } else {
        open[st.accepts].push_back(free);
      }
    }
    for (auto& [kind, frees] : open) {
      std::sort(frees.begin(), frees.end());
      int budget = to_place[kind];
      for (int f : frees) {
        if (f > budget) break;
        budget -= f;
        ++completed;
      }
    }
    s.completed = completed;
    double ms = 0.0, sum = 0.0, earliest = std::numeric_limits<double>::infinity();
    for (int a = 0; a < n_; ++a) {
      ms = std::max(ms, clock.arm_free[a]);
      const double from = std::max(clock.arm_free[a], last);
      sum += from;
      earliest = std::min(earliest, from);
    }
    if (work > 0.0) {
      ms = std::max(ms, (sum + work) / n_);
      ms = std::max(ms, earliest + cheapest);
    }
    s.makespan = ms;
    return s;
  }

  bool Dominated(uint32_t done, uint64_t taken, const CellClock& clock, double last) {
    auto& list = memo_[{done, taken}];
    for (const Memo& m : list) {
      bool worse = m.mutex_free <= clock.mutex_free + 1e-9 && m.last <= last + 1e-9;
      for (int a = 0; a < n_ && worse; ++a) worse = m.arm_free[a] <= clock.arm_free[a] + 1e-9;
      if (worse) return true;
    }
    if (list.size() < 16) list.push_back({clock.arm_free, clock.mutex_free, last});
    return false;
  }

  void Dfs(uint32_t done, uint64_t taken, const CellClock& clock, double last, int index,
           std::vector<CellTask>* path) {
    if (stopped_) return;
    if ((++nodes_ & 1023) == 0) {
      const double t = std::chrono::duration<double>(Clock::now() - start_).count();
      if (t > options_.time_limit || nodes_ > options_.max_nodes) {
        stopped_ = true;
        return;
      }
    }
    const Score here{std::popcount(taken & ~initially_taken_), Completed(taken),
                     *std::max_element(clock.arm_free.begin(), clock.arm_free.end())};
    if (here.Beats(best_)) {
      best_ = here;
      best_tasks_ = *path;
    }
    const Score bound = Bound(done, taken, clock, last);
    if (!bound.Beats(best_)) return;
    if (Dominated(done, taken, clock, last)) return;

    struct Child {
      const Option* option;
      CellClock clock;
      double end;
      double start;
    };
    std::vector<Child> children;
    const int np = static_cast<int>(options_by_part_.size());
    for (int p = 0; p < np; ++p) {
      if (done >> p & 1) continue;
      for (const Option& o : options_by_part_[p]) {
        if (taken >> o.task.hole & 1) continue;
        bool direct_free = false;
        for (int h : o.direct_holes) direct_free = direct_free || !(taken >> h & 1);
        if (direct_free) continue;  // the arm still has a hole of its own for the part
        const double free = clock.arm_free[o.task.arm];
        if (free < last - 1e-9) continue;  // arms take tasks in the order they are free
        Child c{&o, clock, 0.0, free};
        double ready = 0.0;
        int ready_from = -1, k = index;
        for (const MotionCycle* m : o.cycles) {
          const Dispatched d = EngineeredCell::Dispatch(*m, k++, ready, ready_from, &c.clock);
          ready = d.release_end;
          ready_from = k - 1;
          c.end = std::max(c.end, d.end);
        }
        children.push_back(std::move(c));
      }
    }
    std::sort(children.begin(), children.end(),
              [](const Child& x, const Child& y) { return x.end < y.end; });
    for (const Child& c : children) {
      path->push_back(c.option->task);
      Dfs(done | (uint32_t{1} << c.option->task.part), taken | (uint64_t{1} << c.option->task.hole),
          c.clock, c.start, index + static_cast<int>(c.option->cycles.size()), path);
      path->pop_back();
      if (stopped_) return;
    }
  }

  EngineeredCell& cell_;
  const ExactSchedulerOptions& options_;
  const int n_;
  std::vector<std::vector<Option>> options_by_part_;
  std::vector<double> min_work_;
  uint64_t initially_taken_ = 0;
  Clock::time_point start_;
  long nodes_ = 0;
  bool stopped_ = false;
  Score best_;
  Score root_bound_;
  std::vector<CellTask> best_tasks_, best_tasks_out_;
  std::map<std::pair<uint32_t, uint64_t>, std::vector<Memo>> memo_;
};

}  // namespace

ExactSummary SolveExact(const hw::Cell& cell, const io::Scene& scene,
                        const ExactSchedulerOptions& options,
                        const std::set<std::string>& excluded) {
  ExactSummary out;
  std::string error;
  if (!options.IsValid(&error)) {
    out.status = ExactStatus::kInvalidOptions;
    out.message = error;
    return out;
  }
  EngineeredCell ecell(cell, scene, options.cell);
  out.parts = static_cast<int>(ecell.parts().size());
  if (out.parts > options.max_parts) {
    out.status = ExactStatus::kTooLarge;
    out.message = std::to_string(out.parts) + " parts, more than max_parts " +
                  std::to_string(options.max_parts);
    return out;
  }
  Search search(ecell, options, excluded);
  if (search.TooManyHoles()) {
    out.status = ExactStatus::kTooLarge;
    out.message = "more than 64 holes";
    return out;
  }
  if (search.PlaceableParts() == 0) {
    out.status = ExactStatus::kNothingToDo;
    out.message = "no part can be placed";
    return out;
  }
  search.Run(&out);
  std::string why;
  if (!ScheduleTasks(ecell, search.best_tasks(), &out.schedule, &why)) {
    throw Error("exact scheduler: the best schedule cannot be rebuilt: " + why);
  }
  out.plan = ScheduleToPlan(ecell, scene, out.schedule);
  out.plan.status = PlanStatus::kComplete;
  out.relocations = out.plan.relocations;
  if (!out.proven()) {
    out.message = "stopped at the limit (" + std::to_string(options.time_limit) + " s or " +
                  std::to_string(options.max_nodes) + " nodes)";
  }
  return out;
}

}  // namespace bodyspace::plan
