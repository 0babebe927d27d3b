#include "plan/event_driven_session.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "io/error.h"
#include "io/stable_sort.h"
#include "io/statistics.h"

namespace bodyspace::plan::event_driven {

std::string Mm(double metres) {
  std::ostringstream s;
  s.precision(3);
  s << metres * 1e3 << " mm";
  return s.str();
}

std::vector<hw::Joints> SimplifyJointPath(const std::vector<hw::Joints>& path, double tolerance) {
  if (path.size() <= 2) return path;
  std::vector<char> keep(path.size(), 0);
  keep.front() = keep.back() = 1;
  std::vector<std::pair<std::size_t, std::size_t>> stack = {{0, path.size() - 1}};
  while (!stack.empty()) {
    const auto [i, j] = stack.back();
    stack.pop_back();
    const hw::Joints chord = path[j] - path[i];
    const double length2 = chord.squaredNorm();
    double worst = 0.0;
    std::size_t at = i;
    for (std::size_t k = i + 1; k < j; ++k) {
      const hw::Joints rel = path[k] - path[i];
      const double t = length2 > 0.0 ? std::clamp(rel.dot(chord) / length2, 0.0, 1.0) : 0.0;
      const double d = (rel - t * chord).cwiseAbs().maxCoeff();
      if (d > worst) worst = d, at = k;
    }
    if (worst > tolerance) {
      keep[at] = 1;
      stack.push_back({i, at});
      stack.push_back({at, j});
    }
  }
  std::vector<hw::Joints> out;
  for (std::size_t k = 0; k < path.size(); ++k) {
    if (keep[k]) out.push_back(path[k]);
  }
  return out;
}

Session::Session(const PlanningSpace& space, const AssemblyPlannerOptions& options,
                 const AssemblyProblem& problem, std::map<std::string, ReachEntry>* reach_cache,
                 MeasuredPhases* measured)
    : space_(space),
      options_(options),
      problem_(problem),
      checker_(options.motion),
      activity_(options.activity),
      builder_(space.cell(), problem.scene, options.timing),
      reach_cache_(*reach_cache),
      measured_(*measured) {
  const int n = space.num_arms();
  for (int a = 0; a < n; ++a) {
    const hw::Arm& arm = space.arm(a);
    reachers_.emplace_back(space.models(a).body, arm.work_lower(), arm.work_upper(), options.pmp);
    bodies_.emplace_back(space.models(a).body);
  }
  shared_.resize(n);
  for (int a = 0; a < n; ++a) {
    for (int b = 0; b < n; ++b) {
      shared_[a].push_back(a == b ? learn::SharedWorkspace{}
                                  : learn::FindSharedWorkspace(
                                        space.models(a).map, space.models(b).map, options.shared));
    }
  }
  const io::Catalogue& catalogue = space.cell().catalogue();
  for (const io::SceneObject& o : problem.scene.objects) {
    const io::ObjectKind& kind = catalogue.Get(o.kind);
    if (kind.IsStand()) {
      Stand s;
      s.id = o.id;
      s.accepts = kind.accepts;
      s.centre = o.position + Eigen::Vector3d(0, 0, kind.height);
      for (const io::HoleInWorld& h : io::HolesOf(o, kind)) {
        Hole hole;
        hole.geometry = h;
        hole.accepts = kind.accepts;
        hole.stand = static_cast<int>(stands_.size());
        hole.taken = h.filled;
        s.holes.push_back(static_cast<int>(holes_.size()));
        holes_.push_back(hole);
      }
      stands_.push_back(s);
    } else {
      Part p;
      p.id = o.id;
      p.kind = &kind;
      p.position = o.position;
      parts_.push_back(p);
    }
  }
  // The fields are fixed for the session and every hole ranking asks for them: looked up
  // once (a best-matching unit is a search over the whole map).
  for (int a = 0; a < n; ++a) {
    const learn::RewardField& reward = space.models(a).reward;
    const learn::SpaceMap& map = space.models(a).map;
    for (Hole& h : holes_) h.reward.push_back(reward.At(map, h.geometry.top));
    for (Stand& st : stands_) st.reward.push_back(reward.At(map, st.centre));
  }
}

PlanResult Session::Run() {
  const auto start = Clock::now();
  PlanResult result;
  const int n = space_.num_arms();
  std::vector<char> idle(n, 0);
  int sub_tasks = 0;
  while (sub_tasks < options_.max_sub_tasks) {
    int a = -1;
    for (int k = 0; k < n; ++k) {
      if (idle[k]) continue;
      if (a < 0 || builder_.Now(Name(k)) < builder_.Now(Name(a))) a = k;
    }
    if (a < 0) {
      // Every arm left its last parts for holes that would spoil a stand another arm could
      // complete; when no arm moves any more, those holes are better than none.
      if (spoiling_allowed_) break;
      spoiling_allowed_ = true;
      std::fill(idle.begin(), idle.end(), 0);
      continue;
    }
    if (!DecideAndCommit(a, &result)) {
      idle[a] = 1;  // until another arm changes the world
      continue;
    }
    ++sub_tasks;
    std::fill(idle.begin(), idle.end(), 0);
  }
  result.program = builder_.Build();
  for (const Part& p : parts_) {
    if (!p.placed) result.unplaced.push_back({p.id, WhyNot(p)});
  }
  result.CountSubTasks();
  result.makespan = result.program.Makespan();
  result.reaches = reaches_;
  bool free_hole = false;
  for (const Hole& h : holes_) free_hole = free_hole || !h.taken;
  result.SetStatusFromOutcome(free_hole);
  for (const Stand& st : stands_) {
    result.completed += st.Taken(holes_) == static_cast<int>(st.holes.size()) ? 1 : 0;
  }
  std::ostringstream m;
  m << result.insertions << " insertions, " << result.relocations << " relocations, "
    << result.unplaced.size() << " parts left";
  result.message = m.str();
  result.planning_time = std::chrono::duration<double>(Clock::now() - start).count();
  return result;
}

CycleModel Session::EstimateCycleModel(std::vector<int>* part_of, std::vector<int>* hole_of) {
  CycleModel m;
  const int n = space_.num_arms();
  m.num_arms = n;
  m.threshold = checker_.options().threshold;
  m.time_step = checker_.options().time_step;
  m.serialise_all = options_.serialise_all;
  std::map<std::string, int> kinds;
  auto kind_of = [&](const std::string& k) {
    return kinds.emplace(k, static_cast<int>(kinds.size())).first->second;
  };
  std::map<int, int> stand_of;
  for (int i = 0; i < static_cast<int>(parts_.size()); ++i) {
    const Part& p = parts_[i];
    if (!p.on_tray || p.claimed) continue;
    m.parts.push_back({p.id, kind_of(p.kind->name)});
    part_of->push_back(i);
  }
  for (int h = 0; h < static_cast<int>(holes_.size()); ++h) {
    if (holes_[h].taken) continue;
    const int st = holes_[h].stand;
    if (!stand_of.count(st)) {
      stand_of[st] = static_cast<int>(m.stands.size());
      m.stands.push_back({static_cast<int>(stands_[st].holes.size()), stands_[st].Taken(holes_)});
    }
    m.holes.push_back({holes_[h].geometry.name, kind_of(holes_[h].accepts), stand_of[st]});
    hole_of->push_back(h);
  }
  m.Allocate();
  const io::Catalogue& catalogue = space_.cell().catalogue();
  for (int a = 0; a < n; ++a) {
    const hw::Joints& home = space_.arm(a).home();
    auto time = [&](std::vector<hw::Joints> path) {
      const hw::TrajectoryTimingResult t =
          hw::TimeJointPath(path, space_.arm(a).model, options_.timing);
      return t.ok() ? t.path.duration() : CycleModel::kNever;
    };
    // A vertical move as the program will have it: the descent's samples, simplified as the
    // cycle's are; the way back up takes as long.
    auto vertical = [&](const ReachEntry& e, double tolerance) {
      return time(SimplifyJointPath(e.at.joint_path, tolerance));
    };
    auto footprint = [&](std::initializer_list<hw::Joints> qs) {
      CycleModel::Footprint f;
      for (const hw::Joints& q : qs) {
        const PredictedMotion pm = checker_.Predict(bodies_[a], {0.0}, {q});
        f.push_back(pm.flange.front());
        f.push_back(pm.wrist.front());
      }
      return f;
    };
    std::vector<const ReachEntry*> at_hole(m.holes.size(), nullptr);
    for (std::size_t k = 0; k < m.holes.size(); ++k) {
      const Hole& h = holes_[(*hole_of)[k]];
      const io::ObjectKind& kind = catalogue.Get(h.accepts);
      const Eigen::Vector3d point = hw::InsertionPointOf(h.geometry, kind);
      if (!InSpace(a, point)) continue;
      const ReachEntry& e = ReachPoint(a, point, InsertionPrecision(h, point));
      if (!e.ok) continue;
      at_hole[k] = &e;
      auto& place = m.place[m.PlaceIndex(a, static_cast<int>(k))];
      place[0] = {2.0 * vertical(e, kHolePathTolerance) + options_.gripper_time,
                  footprint({e.above.q, e.at.q}),
                  {}};
      place[1] = {time({e.above.q, home}), footprint({e.above.q}), {}};
    }
    for (std::size_t k = 0; k < m.parts.size(); ++k) {
      const Part& p = parts_[(*part_of)[k]];
      if (problem_.Excluded(Name(a), p.id) || !InSpace(a, GraspPoint(p))) continue;
      const ReachEntry& g = ReachPoint(a, GraspPoint(p), GraspPrecision(p));
      if (!g.ok) continue;
      auto& pick = m.pick[m.PickIndex(a, static_cast<int>(k))];
      pick[0] = {time({home, g.above.q}), footprint({g.above.q}), {}};
      pick[1] = {2.0 * vertical(g, kPathTolerance) + options_.gripper_time,
                 footprint({g.above.q, g.at.q}),
                 {}};
      for (std::size_t j = 0; j < m.holes.size(); ++j) {
        if (at_hole[j] == nullptr || m.holes[j].kind != m.parts[k].kind) continue;
        if (problem_.ExcludedPlacement(Name(a), p.id, m.holes[j].name)) continue;
        const hw::Joints& to = at_hole[j]->above.q;
        m.transit[m.TransitIndex(a, static_cast<int>(k), static_cast<int>(j))] = {
            time({g.above.q, to}), footprint({hw::Joints(0.5 * (g.above.q + to))}), {}};
      }
    }
  }
  return m;
}

void Session::Calibrate(CycleModel* m) const {
  for (int a = 0; a < space_.num_arms(); ++a) Calibrate(a, m);
  m->Bound();
}

void Session::Calibrate(int a, CycleModel* m) const {
  const std::string arm = Name(a) + ":";
  std::vector<std::pair<CycleModel::Phase*, std::string>> kinds[CycleModel::kPhases];
  for (std::size_t k = 0; k < m->parts.size(); ++k) {
    auto& pick = m->pick[m->PickIndex(a, static_cast<int>(k))];
    kinds[0].emplace_back(&pick[0], arm + m->parts[k].id);
    kinds[1].emplace_back(&pick[1], arm + m->parts[k].id);
    for (std::size_t j = 0; j < m->holes.size(); ++j) {
      kinds[2].emplace_back(
          &m->transit[m->TransitIndex(a, static_cast<int>(k), static_cast<int>(j))],
          arm + m->parts[k].id + ">" + m->holes[j].name);
    }
  }
  for (std::size_t j = 0; j < m->holes.size(); ++j) {
    auto& place = m->place[m->PlaceIndex(a, static_cast<int>(j))];
    kinds[3].emplace_back(&place[0], arm + m->holes[j].name);
    kinds[4].emplace_back(&place[1], arm + m->holes[j].name);
  }
  const std::map<std::string, MeasuredPhase>* tables[CycleModel::kPhases] = {
      &measured_.to_part, &measured_.at_part, &measured_.transit, &measured_.in_hole,
      &measured_.home};
  for (int kind = 0; kind < CycleModel::kPhases; ++kind) {
    std::vector<double> ratios;
    for (const auto& [phase, key] : kinds[kind]) {
      const auto it = tables[kind]->find(key);
      if (it != tables[kind]->end() && phase->duration < CycleModel::kNever &&
          phase->duration > 1e-6)
        ratios.push_back(it->second.duration / phase->duration);
    }
    const double ratio = ratios.empty() ? 1.0 : io::Median(ratios);
    for (auto& [phase, key] : kinds[kind]) {
      if (!(phase->duration < CycleModel::kNever)) continue;
      const auto it = tables[kind]->find(key);
      if (it == tables[kind]->end()) {
        phase->duration *= ratio;
      } else {
        phase->duration = it->second.duration;
        phase->motion = it->second.motion;
      }
    }
  }
}

void Session::Follow(const CycleSchedule& schedule, const std::vector<int>& part_of,
                     const std::vector<int>& hole_of) {
  planned_.assign(space_.num_arms(), {});
  reserved_.assign(parts_.size(), 0);
  for (int a = 0; a < static_cast<int>(schedule.arms.size()); ++a) {
    for (const PlannedCycle& c : schedule.arms[a]) {
      planned_[a].emplace_back(part_of[c.part], hole_of[c.hole]);
      reserved_[part_of[c.part]] = 1;
    }
  }
}

std::vector<int> Session::Holes(int a, const Part& p, std::vector<int>* fallback) {
  const std::string& kind = p.kind->name;
  int remaining = 0;
  for (const Part& q : parts_) remaining += (q.on_tray && !q.claimed && q.kind->name == kind);
  int open_in_started = 0;
  std::vector<int> started, fresh;
  for (int s = 0; s < static_cast<int>(stands_.size()); ++s) {
    if (stands_[s].accepts != kind) continue;
    const int taken = stands_[s].Taken(holes_);
    const int size = static_cast<int>(stands_[s].holes.size());
    if (taken == size) continue;
    if (taken > 0) {
      open_in_started += size - taken;
      started.push_back(s);
    } else {
      fresh.push_back(s);
    }
  }
  std::sort(started.begin(), started.end(),
            [&](int x, int y) { return stands_[x].Taken(holes_) > stands_[y].Taken(holes_); });
  std::sort(fresh.begin(), fresh.end(), [&](int x, int y) {
    if (stands_[x].holes.size() != stands_[y].holes.size()) {
      return stands_[x].holes.size() < stands_[y].holes.size();
    }
    return stands_[x].reward[a] > stands_[y].reward[a];
  });
  std::vector<int> out;
  auto add = [&](int s, std::vector<int>* to) {
    for (int h : stands_[s].holes) {
      if (holes_[h].taken) continue;
      if (problem_.ExcludedPlacement(Name(a), p.id, holes_[h].geometry.name)) continue;
      if (ReachPoint(a, InsertionPoint(holes_[h], p),
                     InsertionPrecision(holes_[h], InsertionPoint(holes_[h], p)))
              .ok)
        to->push_back(h);
    }
  };
  for (int s : started) add(s, &out);
  for (int s : fresh) {
    const int size = static_cast<int>(stands_[s].holes.size());
    add(s, remaining - open_in_started >= size ? &out : fallback);
  }
  if (options_.holes_by_reward) {
    io::StableSort(out.begin(), out.end(),
                   [&](int x, int y) { return holes_[x].reward[a] > holes_[y].reward[a]; });
  }
  return out;
}

bool Session::SomeArmCompletesWithIt(const Part& p, int except) {
  for (int b = 0; b < space_.num_arms(); ++b) {
    if (b == except || problem_.Excluded(Name(b), p.id)) continue;
    if (!ReachPoint(b, GraspPoint(p), GraspPrecision(p)).ok) continue;
    std::vector<int> fallback;
    if (!Holes(b, p, &fallback).empty()) return true;
  }
  return false;
}

bool Session::SomeArmDoesItDirectly(const Part& p, int except) {
  for (int b = 0; b < space_.num_arms(); ++b) {
    if (b == except || problem_.Excluded(Name(b), p.id)) continue;
    if (!ReachPoint(b, GraspPoint(p), GraspPrecision(p)).ok) continue;
    std::vector<int> fallback;
    if (!Holes(b, p, &fallback).empty() || !fallback.empty()) return true;
  }
  return false;
}

io::Scene Session::CurrentScene(const Part* without) const {
  io::Scene scene;
  for (const io::SceneObject& o : problem_.scene.objects) {
    if (space_.cell().catalogue().Get(o.kind).IsStand()) scene.objects.push_back(o);
  }
  for (const Part& p : parts_) {
    if (!p.on_tray || &p == without) continue;
    io::SceneObject o;
    o.id = p.id;
    o.kind = p.kind->name;
    o.position = p.position;
    scene.objects.push_back(o);
  }
  return scene;
}

std::string Session::WhyNot(const Part& p) {
  bool hole_of_kind = false;
  for (const Hole& h : holes_)
    hole_of_kind = hole_of_kind || (!h.taken && h.accepts == p.kind->name);
  if (!hole_of_kind) return "no free hole of a stand for " + p.kind->name;
  std::ostringstream s;
  for (int a = 0; a < space_.num_arms(); ++a) {
    s << (a ? "; " : "") << Name(a) << ": ";
    if (problem_.Excluded(Name(a), p.id)) {
      s << "rejected by the cell simulator";
      for (const auto& [key, why] : problem_.exclusion_reasons) {
        if (key == AssemblyProblem::Key(Name(a), p.id)) s << " (" << why << ")";
      }
      continue;
    }
    const ReachEntry& e = ReachPoint(a, GraspPoint(p), GraspPrecision(p));
    if (!e.ok) {
      s << "cannot reach the part: " << e.why;
      continue;
    }
    std::vector<int> fallback;
    if (Holes(a, p, &fallback).empty() && fallback.empty()) {
      s << "reaches the part but no free hole of its kind";
      const std::string rejected = AssemblyProblem::Key(Name(a), p.id) + ">";
      for (const auto& [key, why] : problem_.exclusion_reasons) {
        if (key.rfind(rejected, 0) == 0)
          s << "; into " << key.substr(rejected.size()) << " rejected by the cell simulator ("
            << why << ")";
      }
    } else {
      s << "reaches the part and a hole, but the motion failed";
    }
    if (!p.last_failure.empty()) s << " (" << p.last_failure << ")";
  }
  return s.str();
}

}  // namespace bodyspace::plan::event_driven
