#include "plan/engineered_cell.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <sstream>

#include "hw/reachability.h"
#include "hw/world.h"
#include "io/error.h"
#include "plan/jaw_clearance.h"
#include "plan/jaw_sensor.h"

namespace bodyspace::plan {
namespace {

std::string PointKey(int a, const Eigen::Vector3d& p, double yaw) {
  std::ostringstream key;
  key << a << ":" << std::lround(p.x() * 1e5) << ":" << std::lround(p.y() * 1e5) << ":"
      << std::lround(p.z() * 1e5) << ":" << std::lround(yaw * 1e4);
  return key.str();
}

}  // namespace

bool EngineeredCellOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& what) {
    if (error != nullptr) *error = what;
    return false;
  };
  std::string nested;
  if (!ik.IsValid(&nested)) return fail("ik." + nested);
  if (!timing.IsValid(&nested)) return fail("timing." + nested);
  if (!(approach_height > 0.0 && approach_height <= 0.3)) {
    return fail("approach_height: must be in (0, 0.3] m, got " + std::to_string(approach_height));
  }
  if (!(min_approach_height > 0.0 && min_approach_height <= approach_height)) {
    return fail("min_approach_height: must be in (0, approach_height] m, got " +
                std::to_string(min_approach_height));
  }
  if (!(line_step > 0.0 && line_step <= min_approach_height)) {
    return fail("line_step: must be in (0, approach_height] m, got " + std::to_string(line_step));
  }
  if (!(release_lift >= 0.0 && release_lift < 0.002)) {
    return fail("release_lift: must be in [0, 2) mm (the release height tolerance), got " +
                std::to_string(release_lift) + " m");
  }
  if (!(gripper_time >= 0.2 && gripper_time <= 10.0)) {
    return fail("gripper_time: must be in [0.2, 10] s (the PG70 needs 0.2 s), got " +
                std::to_string(gripper_time));
  }
  if (!(shared_band_width >= 0.0)) return fail("shared_band_width: must be >= 0 m");
  if (!(handover_clearance >= 0.03)) {
    return fail("handover_clearance: must leave room for the fingers (>= 0.03 m), got " +
                std::to_string(handover_clearance));
  }
  if (handover_xy && !handover_xy->allFinite()) return fail("handover_xy: must be finite");
  return true;
}

std::map<std::string, std::string> CalibratedUrdfsFromArguments(
    const std::vector<std::string>& args) {
  std::map<std::string, std::string> urdfs;
  for (const std::string& c : args) {
    const std::size_t eq = c.find('=');
    if (eq == std::string::npos || eq == 0 || eq + 1 == c.size()) {
      throw Error("--calibration " + c + ": expected ARM=DIR");
    }
    std::filesystem::path path = c.substr(eq + 1);
    if (std::filesystem::is_directory(path)) path /= "calibrated.urdf";
    urdfs[c.substr(0, eq)] = path.string();
  }
  return urdfs;
}

const char* ToString(EngineeredKinematics k) {
  switch (k) {
    case EngineeredKinematics::kNominal:
      return "nominal";
    case EngineeredKinematics::kCalibrated:
      return "calibrated";
    case EngineeredKinematics::kExact:
      return "exact";
  }
  return "unknown";
}

EngineeredKinematics EngineeredKinematicsFromString(const std::string& name) {
  for (EngineeredKinematics k : {EngineeredKinematics::kNominal, EngineeredKinematics::kCalibrated,
                                 EngineeredKinematics::kExact}) {
    if (name == ToString(k)) return k;
  }
  throw Error("unknown engineered kinematics \"" + name + "\" (nominal, calibrated, exact)");
}

EngineeredCell::EngineeredCell(const hw::Cell& cell, const io::Scene& scene,
                               const EngineeredCellOptions& options)
    : cell_(cell), options_(options) {
  std::string error;
  if (!options.IsValid(&error)) throw Error("EngineeredCellOptions: " + error);
  switch (options.kinematics) {
    case EngineeredKinematics::kNominal:
      arms_ = cell.arms();
      break;
    case EngineeredKinematics::kExact:
      arms_ = cell.true_arms();
      break;
    case EngineeredKinematics::kCalibrated:
      for (const hw::Arm& arm : cell.arms()) {
        const auto it = options.calibrated_urdfs.find(arm.name());
        Require(it != options.calibrated_urdfs.end(), "engineered baseline",
                "no calibrated URDF for arm '" + arm.name() + "' (calibrated kinematics)");
        hw::Arm calibrated = arm;
        calibrated.model =
            hw::RobotModel::FromUrdfFile(it->second, {cell.description().packages, std::nullopt});
        arms_.push_back(std::move(calibrated));
      }
      break;
  }
  for (const hw::Arm& arm : arms_) kdl_.push_back(std::make_unique<KdlArm>(arm, options.ik));
  const io::Catalogue& catalogue = cell.catalogue();
  for (const io::SceneObject& o : scene.objects) {
    const io::ObjectKind& kind = catalogue.Get(o.kind);
    if (!kind.IsStand()) continue;
    Stand s;
    s.id = o.id;
    s.accepts = kind.accepts;
    for (const io::HoleInWorld& h : io::HolesOf(o, kind)) {
      Hole hole;
      hole.geometry = h;
      hole.accepts = kind.accepts;
      hole.stand = static_cast<int>(stands_.size());
      hole.filled = h.filled;
      // Across the stand: the fingers stay clear of the fuses in the neighbouring holes.
      hole.jaw_yaw = std::remainder(o.yaw + 0.5 * M_PI, M_PI);
      if (const io::ObjectKind* part = catalogue.Find(kind.accepts)) {
        hole.insertion[part->name] = hw::InsertionPointOf(h, *part);
      }
      s.holes.push_back(static_cast<int>(holes_.size()));
      holes_.push_back(hole);
    }
    stands_.push_back(s);
  }
  for (const io::SceneObject& o : scene.objects) {
    const io::ObjectKind& kind = catalogue.Get(o.kind);
    if (kind.IsStand()) continue;
    Part p;
    p.id = o.id;
    p.kind = &kind;
    p.grasp = hw::GraspPointOf(o, kind);
    p.jaw_yaw = BestJawYaw(o.position, scene, o.id);
    parts_.push_back(p);
  }
  for (Part& p : parts_) {
    for (int a = 0; a < num_arms(); ++a) {
      if (Line(a, p.grasp, p.jaw_yaw).ok) p.reaching.push_back(a);
    }
    p.owner = ZoneOwner(p.grasp, p.reaching);
  }
  ChooseHandover(scene);
}

EngineeredCell::~EngineeredCell() = default;

namespace {
// The arm's home TCP (xy): the station the zones are drawn around.
Eigen::Vector2d Station(const hw::Arm& arm) { return arm.TcpInWorld(arm.home()).head<2>(); }
}  // namespace

int EngineeredCell::ZoneOwner(const Eigen::Vector3d& p, const std::vector<int>& reaching) const {
  int best = -1;
  double best_d = std::numeric_limits<double>::infinity();
  for (int a : reaching) {
    const double d = (p.head<2>() - Station(arms_[a])).norm();
    if (d < best_d) best_d = d, best = a;
  }
  return best;
}

// A grasp or release point within this of the boundary counts as the arm's own half (the
// hand-over spot lies on it), m.
constexpr double kBoundaryTolerance = 0.02;
// No capsule surface may reach closer than this to the far edge of the band (m): an arm inside
// its exclusive zone then keeps the simulator's 10 mm arm-arm margin from the mutex holder.
constexpr double kBandEdgeClearance = 0.015;

double EngineeredCell::ZoneCoordinate(int a, const Eigen::Vector3d& p) const {
  // The signed distance to the perpendicular bisector of the two stations, positive towards the
  // other one; with more arms the largest over them (the arm's Voronoi cell).
  const Eigen::Vector2d own = Station(arms_[a]);
  double z = -std::numeric_limits<double>::infinity();
  for (int b = 0; b < num_arms(); ++b) {
    if (b == a) continue;
    const Eigen::Vector2d other = Station(arms_[b]);
    const Eigen::Vector2d u = (other - own).normalized();
    z = std::max(z, (p.head<2>() - 0.5 * (own + other)).dot(u));
  }
  return z;
}

bool EngineeredCell::InBand(const Eigen::Vector3d& p) const {
  if (num_arms() < 2) return false;
  double z = std::numeric_limits<double>::infinity();
  for (int a = 0; a < num_arms(); ++a) z = std::min(z, std::abs(ZoneCoordinate(a, p)));
  return z <= options_.shared_band_width;
}

int EngineeredCell::ZoneState(int a, const hw::Joints& q) const {
  if (num_arms() < 2) return 0;
  int state = 0;
  for (const hw::Capsule& c : arms_[a].CapsulesInWorld(q)) {
    for (const Eigen::Vector3d& e : {c.a, c.b}) {
      const double z = ZoneCoordinate(a, e);
      if (z + c.radius > options_.shared_band_width - kBandEdgeClearance) return 2;
      if (z + c.radius >= -options_.shared_band_width) state = 1;
    }
  }
  return state;
}

std::string EngineeredCell::ReachWhy(int a, int part) {
  const Part& p = parts_[part];
  const LinePath& line = Line(a, p.grasp, p.jaw_yaw);
  return line.ok ? std::string() : line.why;
}

bool EngineeredCell::Usable(int a, const Eigen::Vector3d& p) const {
  return ZoneCoordinate(a, p) <= kBoundaryTolerance;
}

bool EngineeredCell::UsablePart(int a, int part) const {
  const Part& p = parts_[part];
  return std::find(p.reaching.begin(), p.reaching.end(), a) != p.reaching.end() &&
         Usable(a, p.grasp);
}

bool EngineeredCell::UsableHole(int a, int hole, const io::ObjectKind& part_kind) {
  const Hole& h = holes_[hole];
  if (h.filled || h.accepts != part_kind.name) return false;
  auto it = h.insertion.find(part_kind.name);
  if (it == h.insertion.end()) return false;
  return Usable(a, it->second) && Line(a, it->second, h.jaw_yaw).ok;
}

std::optional<Eigen::Vector3d> EngineeredCell::HandoverGrasp(const io::ObjectKind& kind) const {
  if (!handover_) return std::nullopt;
  io::SceneObject spot;
  spot.position = Eigen::Vector3d(handover_->x(), handover_->y(), 0.0);
  return hw::GraspPointOf(spot, kind);
}

bool EngineeredCell::HandoverReached(int a) const { return handover_ && handover_reached_[a] != 0; }

void EngineeredCell::ChooseHandover(const io::Scene& scene) {
  handover_reached_.assign(num_arms(), 0);
  const io::Catalogue& catalogue = cell_.catalogue();
  std::vector<const io::ObjectKind*> kinds;
  for (const Part& p : parts_) {
    if (std::find(kinds.begin(), kinds.end(), p.kind) == kinds.end()) kinds.push_back(p.kind);
  }
  if (kinds.empty() || num_arms() < 2) {
    handover_message_ = "no hand-over spot needed";
    return;
  }
  auto free_at = [&](const Eigen::Vector2d& xy) {
    io::SceneObject spot;
    spot.position = Eigen::Vector3d(xy.x(), xy.y(), 0.0);
    const io::TrayDescription& tray = cell_.tray();
    for (const io::ObjectKind* k : kinds) {
      spot.kind = k->name;
      const double edge = 0.5 * k->diameter + 0.02;
      if ((xy.array() < tray.min_xy.array() + edge).any() ||
          (xy.array() > tray.max_xy.array() - edge).any()) {
        return false;
      }
      for (const io::SceneObject& o : scene.objects) {
        if (io::FootprintsOverlap(spot, *k, o, catalogue.Get(o.kind), options_.handover_clearance))
          return false;
      }
    }
    return true;
  };
  auto reached_by = [&](const Eigen::Vector2d& xy, std::vector<char>* by) {
    int n = 0;
    by->assign(num_arms(), 0);
    for (int a = 0; a < num_arms(); ++a) {
      bool all = true;
      for (const io::ObjectKind* k : kinds) {
        io::SceneObject spot;
        spot.position = Eigen::Vector3d(xy.x(), xy.y(), 0.0);
        const Eigen::Vector3d grasp = hw::GraspPointOf(spot, *k);
        const LinePath& line = Line(a, grasp, 0.0);
        all = all && Usable(a, grasp) && line.ok && ZoneState(a, line.above) < 2 &&
              ZoneState(a, line.down.back()) < 2;
      }
      (*by)[a] = all;
      n += all;
    }
    return n;
  };
  if (options_.handover_xy) {
    std::vector<char> by;
    if (!free_at(*options_.handover_xy)) {
      handover_message_ = "the configured hand-over spot is occupied";
      return;
    }
    if (reached_by(*options_.handover_xy, &by) < 2) {
      handover_message_ = "fewer than two arms reach the configured hand-over spot";
      return;
    }
    handover_ = options_.handover_xy;
    handover_reached_ = by;
    handover_message_ = "configured";
    return;
  }
  // Candidates on a 1 cm grid, by how central they are in the band, then by their distance from
  // the middle between the two nearest stations.
  const io::TrayDescription& tray = cell_.tray();
  std::vector<std::pair<double, Eigen::Vector2d>> candidates;
  std::vector<Eigen::Vector2d> stations;
  for (const hw::Arm& arm : arms_) stations.push_back(Station(arm));
  const Eigen::Vector2d middle = 0.5 * (stations[0] + stations[1]);
  for (double x = tray.min_xy.x(); x <= tray.max_xy.x(); x += 0.01) {
    for (double y = tray.min_xy.y(); y <= tray.max_xy.y(); y += 0.01) {
      const Eigen::Vector2d xy(x, y);
      std::vector<double> d;
      for (const Eigen::Vector2d& s : stations) d.push_back((xy - s).norm());
      std::sort(d.begin(), d.end());
      candidates.push_back({(d[1] - d[0]) + 0.25 * (xy - middle).norm(), xy});
    }
  }
  std::sort(candidates.begin(), candidates.end(),
            [](const auto& x, const auto& y) { return x.first < y.first; });
  int tried = 0;
  for (const auto& [score, xy] : candidates) {
    if (!free_at(xy)) continue;
    std::vector<char> by;
    if (reached_by(xy, &by) >= 2) {
      handover_ = xy;
      handover_reached_ = by;
      std::ostringstream m;
      m.precision(3);
      m << "hand-over spot at (" << xy.x() << ", " << xy.y() << ") m";
      handover_message_ = m.str();
      return;
    }
    if (++tried >= 60) break;
  }
  handover_message_ = "no free tray point that two arms reach";
}

double EngineeredCell::BestJawYaw(const Eigen::Vector3d& p, const io::Scene& scene,
                                  const std::string& skip) const {
  const io::Catalogue& catalogue = cell_.catalogue();
  JawObstacles obstacles;
  for (const io::SceneObject& o : scene.objects) {
    if (o.id == skip) continue;
    const io::ObjectKind& kind = catalogue.Get(o.kind);
    if (kind.IsStand()) {
      obstacles.boxes.push_back({o.position.head<2>(), o.yaw, kind.length, kind.width});
    } else {
      obstacles.discs.push_back({o.position.head<2>(), 0.5 * kind.diameter});
    }
  }
  double widest = 0.0;  // chosen before its arm: the cell's widest fingers keep every arm clear
  for (const hw::Arm& a : cell_.arms())
    widest = std::max(widest, a.description.gripper.finger_offset);
  return plan::BestJawYaw(p.head<2>(), obstacles, widest);
}

double EngineeredCell::J6ForJawYaw(int a, const hw::Joints& q, double yaw) const {
  const hw::Arm& arm = arms_[a];
  return plan::J6ForJawYaw(arm, q, yaw, [&](const hw::Joints& x) {
    const Eigen::Vector3d axis =
        (arm.world_from_base.linear() * kdl_[a]->BaseFromTcp(x).linear()).col(0);
    return std::atan2(axis.y(), axis.x());
  });
}

const EngineeredCell::LinePath& EngineeredCell::Line(int a, const Eigen::Vector3d& point,
                                                     double jaw_yaw) {
  const std::string key = PointKey(a, point, jaw_yaw);
  auto it = lines_.find(key);
  if (it != lines_.end()) return it->second;
  LinePath line;
  const hw::Arm& arm = arms_[a];
  // The TCP lies on j6's axis for both reference arms: j6 then turns the jaws without moving
  // the TCP or the tool axis, so it is set once for the whole line.
  const bool j6_free = arm.model.reach_geometry().tcp_on_wrist_axis;
  // The full approach height first; lower ones at the edge of the arm's reach.
  for (double height = options_.approach_height;
       height >= options_.min_approach_height - 1e-9 && !line.ok; height -= 0.01) {
    const Eigen::Vector3d above = point + Eigen::Vector3d(0, 0, height);
    const KdlIkResult top = kdl_[a]->SolveTopDown(above, arm.home());
    if (!top.ok()) {
      line.why = std::string("KDL finds no top-down solution ") +
                 std::to_string(static_cast<int>(std::lround(height * 1e3))) + " mm above it (" +
                 ToString(top.status) + ")";
      continue;
    }
    line.above = top.q;
    if (j6_free) line.above[5] = J6ForJawYaw(a, top.q, jaw_yaw);
    const int n = std::max(1, static_cast<int>(std::ceil(height / options_.line_step)));
    hw::Joints prev = line.above;
    line.ok = true;
    line.down.clear();
    for (int k = 1; k <= n; ++k) {
      const Eigen::Vector3d p = above - (static_cast<double>(k) / n) * (above - point);
      const KdlIkResult r = kdl_[a]->SolveTopDown(p, prev);
      hw::Joints q = r.q;
      if (j6_free) q[5] = line.above[5];
      const bool table_ok = hw::TableClearance(arm, q) >= options_.ik.table_clearance;
      if (!r.ok() || !table_ok || (q - prev).cwiseAbs().maxCoeff() > 0.3) {
        std::ostringstream why;
        why.precision(3);
        why << "KDL finds no continuous vertical line down to it (at " << (p.z() - point.z()) * 1e3
            << " mm above: "
            << (table_ok ? ToString(r.status) : "the gripper turned into the table") << ")";
        line.ok = false;
        line.why = why.str();
        line.down.clear();
        break;
      }
      line.down.push_back(q);
      prev = q;
    }
  }
  if (line.ok) line.why.clear();
  return lines_.emplace(key, std::move(line)).first->second;
}

double EngineeredCell::TimeMove(int a, const hw::Joints& from, const std::vector<hw::Joints>& path,
                                hw::Joints* to) const {
  std::vector<hw::Joints> waypoints = {from};
  waypoints.insert(waypoints.end(), path.begin(), path.end());
  const hw::TrajectoryTimingResult timed =
      hw::TimeJointPath(waypoints, arms_[a].model, options_.timing);
  if (!timed.ok()) throw Error("engineered cell: motion timing: " + timed.message);
  *to = path.empty() ? from : path.back();
  return timed.path.t.size() >= 2 ? timed.path.duration() : 0.0;
}

const MotionCycle* EngineeredCell::Cycle(const CellTask& task, bool pickup_leg, std::string* why) {
  const Part& part = parts_[task.part];
  const bool relocation = task.pickup_arm >= 0;
  const int a = pickup_leg ? task.pickup_arm : task.arm;
  std::ostringstream key;
  key << a << ":" << task.part << ":" << task.hole << ":"
      << (relocation ? (pickup_leg ? "p" : "d") : "x");
  auto found = cycles_.find(key.str());
  if (found != cycles_.end()) return found->second.get();
  auto failed = cycle_failures_.find(key.str());
  if (failed != cycle_failures_.end()) {
    if (why != nullptr) *why = failed->second;
    return nullptr;
  }
  auto fail = [&](const std::string& what) -> const MotionCycle* {
    cycle_failures_[key.str()] = what;
    if (why != nullptr) *why = what;
    return nullptr;
  };
  Eigen::Vector3d from = part.grasp, to = Eigen::Vector3d::Zero();
  double from_yaw = part.jaw_yaw, to_yaw = 0.0;
  std::optional<Eigen::Vector3d> spot = HandoverGrasp(*part.kind);
  if (relocation && !spot) return fail("no hand-over spot: " + handover_message_);
  if (relocation && pickup_leg) from = *spot, from_yaw = 0.0;
  if (relocation && !pickup_leg) {
    to = *spot;
  } else {
    const Hole& h = holes_[task.hole];
    auto it = h.insertion.find(part.kind->name);
    if (it == h.insertion.end())
      return fail("hole " + h.geometry.name + " does not take " + part.kind->name);
    to = it->second, to_yaw = h.jaw_yaw;
  }
  const Eigen::Vector3d release = to + Eigen::Vector3d(0, 0, options_.release_lift);
  const LinePath& g = Line(a, from, from_yaw);
  if (!g.ok) return fail(ArmName(a) + " at the grasp: " + g.why);
  const LinePath& t = Line(a, release, to_yaw);
  if (!t.ok) return fail(ArmName(a) + " at the release: " + t.why);

  auto c = std::make_unique<MotionCycle>();
  c->arm = a;
  c->grasp_tcp = from;
  c->release_tcp = release;
  const hw::Arm& arm = arms_[a];
  auto reverse_up = [](const LinePath& l) {
    std::vector<hw::Joints> up(l.down.rbegin(), l.down.rend());
    if (!up.empty()) up.erase(up.begin());
    up.push_back(l.above);
    return up;
  };
  int worst_zone = 0;
  auto band_along = [&](const hw::Joints& start, const std::vector<hw::Joints>& path) {
    hw::Joints prev = start;
    int state = 0;
    for (const hw::Joints& q : path) {
      const int samples =
          std::max(1, static_cast<int>(std::ceil((q - prev).cwiseAbs().maxCoeff() / 0.05)));
      for (int k = 1; k <= samples; ++k) {
        state =
            std::max(state, ZoneState(a, prev + (static_cast<double>(k) / samples) * (q - prev)));
      }
      prev = q;
    }
    worst_zone = std::max(worst_zone, state);
    return state >= 1;
  };
  hw::Joints here = arm.home();
  auto move = [&](std::vector<hw::Joints> path) {
    CycleStep s;
    s.type = io::StepType::kMove;
    s.in_band = band_along(here, path);
    s.duration = TimeMove(a, here, path, &here);
    s.path = std::move(path);
    c->steps.push_back(std::move(s));
  };
  auto gripper = [&](io::StepType type, const Eigen::Vector3d& tcp) {
    CycleStep s;
    s.type = type;
    s.tcp = tcp;
    s.in_band = ZoneState(a, here) >= 1;
    s.duration = options_.gripper_time;
    c->steps.push_back(std::move(s));
  };
  move({g.above});
  move(g.down);
  gripper(io::StepType::kGrasp, from);
  move(reverse_up(g));
  move({t.above});
  move(t.down);
  gripper(io::StepType::kRelease, release);
  c->release_step = static_cast<int>(c->steps.size()) - 1;
  move(reverse_up(t));
  move({arm.home()});
  if (worst_zone >= 2) {
    return fail(ArmName(a) + " would put a link into another arm's half of the tray");
  }
  double now = 0.0;
  for (int k = 0; k < static_cast<int>(c->steps.size()); ++k) {
    const CycleStep& s = c->steps[k];
    const bool band = s.in_band || options_.mutex_whole_cycle;
    if (band && c->enter < 0) c->enter = k, c->enter_time = now;
    now += s.duration;
    if (band) c->leave = k, c->leave_time = now;
    if (k == c->release_step) c->release_end = now;
  }
  c->duration = now;
  return cycles_.emplace(key.str(), std::move(c)).first->second.get();
}

bool EngineeredCell::TaskCycles(const CellTask& task, std::vector<const MotionCycle*>* cycles,
                                std::string* why) {
  cycles->clear();
  const MotionCycle* first = Cycle(task, false, why);
  if (first == nullptr) return false;
  cycles->push_back(first);
  if (task.pickup_arm >= 0) {
    const MotionCycle* second = Cycle(task, true, why);
    if (second == nullptr) return false;
    cycles->push_back(second);
  }
  return true;
}

Dispatched EngineeredCell::Dispatch(const MotionCycle& cycle, int index, double part_ready,
                                    int part_ready_from, CellClock* clock) {
  Dispatched d;
  d.cycle = &cycle;
  const int a = cycle.arm;
  d.start = clock->arm_free[a];
  double t = d.start;
  if (part_ready > t + 1e-12) {
    d.home_wait = part_ready - t;
    d.home_wait_for = part_ready_from;
    t = part_ready;
  }
  if (cycle.uses_mutex() && clock->mutex_arm >= 0 && clock->mutex_arm != a) {
    const double wanted = t + cycle.enter_time;
    if (clock->mutex_free > wanted + 1e-12) {
      d.mutex_wait = clock->mutex_free - wanted;
      d.mutex_wait_for = clock->mutex_cycle;
    }
  }
  const double w = d.mutex_wait;
  d.end = t + w + cycle.duration;
  d.release_end =
      t + cycle.release_end + (cycle.release_step >= cycle.enter && cycle.enter >= 0 ? w : 0.0);
  d.leave_end = t + w + cycle.leave_time;
  clock->arm_free[a] = d.end;
  if (cycle.uses_mutex()) {
    clock->mutex_free = d.leave_end;
    clock->mutex_arm = a;
    clock->mutex_cycle = index;
  }
  return d;
}

}  // namespace bodyspace::plan
