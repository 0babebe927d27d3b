#include "hw/interlock.h"

#include <algorithm>
#include <array>
#include <deque>
#include <limits>
#include <set>
#include <sstream>

#include "hw/geometry.h"
#include "hw/sim_schedule.h"
#include "io/error.h"

namespace bodyspace::hw {
namespace {

using io::StepType;

struct Sphere {
  Capsule capsule;
  Eigen::Vector3d centre;
  double bound = 0.0;
};

Box Empty() {
  const double inf = std::numeric_limits<double>::infinity();
  return Box{Eigen::Vector3d::Constant(inf), Eigen::Vector3d::Constant(-inf)};
}

void Grow(Box* box, const Sphere& s) {
  box->min = box->min.cwiseMin(s.centre - Eigen::Vector3d::Constant(s.bound));
  box->max = box->max.cwiseMax(s.centre + Eigen::Vector3d::Constant(s.bound));
}

double BoxGap(const Box& a, const Box& b) {
  const Eigen::Vector3d gap = (a.min - b.max).cwiseMax(b.min - a.max).cwiseMax(0.0);
  return gap.norm();
}

// What an arm occupies during one step: per capsule (links, gripper, then the held part) its
// placements at every configuration of the step, and their bounds.
struct Region {
  int arm = 0;   // program arm
  int step = 0;  // index
  double t_start = 0.0;
  Box box = Empty();
  std::vector<std::vector<Sphere>> placed;
  std::vector<Box> boxes;
};

Sphere Place(const Capsule& c) {
  Sphere s;
  s.capsule = c;
  s.centre = 0.5 * (c.a + c.b);
  s.bound = 0.5 * (c.b - c.a).norm() + c.radius;
  return s;
}

// The configurations of a step, a move densified to max_joint_step.
std::vector<Joints> Configurations(const io::ArmProgram& ap, int k, double max_joint_step) {
  const io::ProgramStep& s = ap.steps[k];
  if (s.type != StepType::kMove) return {ap.ConfigurationAfter(k - 1)};
  std::vector<Joints> out;
  const auto& q = s.trajectory.q;
  out.push_back(q.front());
  for (std::size_t i = 1; i < q.size(); ++i) {
    const double largest = (q[i] - q[i - 1]).cwiseAbs().maxCoeff();
    const int pieces = std::max(1, static_cast<int>(std::ceil(largest / max_joint_step - 1e-9)));
    for (int p = 1; p <= pieces; ++p) out.push_back(q[i - 1] + (q[i] - q[i - 1]) * p / pieces);
  }
  return out;
}

// The held part as the simulator places it: its axis along the tool axis, its top the grasp
// depth above the TCP.
Capsule HeldPart(const Arm& arm, const Joints& q, const io::ObjectKind& kind) {
  const RobotModel::EndPoints e = arm.EndPointsInWorld(q);
  const Eigen::Vector3d top = e.tcp - kind.grasp_below_top * e.tool_axis;
  return Capsule{top + kind.height * e.tool_axis, top, 0.5 * kind.diameter};
}

std::vector<std::vector<Region>> Regions(const Cell& cell, const io::Scene& scene,
                                         const io::Program& program,
                                         const InterlockOptions& options) {
  std::vector<std::vector<Region>> regions(program.arms.size());
  for (std::size_t p = 0; p < program.arms.size(); ++p) {
    const io::ArmProgram& ap = program.arms[p];
    const int a = cell.ArmIndex(ap.name);
    if (a < 0) throw Error("interlocks: the program drives arm " + ap.name + ", the cell has none");
    const Arm& arm = cell.true_arms()[a];
    const io::ObjectKind* held = nullptr;
    for (int k = 0; k < static_cast<int>(ap.steps.size()); ++k) {
      const io::ProgramStep& s = ap.steps[k];
      if (s.type == StepType::kGrasp) {
        const io::SceneObject* o = scene.Find(s.object);
        held = o != nullptr ? cell.catalogue().Find(o->kind) : nullptr;
        if (held == nullptr) {
          throw Error("interlocks: " + ap.name + " step " + std::to_string(k) + " grasps " +
                      s.object + ", which the scene does not have");
        }
      }
      Region r;
      r.arm = static_cast<int>(p);
      r.step = k;
      r.t_start = s.t_start;
      for (const Joints& q : Configurations(ap, k, options.max_joint_step)) {
        std::vector<Capsule> caps = arm.CapsulesInWorld(q);
        // The part counts from its grasp to the end of its release (the jaws may still hold it).
        if (held != nullptr) caps.push_back(HeldPart(arm, q, *held));
        if (r.placed.size() < caps.size()) {
          r.placed.resize(caps.size());
          r.boxes.resize(caps.size(), Empty());
        }
        for (std::size_t c = 0; c < caps.size(); ++c) {
          const Sphere sp = Place(caps[c]);
          r.placed[c].push_back(sp);
          Grow(&r.boxes[c], sp);
          Grow(&r.box, sp);
        }
      }
      if (s.type == StepType::kRelease) held = nullptr;
      regions[p].push_back(std::move(r));
    }
  }
  return regions;
}

bool Conflict(const Region& x, const Region& y, double margin) {
  if (BoxGap(x.box, y.box) >= margin) return false;
  for (std::size_t c = 0; c < x.placed.size(); ++c) {
    if (BoxGap(x.boxes[c], y.box) >= margin) continue;
    for (std::size_t d = 0; d < y.placed.size(); ++d) {
      if (BoxGap(x.boxes[c], y.boxes[d]) >= margin) continue;
      // Only the placements near the other capsule's sweep need the exact distance.
      std::vector<const Sphere*> near_x, near_y;
      for (const Sphere& s : x.placed[c]) {
        if (BoxGap(Box{s.centre - Eigen::Vector3d::Constant(s.bound),
                       s.centre + Eigen::Vector3d::Constant(s.bound)},
                   y.boxes[d]) < margin) {
          near_x.push_back(&s);
        }
      }
      if (near_x.empty()) continue;
      for (const Sphere& s : y.placed[d]) {
        if (BoxGap(Box{s.centre - Eigen::Vector3d::Constant(s.bound),
                       s.centre + Eigen::Vector3d::Constant(s.bound)},
                   x.boxes[c]) < margin) {
          near_y.push_back(&s);
        }
      }
      for (const Sphere* sx : near_x) {
        for (const Sphere* sy : near_y) {
          if ((sx->centre - sy->centre).norm() - sx->bound - sy->bound >= margin) continue;
          if (CapsuleDistance(sx->capsule, sy->capsule) < margin) return true;
        }
      }
    }
  }
  return false;
}

// "end(u) <= start(v)" edges between steps: each arm's sequence, waits (the step after a wait
// starts after the awaited step has ended) and interlocks.
class Order {
 public:
  explicit Order(const io::Program& program) : program_(program) {
    int n = 0;
    for (const io::ArmProgram& ap : program.arms) {
      offset_.push_back(n);
      n += static_cast<int>(ap.steps.size());
    }
    next_.resize(n);
    for (std::size_t a = 0; a < program.arms.size(); ++a) {
      const auto& steps = program.arms[a].steps;
      for (std::size_t k = 0; k < steps.size(); ++k) {
        const int v = Node(static_cast<int>(a), static_cast<int>(k));
        if (k + 1 < steps.size()) next_[v].push_back(v + 1);
        if (steps[k].type == StepType::kWait && k + 1 < steps.size()) {
          next_[Node(program.ArmIndex(steps[k].wait_arm), steps[k].wait_step)].push_back(v + 1);
        }
        for (const io::ProgramStep::Guard& g : steps[k].after) {
          next_[Node(program.ArmIndex(g.arm), g.step)].push_back(v);
        }
      }
    }
  }
  int Node(int arm, int step) const { return offset_[arm] + step; }
  void Add(int from, int to) { next_[from].push_back(to); }
  // A path of at least one edge from `from` to `to`.
  bool Before(int from, int to) const {
    std::vector<char> seen(next_.size(), 0);
    std::deque<int> open(next_[from].begin(), next_[from].end());
    while (!open.empty()) {
      const int v = open.front();
      open.pop_front();
      if (v == to) return true;
      if (seen[v]) continue;
      seen[v] = 1;
      for (int w : next_[v]) {
        if (!seen[w]) open.push_back(w);
      }
    }
    return false;
  }

 private:
  const io::Program& program_;
  std::vector<int> offset_;
  std::vector<std::vector<int>> next_;
};

struct Pair {
  const Region* x;
  const Region* y;
};

std::vector<Pair> Conflicts(const std::vector<std::vector<Region>>& regions, double margin,
                            int* compared) {
  std::vector<Pair> out;
  for (std::size_t a = 0; a < regions.size(); ++a) {
    for (std::size_t b = a + 1; b < regions.size(); ++b) {
      for (const Region& x : regions[a]) {
        for (const Region& y : regions[b]) {
          ++*compared;
          if (Conflict(x, y, margin)) out.push_back({&x, &y});
        }
      }
    }
  }
  return out;
}

// Conflicts as a lookup: (arm, step, arm, step) -> bool.
class ConflictTable {
 public:
  ConflictTable(const std::vector<std::vector<Region>>& regions, const std::vector<Pair>& pairs)
      : regions_(regions) {
    for (const Pair& p : pairs) {
      set_.insert({p.x->arm, p.x->step, p.y->arm, p.y->step});
      set_.insert({p.y->arm, p.y->step, p.x->arm, p.x->step});
    }
  }
  bool operator()(int a, int i, int b, int j) const { return set_.count({a, i, b, j}) > 0; }
  // The consecutive steps of arm a around step i that all conflict with step j of arm b: an
  // arm parks at the pose two of its steps share, so the other arm's step must not run
  // between them, only before the first or after the last.
  std::pair<int, int> Run(int a, int i, int b, int j) const {
    int lo = i, hi = i;
    while (lo > 0 && (*this)(a, lo - 1, b, j)) --lo;
    while (hi + 1 < static_cast<int>(regions_[a].size()) && (*this)(a, hi + 1, b, j)) ++hi;
    return {lo, hi};
  }

 private:
  const std::vector<std::vector<Region>>& regions_;
  std::set<std::array<int, 4>> set_;
};

// Planned start, then arm, then step: a total order that each arm's own sequence follows.
bool StartsFirst(const Region& x, const Region& y) {
  if (x.t_start != y.t_start) return x.t_start < y.t_start;
  if (x.arm != y.arm) return x.arm < y.arm;
  return x.step < y.step;
}

}  // namespace

bool InterlockOptions::IsValid(std::string* error) const {
  if (!(margin >= 0.0 && margin <= 0.5)) {
    if (error != nullptr) *error = "margin: must be in [0, 0.5] m";
    return false;
  }
  if (!(max_joint_step > 0.0 && max_joint_step <= M_PI / 180.0)) {
    if (error != nullptr) *error = "max_joint_step: must be in (0, 1 deg]";
    return false;
  }
  return true;
}

std::string InterlockSummary::BriefReport() const {
  std::ostringstream s;
  s << "interlocks: " << conflicts << " conflicting step pairs of " << step_pairs << ", " << ordered
    << " already ordered, " << added << " interlocks added (" << delayed
    << " delaying a step; makespan " << makespan_before << " -> " << makespan_after << " s)";
  return s.str();
}

io::Program AddInterlocks(const Cell& cell, const io::Scene& scene, const io::Program& program,
                          const InterlockOptions& options, InterlockSummary* summary) {
  std::string error;
  if (!options.IsValid(&error)) throw Error("interlocks: invalid options: " + error);
  InterlockSummary sum;
  sum.makespan_before = program.Makespan();
  const auto regions = Regions(cell, scene, program, options);
  std::vector<Pair> pairs = Conflicts(regions, options.margin, &sum.step_pairs);
  sum.conflicts = static_cast<int>(pairs.size());
  // In the order the plan reaches them, so that the earliest conflicts are settled first and a
  // later interlock is often implied by an earlier one.
  for (Pair& p : pairs) {
    if (StartsFirst(*p.y, *p.x)) std::swap(p.x, p.y);
  }
  std::sort(pairs.begin(), pairs.end(), [](const Pair& u, const Pair& v) {
    if (StartsFirst(*u.y, *v.y)) return true;
    if (StartsFirst(*v.y, *u.y)) return false;
    return StartsFirst(*u.x, *v.x);
  });
  io::Program out = program;
  Order order(out);
  const ConflictTable table(regions, pairs);
  std::vector<std::pair<int, int>> guarded;  // (arm, step) that got an interlock
  // Makes step `v` (arm vb, step vs) start after step `u` (arm ua, step us) ends.
  auto add = [&](int ua, int us, int vb, int vs) {
    io::ProgramStep& later = out.arms[vb].steps[vs];
    const std::string& earlier_arm = out.arms[ua].name;
    auto it = std::find_if(later.after.begin(), later.after.end(),
                           [&](const io::ProgramStep::Guard& g) { return g.arm == earlier_arm; });
    if (it == later.after.end()) {
      later.after.push_back({earlier_arm, us});
      ++sum.added;
    } else {
      it->step = std::max(it->step, us);
    }
    order.Add(order.Node(ua, us), order.Node(vb, vs));
    guarded.emplace_back(vb, vs);
  };
  // Step (b, j) entirely before or after the run of arm a's steps around (a, i) conflicting
  // with it. False when the program already puts it inside the run.
  auto settle = [&](int a, int i, int b, int j, bool* was_ordered) {
    const auto [lo, hi] = table.Run(a, i, b, j);
    const int y = order.Node(b, j), first = order.Node(a, lo), last = order.Node(a, hi);
    const bool before = order.Before(y, first), after = order.Before(last, y);
    if (before || after) return true;
    *was_ordered = false;
    const bool y_reaches_last = order.Before(y, last), first_reaches_y = order.Before(first, y);
    if (y_reaches_last && first_reaches_y) return false;  // inside: cannot be fixed here
    if (first_reaches_y || (!y_reaches_last && StartsFirst(regions[a][lo], regions[b][j]))) {
      add(a, hi, b, j);
    } else {
      add(b, j, a, lo);
    }
    return true;
  };
  for (const Pair& p : pairs) {
    bool was_ordered = true;
    const bool ok = settle(p.x->arm, p.x->step, p.y->arm, p.y->step, &was_ordered) &&
                    settle(p.y->arm, p.y->step, p.x->arm, p.x->step, &was_ordered);
    if (!ok)
      throw Error("interlocks: the program's waits put " + out.arms[p.y->arm].name + " step " +
                  std::to_string(p.y->step) + " between conflicting steps of " +
                  out.arms[p.x->arm].name);
    if (was_ordered) ++sum.ordered;
  }

  const ExecutedSchedule schedule = ExecuteSchedule(out);
  if (!schedule.complete) throw Error("interlocks: the program does not run: " + schedule.message);
  std::sort(guarded.begin(), guarded.end());
  guarded.erase(std::unique(guarded.begin(), guarded.end()), guarded.end());
  bool retime = false;
  for (const auto& [a, k] : guarded) {
    if (schedule.steps[a][k].start > out.arms[a].steps[k].t_start + io::kProgramTimeTolerance) {
      ++sum.delayed;
    }
  }
  for (std::size_t a = 0; a < out.arms.size() && !retime; ++a) {
    for (std::size_t k = 0; k < out.arms[a].steps.size(); ++k) {
      if (std::abs(schedule.steps[a][k].start - out.arms[a].steps[k].t_start) >
          io::kProgramTimeTolerance) {
        retime = true;
        break;
      }
    }
  }
  if (retime) {
    for (std::size_t a = 0; a < out.arms.size(); ++a) {
      for (std::size_t k = 0; k < out.arms[a].steps.size(); ++k) {
        io::ProgramStep& s = out.arms[a].steps[k];
        const double shift = schedule.steps[a][k].start - s.t_start;
        s.t_start = schedule.steps[a][k].start;
        s.t_end = schedule.steps[a][k].end;
        for (double& t : s.trajectory.t) t += shift;
        if (s.type == StepType::kMove) {
          s.trajectory.t.front() = s.t_start;
          s.trajectory.t.back() = s.t_end;
        }
      }
    }
  }
  sum.makespan_after = out.Makespan();
  io::ValidateProgram(out, "program with interlocks");
  if (summary != nullptr) *summary = sum;
  return out;
}

bool FullyInterlocked(const Cell& cell, const io::Scene& scene, const io::Program& program,
                      const InterlockOptions& options, std::vector<std::string>* unordered) {
  std::string error;
  if (!options.IsValid(&error)) throw Error("interlocks: invalid options: " + error);
  const auto regions = Regions(cell, scene, program, options);
  int compared = 0;
  const Order order(program);
  const std::vector<Pair> pairs = Conflicts(regions, options.margin, &compared);
  const ConflictTable table(regions, pairs);
  auto outside = [&](int a, int i, int b, int j) {
    const auto [lo, hi] = table.Run(a, i, b, j);
    const int y = order.Node(b, j);
    return order.Before(y, order.Node(a, lo)) || order.Before(order.Node(a, hi), y);
  };
  bool all = true;
  for (const Pair& p : pairs) {
    if (outside(p.x->arm, p.x->step, p.y->arm, p.y->step) &&
        outside(p.y->arm, p.y->step, p.x->arm, p.x->step)) {
      continue;
    }
    all = false;
    if (unordered == nullptr) break;
    unordered->push_back(program.arms[p.x->arm].name + " step " + std::to_string(p.x->step) +
                         " / " + program.arms[p.y->arm].name + " step " +
                         std::to_string(p.y->step));
  }
  return all;
}

SlowedArmsResult SimulateSlowedArms(const Cell& cell, const io::Scene& scene,
                                    const io::Program& program, double factor,
                                    const SimOptions& options) {
  SlowedArmsResult result;
  for (const io::ArmProgram& slow : program.arms) {
    SimOptions o = options;
    o.record_traces = false;
    o.arm_time_scale = {{slow.name, factor}};
    const SimulationSummary s = Simulate(cell, scene, program, o);
    ++result.runs;
    for (const io::SimViolation& v : s.report.violations) {
      (v.kind == io::ViolationKind::kArmArm ? result.arm_arm_violations
                                            : result.other_violations)++;
    }
    if (!s.ok())
      result.messages.push_back(slow.name + " x" + std::to_string(factor) + ": " + s.message);
  }
  return result;
}

}  // namespace bodyspace::hw
