#include "plan/cycle_schedule.h"

#include <algorithm>

namespace bodyspace::plan {

void CycleModel::Allocate() {
  const std::size_t np = parts.size(), nh = holes.size(), na = static_cast<std::size_t>(num_arms);
  pick.assign(na * np, kNever);
  place.assign(na * nh, kNever);
  transit.assign(na * np * nh, kNever);
  pick_footprint.assign(na * np, {});
  place_footprint.assign(na * nh, {});
  transit_footprint.assign(na * np * nh, {});
}

double CycleModel::Duration(int arm, int part, int hole) const {
  if (parts[part].kind != holes[hole].kind) return kNever;
  const double d = pick[PickIndex(arm, part)] + transit[TransitIndex(arm, part, hole)] +
                   place[PlaceIndex(arm, hole)];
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

bool CycleModel::Conflict(int a, int p, int h, int x_half, int b, int q, int k, int y_half) const {
  if (a == b) return false;
  if (serialise_all) return true;
  auto footprints = [&](int arm, int part, int hole, int half) {
    std::vector<const Footprint*> f;
    if (half == 0) {
      f.push_back(&pick_footprint[PickIndex(arm, part)]);
    } else {
      f.push_back(&transit_footprint[TransitIndex(arm, part, hole)]);
      f.push_back(&place_footprint[PlaceIndex(arm, hole)]);
    }
    return f;
  };
  for (const Footprint* x : footprints(a, p, h, x_half)) {
    for (const Footprint* y : footprints(b, q, k, y_half)) {
      if (Near(*x, *y, threshold)) return true;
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
  const double pick = model.PickDuration(a, c.part);
  const double duration = model.Duration(a, c.part, c.hole);
  const double y_off[2] = {0.0, pick}, y_len[2] = {pick, duration - pick};
  double t = free_[a];
  for (bool moved = true; moved;) {
    moved = false;
    for (int b = 0; b < model.num_arms; ++b) {
      if (b == a || !has_last_[b]) continue;
      const TimedCycle& x = last_[b];
      if (x.end <= t + 1e-9) continue;
      const double x_from[2] = {x.start, x.pick_end}, x_to[2] = {x.pick_end, x.end};
      for (int i = 0; i < 2; ++i) {
        for (int j = 0; j < 2; ++j) {
          const double y_from = t + y_off[j], y_to = y_from + y_len[j];
          if (x_to[i] <= y_from + 1e-9 || y_to <= x_from[i] + 1e-9) continue;
          if (!model.Conflict(b, x.cycle.part, x.cycle.hole, i, a, c.part, c.hole, j)) continue;
          t = x_to[i] - y_off[j];
          moved = true;
        }
      }
    }
  }
  TimedCycle timed;
  timed.arm = a;
  timed.cycle = c;
  timed.start = t;
  timed.pick_end = t + pick;
  timed.end = t + duration;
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
        out.why = "arm " + std::to_string(a) + " cannot take " + model.parts[c.part].id +
                  " into " + model.holes[c.hole].name;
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
