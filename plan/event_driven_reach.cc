#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "io/error.h"
#include "io/stable_sort.h"
#include "io/statistics.h"
#include "plan/event_driven_session.h"

namespace bodyspace::plan::event_driven {

Eigen::Vector3d Session::GraspPoint(const Part& p) const {
  io::SceneObject o;
  o.position = p.position;
  return hw::GraspPointOf(o, *p.kind);
}

Eigen::Vector3d Session::InsertionPoint(const Hole& h, const Part& p) const {
  return hw::InsertionPointOf(h.geometry, *p.kind);
}

ReachPrecision Session::GraspPrecision(const Part& p) const {
  ReachPrecision r;
  r.tolerance = NarrowedTolerance(problem_.grasp_tolerances, p.id);
  return r;
}

ReachPrecision Session::InsertionPrecision(const Hole& h, const Eigen::Vector3d& tcp_target) const {
  ReachPrecision r;
  const double half_depth = 0.5 * h.geometry.depth;
  r.lever = std::max(0.0, tcp_target.z() - h.geometry.top.z() + half_depth);
  r.tolerance = NarrowedTolerance(problem_.insertion_tolerances, h.geometry.name);
  const auto it = problem_.insertion_tolerances.find(h.geometry.name);
  if (it != problem_.insertion_tolerances.end() && half_depth > 0.0)
    r.axis_tolerance = (1.0 - kReachShare) * it->second / half_depth;
  return r;
}

double Session::NarrowedTolerance(const std::map<std::string, double>& tolerances,
                                  const std::string& key) const {
  const auto it = tolerances.find(key);
  if (it == tolerances.end()) return 0.0;
  const double t = kReachShare * it->second;
  // The planner's own where it is no wider, so that reach caches are shared.
  return t < options_.pmp.reach_tolerance ? t : 0.0;
}

std::optional<ReachResult> Session::Reach(int a, const hw::Joints& from,
                                          const Eigen::Vector3d& target, std::string* why,
                                          bool straight, const ReachPrecision& precision) {
  ReachProblem problem;
  problem.start = from;
  problem.target = target;
  problem.tcp_offset = space_.arm(a).model.tcp_offset();
  const TcpSensor* sensor = space_.sensor(a);
  ++reaches_;
  if (sensor == nullptr || !straight) {
    ReachResult r = reachers_[a].Reach(problem, sensor);
    if (!r.IsReached()) {
      if (why != nullptr) *why = r.message.empty() ? ToString(r.status) : r.message;
      last_miss_ = r.measured_miss.value_or(r.predicted_miss);
      return std::nullopt;
    }
    return r;
  }
  const Eigen::Vector3d bias = bodies_[a].Outputs(from).head<3>() - sensor->Measure(from).tcp;
  problem.target = target + bias;
  ReachResult r = reachers_[a].Reach(problem);
  const PmpOptions& pmp = reachers_[a].options();
  const double reach_tolerance = precision.tolerance > 0.0
                                     ? std::min(precision.tolerance, pmp.reach_tolerance)
                                     : pmp.reach_tolerance;
  const double axis_tolerance = precision.axis_tolerance > 0.0
                                    ? std::min(precision.axis_tolerance, pmp.axis_tolerance)
                                    : pmp.axis_tolerance;
  for (int round = 0;; ++round) {
    if (r.status == ReachStatus::kInvalid) break;
    const TcpSensor::Reading m = sensor->Measure(r.q);
    const Eigen::Vector3d down = m.Approach();
    const Eigen::Vector3d axis = -down;
    // The point `lever` down the tool's axis is what must be over the target: a tilted
    // gripper puts a carried part's lower end off the TCP's vertical.
    const Eigen::Vector3d miss =
        target - m.tcp + precision.lever * (-Eigen::Vector3d::UnitZ() - down);
    const double axis_error = std::acos(std::clamp(axis.normalized().z(), -1.0, 1.0));
    r.measured_miss = miss.norm();
    r.measured_axis_error = axis_error;
    if (miss.norm() <= reach_tolerance && axis_error <= axis_tolerance) {
      r.status = ReachStatus::kReached;
      return r;
    }
    if (round >= pmp.max_feedback_rounds || miss.norm() > 0.05) break;
    problem.start = r.q;
    problem.target += miss;
    ++reaches_;
    ReachResult more = reachers_[a].Reach(problem);
    if (more.status == ReachStatus::kInvalid) break;
    r.joint_path.insert(r.joint_path.end(), more.joint_path.begin() + 1, more.joint_path.end());
    r.tcp_path.insert(r.tcp_path.end(), more.tcp_path.begin() + 1, more.tcp_path.end());
    r.q = more.q;
    r.predicted_miss = more.predicted_miss;
    r.steps += more.steps;
    ++r.feedback_rounds;
  }
  last_miss_ = r.measured_miss.value_or(r.predicted_miss);
  if (why != nullptr) {
    std::ostringstream s;
    s << "ends " << Mm(r.measured_miss.value_or(r.predicted_miss)) << " from the target";
    if (r.measured_axis_error)
      s << ", gripper " << *r.measured_axis_error * 180 / M_PI << " deg from vertical";
    *why = s.str();
  }
  return std::nullopt;
}

std::optional<ReachResult> Session::Descend(int a, const hw::Joints& from,
                                            const Eigen::Vector3d& point, std::string* why,
                                            const ReachPrecision& precision) {
  auto pre = Reach(a, from, point + Eigen::Vector3d(0, 0, kPreEntry), why, true, precision);
  if (!pre) return std::nullopt;
  auto at = Reach(a, pre->q, point, why, true, precision);
  if (!at) return std::nullopt;
  pre->joint_path.insert(pre->joint_path.end(), at->joint_path.begin() + 1, at->joint_path.end());
  pre->tcp_path.insert(pre->tcp_path.end(), at->tcp_path.begin() + 1, at->tcp_path.end());
  pre->q = at->q;
  pre->measured_miss = at->measured_miss;
  pre->measured_axis_error = at->measured_axis_error;
  pre->steps += at->steps;
  pre->feedback_rounds += at->feedback_rounds;
  return pre;
}

std::optional<std::vector<hw::Joints>> Session::JointLine(int a,
                                                          const std::vector<hw::Joints>& through) {
  if (!options_.joint_transits || through.size() < 2) return std::nullopt;
  for (std::size_t k = 1; k < through.size(); ++k) {
    const hw::Joints& q0 = through[k - 1];
    const hw::Joints& q1 = through[k];
    const double floor =
        std::min(bodies_[a].Outputs(q0).z(), bodies_[a].Outputs(q1).z()) - kLineSag;
    // About one sample per 0.5 deg of the joint that moves most: the TCP's sag between two
    // samples is then well below a millimetre.
    const int samples =
        std::max(2, static_cast<int>(std::ceil((q1 - q0).cwiseAbs().maxCoeff() / 0.0087)));
    for (int i = 1; i < samples; ++i) {
      const hw::Joints q = q0 + (q1 - q0) * (static_cast<double>(i) / samples);
      if (bodies_[a].Outputs(q).z() < floor) return std::nullopt;
    }
  }
  return std::vector<hw::Joints>(through.begin() + 1, through.end());
}

std::vector<double> Session::ApproachHeights() const {
  std::vector<double> h;
  for (double z = options_.approach_height; z > options_.min_approach_height + 1e-9;
       z -= options_.approach_height_step) {
    h.push_back(z);
  }
  h.push_back(options_.min_approach_height);
  return h;
}

bool Session::InSpace(int a, const Eigen::Vector3d& p, double* distance) const {
  double d = 0.0;
  space_.models(a).map.Nearest(p, &d);
  if (distance != nullptr) *distance = d;
  return d <= options_.map_coverage;
}

const ReachEntry& Session::ReachPoint(int a, const Eigen::Vector3d& point,
                                      const ReachPrecision& precision) {
  std::ostringstream key;
  key << a << ":" << std::lround(point.x() * 1e5) << ":" << std::lround(point.y() * 1e5) << ":"
      << std::lround(point.z() * 1e5) << ":" << std::lround(precision.tolerance * 1e7) << ":"
      << std::lround(precision.axis_tolerance * 1e6) << ":" << std::lround(precision.lever * 1e5);
  auto it = reach_cache_.find(key.str());
  if (it != reach_cache_.end()) return it->second;
  ReachEntry e;
  double d = 0.0;
  if (!InSpace(a, point, &d)) {
    e.why = "outside its space map (nearest neuron " + Mm(d) + " away)";
    e.miss = d;
  } else {
    std::string why;
    std::optional<ReachResult> above;
    for (double h : ApproachHeights()) {
      above = Reach(a, space_.arm(a).home(), point + Eigen::Vector3d(0, 0, h), &why);
      if (above) {
        e.height = h;
        break;
      }
    }
    if (!above) {
      e.miss = last_miss_;
      e.why = "PMP does not reach above it (" + Mm(options_.min_approach_height) +
              " up or more): " + why;
    } else {
      auto at = Descend(a, above->q, point, &why, precision);
      if (!at) {
        e.miss = last_miss_;
        e.why = "PMP does not reach it: " + why;
      } else {
        e.ok = true;
        e.above = std::move(*above);
        e.at = std::move(*at);
      }
    }
  }
  return reach_cache_.emplace(key.str(), std::move(e)).first->second;
}

Eigen::Vector3d Session::Measured(int a, const ReachResult& r) {
  if (space_.sensor(a) != nullptr) return space_.sensor(a)->Measure(r.q).tcp;
  return bodies_[a].Outputs(r.q).head<3>();
}

Eigen::Vector3d Session::MeasuredAt(int a, const hw::Joints& q, double lever) {
  ReachResult r;
  r.q = q;
  if (lever <= 0.0 || space_.sensor(a) == nullptr) return Measured(a, r);
  const TcpSensor::Reading m = space_.sensor(a)->Measure(q);
  return m.tcp + lever * (m.Approach() + Eigen::Vector3d::UnitZ());
}

std::optional<Cycle> Session::PlanCycle(int a, const Part& part, const Eigen::Vector3d& target,
                                        int target_hole, std::string* why, bool* part_side) {
  const ReachEntry& g = ReachPoint(a, GraspPoint(part), GraspPrecision(part));
  *part_side = true;
  if (!g.ok) {
    *why = g.why;
    return std::nullopt;
  }
  *part_side = false;
  const Eigen::Vector3d grasp = GraspPoint(part);
  // How the part will hang in the fingers: its grasp point relative to the measured TCP;
  // centring fingers put its axis on the gripper's, so only the height error remains (and
  // the camera's error on the part's position does not travel on into the hole).
  Eigen::Vector3d offset = grasp - Measured(a, g.at);
  if (options_.centring_fingers) offset.head<2>().setZero();
  // Half a millimetre above the floor or the tray: the last correction may overshoot by
  // that much, and the part may press in by only contact_tolerance (0.5 mm).
  const Eigen::Vector3d tcp_target = target - offset + Eigen::Vector3d(0, 0, kReleaseLift);
  std::string w;
  // Straight up with the part (the descent's corrections reversed could press it into the
  // tray) as high as the arm came down, across, down from the highest approach point the
  // arm reaches over the target.
  auto lift = Reach(a, g.at.q, grasp + Eigen::Vector3d(0, 0, g.height), &w, true);
  if (!lift && !g.at.joint_path.empty()) {
    // At the edge of the reach the relaxation from the grasp configuration can stall where
    // the descent did not: back up the way the arm came down. Its first samples undo the
    // descent's last correction (a fraction of a millimetre, within the tray contact
    // tolerance); the simulator judges it.
    lift = g.at;
    std::reverse(lift->joint_path.begin(), lift->joint_path.end());
    lift->q = g.above.q;
  }
  if (!lift) {
    *why = "PMP does not lift the part: " + w;
    return std::nullopt;
  }
  std::optional<ReachResult> above;
  double above_height = 0.0;
  for (double h : ApproachHeights()) {
    above = Reach(a, lift->q, tcp_target + Eigen::Vector3d(0, 0, h), &w);
    above_height = h;
    if (above) break;
  }
  if (!above) {
    *why = "PMP does not reach above the target: " + w;
    return std::nullopt;
  }
  // A transit that starts or ends low would carry the part's bottom through the tops of the
  // fuses standing on the tray or in holes: it goes over a via point halfway, high enough.
  std::optional<ReachResult> via;
  std::optional<hw::Joints> via_q;
  if (std::min(g.height, above_height) < kTransitClearance) {
    const Eigen::Vector3d mid = 0.5 * (grasp + tcp_target);
    for (double h : ApproachHeights()) {
      if (h < kTransitClearance) break;
      via = Reach(a, lift->q, mid + Eigen::Vector3d(0, 0, h), &w);
      if (via) break;
    }
    if (via) {
      auto over = Reach(a, via->q, tcp_target + Eigen::Vector3d(0, 0, above_height), &w);
      if (over) {
        via_q = via->q;
        via->joint_path.insert(via->joint_path.end(), over->joint_path.begin() + 1,
                               over->joint_path.end());
        via->q = over->q;
        above = std::move(*via);
      }
    }
  }
  const ReachPrecision release_precision =
      target_hole >= 0 ? InsertionPrecision(holes_[target_hole], tcp_target) : ReachPrecision{};
  auto at = Descend(a, above->q, tcp_target, &w, release_precision);
  if (!at) {
    *why = "PMP does not reach the target: " + w;
    return std::nullopt;
  }
  ReachResult to_grasp = g.above, down = g.at;
  if (auto line = JointLine(a, {space_.arm(a).home(), to_grasp.q})) {
    to_grasp.joint_path = {space_.arm(a).home()};
    to_grasp.joint_path.insert(to_grasp.joint_path.end(), line->begin(), line->end());
  }
  {
    std::vector<hw::Joints> through = {lift->q};
    if (via_q) through.push_back(*via_q);
    through.push_back(above->q);
    if (auto line = JointLine(a, through)) {
      above->joint_path = {lift->q};
      above->joint_path.insert(above->joint_path.end(), line->begin(), line->end());
    }
  }
  // Turn the jaws so that the fingers clear the neighbours. On a description j6 moves
  // neither the TCP nor the flange; on an arm as built the tool sits a fraction of a
  // millimetre off j6's axis, so turning it swings the TCP on a small circle: the descents
  // are shifted back by joints 1-5 (TurnJ6KeepingTcp), or a 0.5 mm reach becomes a 1 mm miss.
  const double grasp_j6 = J6ForJawYaw(a, down.q, BestJawYaw(a, grasp, &part, -1));
  BlendJ6(&to_grasp.joint_path, grasp_j6);
  TurnJ6KeepingTcp(a, &down.joint_path, grasp_j6, Measured(a, down));
  StraightenVertical(a, &down.joint_path, grasp, 0.0);
  down.q = down.joint_path.back();
  const Eigen::Vector3d at_tcp = MeasuredAt(a, at->q, release_precision.lever);
  const double release_j6 = J6ForJawYaw(a, at->q, BestJawYaw(a, target, &part, target_hole));
  if (!above->joint_path.empty()) above->joint_path.front() = down.joint_path.back();
  lift->q = down.joint_path.back();
  BlendJ6(&above->joint_path, release_j6);
  TurnJ6KeepingTcp(a, &at->joint_path, release_j6, at_tcp, release_precision.lever);
  StraightenVertical(a, &at->joint_path, tcp_target, release_precision.lever);
  at->q = at->joint_path.back();

  Cycle c;
  c.grasp_tcp = grasp;
  c.release_tcp = tcp_target;
  c.part_grasp_after = Measured(a, *at) + offset;
  auto tail = [](const std::vector<hw::Joints>& path, double tolerance = kPathTolerance) {
    const std::vector<hw::Joints> simple = SimplifyJointPath(path, tolerance);
    return std::vector<hw::Joints>(simple.begin() + (simple.empty() ? 0 : 1), simple.end());
  };
  auto back = [](const std::vector<hw::Joints>& path) {
    const std::vector<hw::Joints> simple = SimplifyJointPath(path, kPathTolerance);
    std::vector<hw::Joints> r(simple.rbegin(), simple.rend());
    if (!r.empty()) r.erase(r.begin());
    return r;
  };
  c.actions.push_back({io::StepType::kMove, tail(to_grasp.joint_path, kTransitTolerance), {}});
  c.actions.push_back({io::StepType::kMove, tail(down.joint_path), {}});
  c.actions.push_back({io::StepType::kGrasp, {}, grasp});
  SetJ6(&lift->joint_path, grasp_j6);
  c.actions.push_back({io::StepType::kMove, tail(lift->joint_path), {}});
  c.actions.push_back({io::StepType::kMove, tail(above->joint_path, kTransitTolerance), {}});
  c.actions.push_back({io::StepType::kMove, tail(at->joint_path, kHolePathTolerance), {}});
  c.actions.push_back({io::StepType::kRelease, {}, tcp_target});
  c.actions.push_back({io::StepType::kMove, back(at->joint_path), {}});
  c.actions.push_back({io::StepType::kMove, {space_.arm(a).home()}, {}});
  if (!Time(a, &c, why)) return std::nullopt;
  return c;
}

double Session::BestJawYaw(int a, const Eigen::Vector3d& p, const Part* part, int hole) const {
  JawObstacles obstacles;
  for (const Part& q : parts_) {
    if (&q == part || !q.on_tray) continue;
    obstacles.discs.push_back({q.position.head<2>(), 0.5 * q.kind->diameter});
  }
  for (int h = 0; h < static_cast<int>(holes_.size()); ++h) {
    if (h == hole || !holes_[h].taken) continue;
    obstacles.discs.push_back(
        {holes_[h].geometry.top.head<2>(), 0.5 * holes_[h].geometry.diameter});
  }
  const int own_stand = hole >= 0 ? holes_[hole].stand : -1;
  const io::Catalogue& catalogue = space_.cell().catalogue();
  for (int s = 0; s < static_cast<int>(stands_.size()); ++s) {
    if (s == own_stand) continue;
    const io::SceneObject* o = problem_.scene.Find(stands_[s].id);
    const io::ObjectKind& kind = catalogue.Get(o->kind);
    obstacles.boxes.push_back({o->position.head<2>(), o->yaw, kind.length, kind.width});
  }
  return plan::BestJawYaw(p.head<2>(), obstacles, space_.arm(a).description.gripper.finger_offset);
}

double Session::J6ForJawYaw(int a, const hw::Joints& q, double yaw) const {
  const JawSensor& sensor = space_.jaw_sensor(a);
  return plan::J6ForJawYaw(space_.arm(a), q, yaw,
                           [&](const hw::Joints& x) { return sensor.JawYaw(x); });
}

void Session::TurnJ6KeepingTcp(int a, std::vector<hw::Joints>* path, double j6,
                               const Eigen::Vector3d& tcp, double lever) {
  if (path->empty()) return;
  SetJ6(path, j6);
  hw::Joints end = path->back();
  const hw::Joints before = end;
  Eigen::VectorXd outputs;
  Eigen::Matrix<double, Eigen::Dynamic, 6> jacobian;
  for (int round = 0; round < 4; ++round) {
    const Eigen::Vector3d miss = tcp - MeasuredAt(a, end, lever);
    if (miss.norm() < 2e-5) break;
    bodies_[a].Evaluate(end, &outputs, &jacobian);
    const Eigen::Matrix<double, 3, 5> j = jacobian.topLeftCorner<3, 5>();
    const Eigen::Matrix<double, 5, 1> step = j.transpose() * (j * j.transpose()).ldlt().solve(miss);
    end.head<5>() += step;
  }
  const hw::Joints shift = end - before;
  for (hw::Joints& q : *path) q.head<5>() += shift.head<5>();
}

void Session::StraightenVertical(int a, std::vector<hw::Joints>* path,
                                 const Eigen::Vector3d& target, double lever) {
  if (space_.sensor(a) == nullptr) return;
  constexpr double kBlend = 0.01;  // m
  const double full_below = target.z() + kPreEntry;
  Eigen::VectorXd outputs;
  Eigen::Matrix<double, Eigen::Dynamic, 6> jacobian;
  for (std::size_t k = 1; k < path->size(); ++k) {
    hw::Joints& q = (*path)[k];
    for (int round = 0; round < 3; ++round) {
      const Eigen::Vector3d p = MeasuredAt(a, q, lever);
      const double weight = std::clamp((full_below + kBlend - p.z()) / kBlend, 0.0, 1.0);
      // Nor below the target: a reach's correction rounds may overshoot the end of a step
      // downwards before coming back, which in a hole presses the part through its floor.
      const Eigen::Vector3d miss(weight * (target.x() - p.x()), weight * (target.y() - p.y()),
                                 std::max(0.0, target.z() - p.z()));
      if (miss.norm() < 1e-5) break;
      bodies_[a].Evaluate(q, &outputs, &jacobian);
      const Eigen::Matrix<double, 3, 5> j = jacobian.topLeftCorner<3, 5>();
      q.head<5>() += j.transpose() * (j * j.transpose()).ldlt().solve(miss);
    }
  }
}

void Session::SetJ6(std::vector<hw::Joints>* path, double j6) {
  for (hw::Joints& q : *path) q[5] = j6;
}

void Session::BlendJ6(std::vector<hw::Joints>* path, double j6) {
  if (path->size() < 2) return;
  const double from = path->front()[5];
  for (std::size_t k = 1; k < path->size(); ++k) {
    (*path)[k][5] = from + (j6 - from) * static_cast<double>(k) / (path->size() - 1);
  }
}

bool Session::Time(int a, Cycle* c, std::string* why) {
  std::vector<double> t;
  std::vector<hw::Joints> q;
  hw::Joints here = space_.arm(a).home();
  double now = 0.0;
  t.push_back(0.0);
  q.push_back(here);
  for (const Action& action : c->actions) {
    if (action.type != io::StepType::kMove) {
      now += options_.gripper_time;
      t.push_back(now);
      q.push_back(here);
      c->ends.push_back(now);
      continue;
    }
    std::vector<hw::Joints> waypoints = {here};
    waypoints.insert(waypoints.end(), action.path.begin(), action.path.end());
    const hw::TrajectoryTimingResult timed =
        hw::TimeJointPath(waypoints, space_.arm(a).model, options_.timing);
    if (!timed.ok()) {
      *why = "motion timing: " + timed.message;
      return false;
    }
    for (std::size_t k = 1; k < timed.path.t.size(); ++k) {
      t.push_back(now + timed.path.t[k]);
      q.push_back(timed.path.q[k]);
    }
    if (timed.path.t.size() >= 2) {
      now += timed.path.duration();
      here = timed.path.q.back();
    }
    c->ends.push_back(now);
  }
  c->duration = now;
  c->predicted = checker_.Predict(bodies_[a], t, q);
  for (std::size_t k = 0; k < q.size(); k += 8) {
    c->anticipated_tcp.push_back(bodies_[a].Outputs(q[k]).head<3>());
  }
  return true;
}

}  // namespace bodyspace::plan::event_driven
