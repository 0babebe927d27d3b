#include "plan/cycle_schedule.h"

#include <algorithm>
#include <cmath>

namespace bodyspace::plan {

void CycleModel::Allocate() {
  const std::size_t np = parts.size(), nh = holes.size(), na = static_cast<std::size_t>(num_arms);
  pick.assign(na * np, {});
  place.assign(na * nh, {});
  transit.assign(na * np * nh, {});
}

void CycleModel::Bound() {
  auto bound = [](Phase* phase) {
    const std::vector<Eigen::Vector3d>& points =
        phase->motion.empty() ? phase->footprint : phase->motion;
    if (points.empty()) return;
    Eigen::Vector3d lo = points.front(), hi = points.front();
    for (const Eigen::Vector3d& p : points) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
    phase->centre = 0.5 * (lo + hi);
    phase->radius = 0.0;
    for (const Eigen::Vector3d& p : points) {
      phase->radius = std::max(phase->radius, (p - phase->centre).norm());
    }
  };
  for (auto& phases : pick) {
    for (Phase& p : phases) bound(&p);
  }
  for (Phase& p : transit) bound(&p);
  for (auto& phases : place) {
    for (Phase& p : phases) bound(&p);
  }
}

const CycleModel::Phase& CycleModel::PhaseOf(int arm, int part, int hole, int k) const {
  if (k < 2) return pick[PickIndex(arm, part)][k];
  if (k == 2) return transit[TransitIndex(arm, part, hole)];
  return place[PlaceIndex(arm, hole)][k - 3];
}

double CycleModel::Duration(int arm, int part, int hole) const {
  if (parts[part].kind != holes[hole].kind) return kNever;
  double d = 0.0;
  for (int k = 0; k < kPhases; ++k) d += PhaseOf(arm, part, hole, k).duration;
  return d;
}

namespace {
bool Near(const CycleModel::Footprint& x, const CycleModel::Footprint& y, double threshold) {
  const double t2 = threshold * threshold;
  for (const Eigen::Vector3d& u : x) {
    for (const Eigen::Vector3d& v : y) {
      if ((u - v).squaredNorm() < t2) return true;
    }
  }
  return false;
}
}  // namespace

bool CycleModel::Conflict(int a, int p, int h, int x, double x_start, int b, int q, int k, int y,
                          double y_start) const {
  if (a == b) return false;
  if (serialise_all) return true;
  const Phase& px = PhaseOf(a, p, h, x);
  const Phase& py = PhaseOf(b, q, k, y);
  if (px.radius >= 0.0 && py.radius >= 0.0 &&
      (px.centre - py.centre).norm() - px.radius - py.radius >= threshold)
    return false;
  const double from = std::max(x_start, y_start);
  const double to = std::min(x_start + px.duration, y_start + py.duration);
  // The samples of a motion within [from, to] (every point when it has none).
  auto within = [&](const Phase& phase, double start) {
    if (phase.motion.empty()) return phase.footprint;
    const int n = static_cast<int>(phase.motion.size() / 2);
    const int i0 = std::clamp(static_cast<int>(std::floor((from - start) / time_step)), 0, n - 1);
    const int i1 = std::clamp(static_cast<int>(std::ceil((to - start) / time_step)), 0, n - 1);
    return Footprint(phase.motion.begin() + 2 * i0, phase.motion.begin() + 2 * i1 + 2);
  };
  if (px.motion.empty() || py.motion.empty())
    return Near(within(px, x_start), within(py, y_start), threshold);
  const double t2 = threshold * threshold;
  const int nx = static_cast<int>(px.motion.size() / 2),
            ny = static_cast<int>(py.motion.size() / 2);
  for (double t = from; t <= to + 1e-9; t += time_step) {
    const int i = std::clamp(static_cast<int>(std::lround((t - x_start) / time_step)), 0, nx - 1);
    const int j = std::clamp(static_cast<int>(std::lround((t - y_start) / time_step)), 0, ny - 1);
    for (int u = 0; u < 2; ++u) {
      for (int v = 0; v < 2; ++v) {
        if ((px.motion[2 * i + u] - py.motion[2 * j + v]).squaredNorm() < t2) return true;
      }
    }
  }
  return false;
}

int CycleSchedule::size() const {
  int n = 0;
  for (const auto& list : arms) n += static_cast<int>(list.size());
  return n;
}

Dispatch::Dispatch(const CycleModel& model)
    : model_(&model),
      free_(model.num_arms, 0.0),
      last_(model.num_arms),
      has_last_(model.num_arms, 0) {}

TimedCycle Dispatch::Time(int a, const PlannedCycle& c) const {
  const CycleModel& model = *model_;
  constexpr int kPhases = CycleModel::kPhases;
  std::array<double, kPhases> from{}, length{};  // offsets from the cycle's start
  double offset = 0.0;
  for (int k = 0; k < kPhases; ++k) {
    from[k] = offset;
    length[k] = model.PhaseOf(a, c.part, c.hole, k).duration;
    offset += length[k];
  }
  double t = free_[a];
  for (bool moved = true; moved;) {
    moved = false;
    for (int b = 0; b < model.num_arms; ++b) {
      if (b == a || !has_last_[b]) continue;
      const TimedCycle& x = last_[b];
      if (x.end <= t + 1e-9) continue;
      for (int i = 0; i < kPhases; ++i) {
        const double x_from = i == 0 ? x.start : x.ends[i - 1], x_to = x.ends[i];
        if (x_to <= t + 1e-9) continue;
        for (int j = 0; j < kPhases; ++j) {
          const double y_from = t + from[j], y_to = y_from + length[j];
          if (x_to <= y_from + 1e-9 || y_to <= x_from + 1e-9) continue;
          if (!model.Conflict(b, x.cycle.part, x.cycle.hole, i, x_from, a, c.part, c.hole, j,
                              y_from))
            continue;
          t = x_to - from[j];
          moved = true;
        }
      }
    }
  }
  TimedCycle timed;
  timed.arm = a;
  timed.cycle = c;
  timed.start = t;
  for (int k = 0; k < kPhases; ++k) timed.ends[k] = t + from[k] + length[k];
  timed.end = timed.ends[kPhases - 1];
  timed.waited = t - free_[a];
  return timed;
}

void Dispatch::Commit(const TimedCycle& timed) {
  free_[timed.arm] = timed.end;
  last_[timed.arm] = timed;
  has_last_[timed.arm] = 1;
  makespan_ = std::max(makespan_, timed.end);
}

ScheduleOutcome Evaluate(const CycleModel& model, const CycleSchedule& schedule) {
  ScheduleOutcome out;
  const int na = model.num_arms;
  if (static_cast<int>(schedule.arms.size()) != na) {
    out.why = "the schedule has a list for " + std::to_string(schedule.arms.size()) +
              " arms, the model " + std::to_string(na);
    return out;
  }
  std::vector<char> part_used(model.parts.size(), 0), hole_used(model.holes.size(), 0);
  for (int a = 0; a < na; ++a) {
    for (const PlannedCycle& c : schedule.arms[a]) {
      if (c.part < 0 || c.part >= static_cast<int>(model.parts.size()) || c.hole < 0 ||
          c.hole >= static_cast<int>(model.holes.size())) {
        out.why = "a cycle names no slot of the model";
        return out;
      }
      if (part_used[c.part] || hole_used[c.hole]) {
        out.why = "part " + model.parts[c.part].id + " or hole " + model.holes[c.hole].name +
                  " is used twice";
        return out;
      }
      if (!model.Feasible(a, c.part, c.hole)) {
        out.why = "arm " + std::to_string(a) + " cannot take " + model.parts[c.part].id + " into " +
                  model.holes[c.hole].name;
        return out;
      }
      part_used[c.part] = hole_used[c.hole] = 1;
    }
  }
  Dispatch dispatch(model);
  std::vector<std::size_t> next(na, 0);
  for (;;) {
    int a = -1;
    for (int k = 0; k < na; ++k) {
      if (next[k] >= schedule.arms[k].size()) continue;
      if (a < 0 || dispatch.free(k) < dispatch.free(a)) a = k;
    }
    if (a < 0) break;
    const TimedCycle timed = dispatch.Time(a, schedule.arms[a][next[a]++]);
    dispatch.Commit(timed);
    out.wait += timed.waited;
    out.timed.push_back(timed);
  }
  out.makespan = dispatch.makespan();
  std::vector<int> filled(model.stands.size(), 0);
  for (std::size_t s = 0; s < model.stands.size(); ++s) filled[s] = model.stands[s].filled;
  for (const TimedCycle& t : out.timed) ++filled[model.holes[t.cycle.hole].stand];
  for (std::size_t s = 0; s < model.stands.size(); ++s) {
    out.completed += filled[s] == model.stands[s].holes ? 1 : 0;
  }
  out.insertions = static_cast<int>(out.timed.size());
  out.valid = true;
  return out;
}

bool Better(const ScheduleOutcome& x, const ScheduleOutcome& y) {
  if (x.valid != y.valid) return x.valid;
  if (x.insertions != y.insertions) return x.insertions > y.insertions;
  if (x.completed != y.completed) return x.completed > y.completed;
  return x.makespan < y.makespan - 1e-9;
}

}  // namespace bodyspace::plan
