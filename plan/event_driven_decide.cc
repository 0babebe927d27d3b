#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "io/error.h"
#include "io/stable_sort.h"
#include "io/statistics.h"
#include "plan/event_driven_session.h"

namespace bodyspace::plan::event_driven {

double Session::Score(int a, const Part& p) const {
  learn::Points3 input(1, 3);
  input.row(0) = (p.position + Eigen::Vector3d(0, 0, 0.5 * p.kind->height)).transpose();
  const Eigen::VectorXd x = activity_.PerInput(space_.models(a).map, input).col(0);
  return x.dot(space_.models(a).reward.values());
}

std::optional<Session::Choice> Session::NextPlanned(int a, Decision* decision) {
  if (planned_.empty()) return std::nullopt;
  while (!planned_[a].empty()) {
    const auto [i, h] = planned_[a].front();
    planned_[a].pop_front();
    reserved_[i] = 0;
    Part& p = parts_[i];
    if (!p.on_tray || p.claimed || holes_[h].taken || problem_.Excluded(Name(a), p.id) ||
        problem_.ExcludedPlacement(Name(a), p.id, holes_[h].geometry.name))
      continue;
    std::string why;
    bool part_side = false;
    auto c = PlanCycle(a, p, InsertionPoint(holes_[h], p), h, &why, &part_side);
    if (!c) {
      p.last_failure = why;
      continue;
    }
    // The field's ranking for the record (the paper's Fig. 6): the schedule decided.
    for (const auto& [score, k] : Ranked(a, false))
      decision->ranking.push_back({parts_[k].id, score});
    return Choice{i, h, -1, Score(a, p), std::move(*c)};
  }
  return std::nullopt;
}

std::vector<std::pair<double, int>> Session::Ranked(int a, bool skip_reserved) const {
  std::vector<std::pair<double, int>> ranked;
  for (int i = 0; i < static_cast<int>(parts_.size()); ++i) {
    const Part& p = parts_[i];
    if (!p.on_tray || p.claimed || problem_.Excluded(Name(a), p.id)) continue;
    if (skip_reserved && !reserved_.empty() && reserved_[i]) continue;
    if (!InSpace(a, GraspPoint(p))) continue;
    ranked.push_back({Score(a, p), i});
  }
  std::sort(ranked.begin(), ranked.end(), [](const auto& x, const auto& y) {
    return x.first != y.first ? x.first > y.first : x.second < y.second;
  });
  return ranked;
}

std::optional<Session::Choice> Session::Decide(int a, Decision* decision) {
  if (auto planned = NextPlanned(a, decision)) return planned;
  const std::vector<std::pair<double, int>> ranked = Ranked(a, true);
  for (const auto& [score, i] : ranked) decision->ranking.push_back({parts_[i].id, score});
  for (const auto& entry : ranked) {
    // Not a structured binding: clang before 16 cannot capture one in the lambda below.
    const double score = entry.first;
    const int i = entry.second;
    Part& p = parts_[i];
    if (!ReachPoint(a, GraspPoint(p), GraspPrecision(p)).ok) continue;
    std::vector<int> fallback;
    std::vector<int> holes = Holes(a, p, &fallback);
    const bool relocate_first = holes.empty() && options_.relocation;
    auto try_holes = [&](const std::vector<int>& list) -> std::optional<Choice> {
      int tries = 0;
      for (int h : list) {
        if (++tries > 3) break;
        std::string why;
        bool part_side = false;
        auto c = PlanCycle(a, p, InsertionPoint(holes_[h], p), h, &why, &part_side);
        if (c) return Choice{i, h, -1, score, std::move(*c)};
        p.last_failure = why;
        if (part_side) break;
      }
      return std::nullopt;
    };
    if (auto c = try_holes(holes)) return c;
    if (relocate_first && !SomeArmDoesItDirectly(p, a)) {
      if (auto c = Relocation(a, i, score)) return c;
    }
    // A fallback hole starts a stand the parts left cannot complete: leave the part to an
    // arm that completes one with it, until no arm has anything else to do.
    if (options_.keep_stands_completable && !spoiling_allowed_ && SomeArmCompletesWithIt(p, a))
      continue;
    if (auto c = try_holes(fallback)) return c;
  }
  return std::nullopt;
}

std::optional<Session::Choice> Session::Relocation(int a, int i, double score) {
  Part& p = parts_[i];
  const std::vector<learn::ObjectFootprint> footprints =
      learn::FootprintsOf(CurrentScene(&p), space_.cell().catalogue());
  const learn::SpaceMap& map = space_.models(a).map;
  for (int b = 0; b < space_.num_arms(); ++b) {
    if (b == a || problem_.Excluded(Name(b), p.id)) continue;
    std::vector<int> fallback;
    std::vector<int> holes = Holes(b, p, &fallback);
    if (holes.empty()) holes = fallback;
    if (holes.empty()) continue;
    // The empty area of the shared workspace (the paper's criterion: no object within the
    // gripper's width, here also a footprint clearance). The paper's emptiest neuron lies on
    // the region's rim, where the other arm's reach ends, so the place is searched for near
    // the way from the part to the hole the other arm is to fill instead, among neurons of
    // the map's lower layer (a neuron high above the tray says that the arm reaches there,
    // not down on the tray below it). A place either arm's body model does not reach is
    // struck off.
    std::vector<int> candidates;
    for (int n : shared_[a][b].neurons) {
      if (map.weight(n).z() <= kLowerLayer) candidates.push_back(n);
    }
    // The hand-over point walks along the way from the part to the hole: it starts halfway
    // and, when one arm's anticipation stays short of a place, moves towards that arm by how
    // far it stayed (the maps' shared region is wider than where both reach the tray with
    // a vertical gripper, so the midpoint is often beyond one of them).
    const Eigen::Vector2d from = p.position.head<2>();
    const Eigen::Vector2d goal = holes_[holes.front()].geometry.top.head<2>();
    const Eigen::Vector2d way = goal - from;
    const double length = std::max(way.norm(), 1e-6);
    double along = 0.5 * length;
    const io::TrayDescription& tray = space_.cell().tray();
    const double edge = 0.5 * p.kind->diameter + 0.01;
    std::optional<Cycle> c;
    bool admissible = false;
    // The paper's rule, when chosen, first; the aim line when it finds no place that both
    // arms reach and that PMP plans into (the least activated places can all lie where one
    // arm's reach ends).
    const bool by_activity = options_.hand_over == AssemblyPlannerOptions::HandOver::kLeastActivity;
    // The place must let both grippers open and descend: T is the wider opening, the gap the
    // wider palm (the cell file's grippers).
    learn::EmptyAreaOptions area_options = options_.empty_area;
    const io::GripperDescription& giver = space_.arm(a).description.gripper;
    const io::GripperDescription& taker = space_.arm(b).description.gripper;
    area_options.gripper_width = std::max(giver.opening, taker.opening);
    area_options.clearance = std::max(giver.palm_half_width, taker.palm_half_width);
    for (int rule = by_activity ? 0 : 1; rule < 2 && !c; ++rule) {
      const bool least_activity = rule == 0;
      std::vector<char> tried(candidates.size(), 0);
      along = 0.5 * length;
      for (int tries = 0; !c && tries < kRelocationTries;) {
        int best = -1;
        learn::EmptyArea area;
        if (least_activity) {
          // The paper's rule: the least activated admissible neuron of the whole shared region
          // (of those not tried yet).
          std::vector<int> left;
          for (int k = 0; k < static_cast<int>(candidates.size()); ++k) {
            if (!tried[k]) left.push_back(candidates[k]);
          }
          if (left.empty()) break;
          area = learn::FindEmptyArea(map, left, footprints, area_options);
          if (!area.found()) break;
          for (int k = 0; k < static_cast<int>(candidates.size()); ++k) {
            if (candidates[k] == area.neuron) best = k;
          }
          if (best < 0) break;
          tried[best] = 1;
        } else {
          const Eigen::Vector2d aim = from + way * (along / length);
          double best_d = std::numeric_limits<double>::infinity();
          for (int k = 0; k < static_cast<int>(candidates.size()); ++k) {
            if (tried[k]) continue;
            const double dk = (map.weight(candidates[k]).head<2>() - aim).norm();
            if (dk < best_d) best_d = dk, best = k;
          }
          if (best < 0) break;
          tried[best] = 1;
          area = learn::FindEmptyArea(map, std::vector<int>{candidates[best]}, footprints,
                                      area_options);
          if (!area.found()) continue;
        }
        io::SceneObject spot;
        spot.position = Eigen::Vector3d(area.position.x(), area.position.y(), 0.0);
        if ((spot.position.head<2>().array() < tray.min_xy.array() + edge).any() ||
            (spot.position.head<2>().array() > tray.max_xy.array() - edge).any()) {
          continue;
        }
        admissible = true;
        ++tries;
        const Eigen::Vector3d put = hw::GraspPointOf(spot, *p.kind);
        const ReachEntry& by_a = ReachPoint(a, put);
        const ReachEntry& by_b = ReachPoint(b, put);
        if (!by_a.ok || !by_b.ok) {
          if (!by_a.ok) {
            p.last_failure =
                "relocation: " + Name(a) + " does not reach the empty area: " + by_a.why;
          } else {
            p.last_failure = Name(b) + " would not reach the empty area: " + by_b.why;
          }
          // Towards the arm that stays short; when both do, the point stays and the next-nearest
          // neuron is tried.
          const double shift = std::max(by_a.ok ? 0.0 : by_a.miss, by_b.ok ? 0.0 : by_b.miss);
          if (by_a.ok != by_b.ok) {
            along = std::clamp(along + (by_b.ok ? -1.0 : 1.0) * std::max(shift, 0.01), 0.0, length);
          }
          continue;
        }
        std::string why;
        bool part_side = false;
        c = PlanCycle(a, p, put, -1, &why, &part_side);
        if (!c) p.last_failure = "relocation: " + why;
      }
    }
    if (!admissible) p.last_failure = "no empty area shared with " + Name(b);
    if (!c) continue;
    return Choice{i, -1, b, score, std::move(*c)};
  }
  return std::nullopt;
}

bool Session::DecideAndCommit(int a, PlanResult* result) {
  Decision decision;
  decision.arm = a;
  decision.time = builder_.Now(Name(a));
  std::optional<Choice> choice = Decide(a, &decision);
  if (!choice) return false;
  Part& part = parts_[choice->part];
  const Cycle& cycle = choice->cycle;

  // When the arm may start: the part must be there, and no anticipated collision.
  double t = builder_.Now(Name(a));
  int wait_arm = -1, wait_step = -1;
  std::string wait_reason;
  if (part.after_arm >= 0 && part.after_time > t) {
    t = part.after_time;
    wait_arm = part.after_arm;
    wait_step = part.after_step;
    wait_reason = "part";
  }
  cycles_.push_back(std::make_unique<Cycle>(cycle));
  const PredictedMotion* mine = &cycles_.back()->predicted;
  for (bool moved = true; moved;) {
    moved = false;
    for (const Placed& other : placed_) {
      if (other.arm == a) continue;
      if (other.t_end <= t + 1e-9 || other.t_start >= t + cycle.duration - 1e-9) continue;
      bool conflict = options_.serialise_all;
      if (!conflict) {
        double when = 0.0;
        Eigen::Vector3d pa, pb;
        const double d =
            checker_.Clearance(*mine, t, *other.predicted, other.t_start, &when, &pa, &pb);
        conflict = d < checker_.options().threshold;
        if (conflict) decision.conflicts.push_back(0.5 * (pa + pb));
      }
      if (conflict) {
        // Not necessarily until the other is home: until the end of its first step after
        // which the whole of this motion keeps clear of the rest of the other's. The wait is
        // on that step's end, an event both controllers see, not on a clock.
        int step = other.last_step;
        if (!options_.serialise_all && options_.wait_for_step) {
          const io::ArmProgram& steps = builder_.ArmSteps(Name(other.arm));
          for (int k = other.first_step; k < other.last_step; ++k) {
            const double end = steps.steps[k].t_end;
            if (end <= t + 1e-9) continue;
            if (checker_.Clearance(*mine, end, *other.predicted, other.t_start) >=
                checker_.options().threshold) {
              step = k;
              break;
            }
          }
        }
        t = builder_.ArmSteps(Name(other.arm)).steps[step].t_end;
        wait_arm = other.arm;
        wait_step = step;
        wait_reason = options_.serialise_all ? "serial" : "collision";
        moved = true;
      }
    }
  }

  SubTask s;
  s.arm = a;
  s.arm_name = Name(a);
  s.part = part.id;
  s.decided_at = decision.time;
  s.score = choice->score;
  s.grasp_tcp = cycle.grasp_tcp;
  s.release_tcp = cycle.release_tcp;
  s.anticipated_tcp = cycle.anticipated_tcp;
  s.first_step = static_cast<int>(builder_.ArmSteps(Name(a)).steps.size());
  if (wait_arm >= 0 && t > builder_.Now(Name(a)) + 1e-12) {
    s.waited = t - builder_.Now(Name(a));
    builder_.WaitFor(Name(a), Name(wait_arm), wait_step);
    s.waited_for = Name(wait_arm) + "#" + std::to_string(wait_step);
    s.wait_reason = wait_reason;
  }
  s.t_start = builder_.Now(Name(a));
  for (const Action& action : cycle.actions) {
    switch (action.type) {
      case io::StepType::kMove:
        builder_.MoveAlong(Name(a), action.path);
        break;
      case io::StepType::kGrasp:
        builder_.Grasp(Name(a), part.id, action.tcp, options_.gripper_time);
        break;
      case io::StepType::kRelease: {
        std::optional<std::string> hole;
        if (choice->hole >= 0) hole = holes_[choice->hole].geometry.name;
        builder_.Release(Name(a), part.id, hole, action.tcp, options_.gripper_time);
        if (choice->hole < 0) {
          // The part is available from the end of this release.
          part.after_arm = a;
          part.after_step = static_cast<int>(builder_.ArmSteps(Name(a)).steps.size()) - 1;
          part.after_time = builder_.Now(Name(a));
        }
        break;
      }
      case io::StepType::kWait:
        break;
    }
  }
  s.t_end = builder_.Now(Name(a));
  s.last_step = static_cast<int>(builder_.ArmSteps(Name(a)).steps.size()) - 1;
  placed_.push_back({a, s.t_start, s.t_end, s.first_step, s.last_step, mine});

  if (choice->hole >= 0 && !part.relocated && cycle.ends.size() == kCycleActions) {
    // Actions: to above the part, down, grasp, up, across, down, release, up, home.
    const std::vector<double>& e = cycle.ends;
    const std::string& hole = holes_[choice->hole].geometry.name;
    const PredictedMotion& m = cycle.predicted;
    auto phase = [&](double from, double to) {
      MeasuredPhase p;
      p.duration = to - from;
      const int last = static_cast<int>(m.flange.size()) - 1;
      const int i0 = std::clamp(static_cast<int>(std::lround(from / m.time_step)), 0, last);
      const int i1 = std::clamp(static_cast<int>(std::lround(to / m.time_step)), 0, last);
      for (int i = i0; i <= i1; ++i) {
        p.motion.push_back(m.flange[i]);
        p.motion.push_back(m.wrist[i]);
      }
      return p;
    };
    measured_.to_part[Name(a) + ":" + part.id] = phase(0.0, e[0]);
    measured_.at_part[Name(a) + ":" + part.id] = phase(e[0], e[3]);
    measured_.transit[Name(a) + ":" + part.id + ">" + hole] = phase(e[3], e[4]);
    measured_.in_hole[Name(a) + ":" + hole] = phase(e[4], e[7]);
    measured_.home[Name(a) + ":" + hole] = phase(e[7], e[8]);
  }
  if (choice->hole >= 0) {
    holes_[choice->hole].taken = true;
    s.hole = holes_[choice->hole].geometry.name;
    part.on_tray = false;
    part.placed = true;
    part.claimed = true;
  } else {
    s.relocation = true;
    s.for_arm = Name(choice->for_arm);
    part.relocated = true;
    part.position = cycle.part_grasp_after -
                    Eigen::Vector3d(0, 0, part.kind->height - part.kind->grasp_below_top);
    ++part.version;
  }
  decision.sub_task = static_cast<int>(result->sub_tasks.size());
  result->sub_tasks.push_back(std::move(s));
  result->decisions.push_back(std::move(decision));
  return true;
}

}  // namespace bodyspace::plan::event_driven
