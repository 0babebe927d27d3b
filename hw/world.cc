#include "hw/world.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>
#include <sstream>

#include "hw/reachability.h"
#include "io/error.h"

namespace bodyspace::hw {
namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();

std::string Mm(double metres) {
  std::ostringstream s;
  s.precision(3);
  s << metres * 1000.0 << " mm";
  return s.str();
}

std::string Deg(double rad) {
  std::ostringstream s;
  s.precision(3);
  s << rad * 180.0 / M_PI << " deg";
  return s.str();
}

Eigen::Isometry3d Upright(const Eigen::Vector3d& position, double yaw) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translate(position);
  t.rotate(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()));
  return t;
}

// Yaw of a frame's x axis about world z (for upright parts).
double YawOf(const Eigen::Isometry3d& t) {
  const Eigen::Vector3d x = t.linear().col(0);
  return std::atan2(x.y(), x.x());
}

double AngleFrom(const Eigen::Vector3d& axis, const Eigen::Vector3d& reference) {
  return std::acos(std::clamp(axis.normalized().dot(reference), -1.0, 1.0));
}

WorldAction Failure(std::string message, double error = 0.0, double limit = 0.0) {
  return WorldAction{false, std::move(message), error, limit};
}

}  // namespace

Eigen::Vector3d GraspPointOf(const io::SceneObject& part, const io::ObjectKind& kind) {
  return part.position + Eigen::Vector3d(0, 0, kind.height - kind.grasp_below_top);
}

Eigen::Vector3d InsertionPointOf(const io::HoleInWorld& hole, const io::ObjectKind& part_kind) {
  return hole.top +
         Eigen::Vector3d(0, 0, -hole.depth + part_kind.height - part_kind.grasp_below_top);
}

bool WorldOptions::IsValid(std::string* error) const {
  auto check = [&](double v, double lo, double hi, const char* name, const char* unit) {
    if (v >= lo && v <= hi) return true;
    if (error != nullptr) {
      std::ostringstream s;
      s << name << " = " << v << " " << unit << ": must be in [" << lo << ", " << hi << "]";
      *error = s.str();
    }
    return false;
  };
  auto check_margins = [&](const std::map<std::string, double>& margins, const char* name) {
    for (const auto& [key, m] : margins) {
      if (m >= 0.0 && m <= 0.05) continue;
      if (error != nullptr) {
        std::ostringstream s;
        s << name << "[" << key << "] = " << m << " m: must be in [0, 0.05]";
        *error = s.str();
      }
      return false;
    }
    return true;
  };
  return check(grasp_position_tolerance, 0.0, 0.05, "grasp_position_tolerance", "m") &&
         check(grasp_axis_tolerance, 0.0, M_PI / 4, "grasp_axis_tolerance", "rad") &&
         check(insertion_tolerance, 0.0, 0.02, "insertion_tolerance", "m") &&
         check(release_height_tolerance, 0.0, 0.05, "release_height_tolerance", "m") &&
         check(release_axis_tolerance, 0.0, M_PI / 4, "release_axis_tolerance", "rad") &&
         check(put_down_clearance, 0.0, 0.2, "put_down_clearance", "m") &&
         check(contact_tolerance, 0.0, 0.01, "contact_tolerance", "m") &&
         check_margins(grasp_margins, "grasp_margins") &&
         check_margins(insertion_margins, "insertion_margins");
}

double LessInQuadrature(double tolerance, double margin) {
  return margin >= tolerance ? 0.0 : std::sqrt(tolerance * tolerance - margin * margin);
}

namespace {

double MarginOf(const std::map<std::string, double>& margins, const std::string& key) {
  const auto it = margins.find(key);
  return it != margins.end() ? it->second : 0.0;
}

}  // namespace

double WorldOptions::GraspToleranceFor(const std::string& part) const {
  return LessInQuadrature(grasp_position_tolerance, MarginOf(grasp_margins, part));
}

double WorldOptions::InsertionToleranceFor(const std::string& hole) const {
  return LessInQuadrature(insertion_tolerance, MarginOf(insertion_margins, hole));
}

World::World(const io::Scene& scene, const io::Catalogue& catalogue,
             const io::TrayDescription& tray, int num_arms, const WorldOptions& options)
    : options_(options), tray_(tray), held_(std::max(0, num_arms), -1) {
  for (const io::SceneObject& o : scene.objects) {
    WorldObject w;
    w.id = o.id;
    w.kind = catalogue.Get(o.kind);
    w.world_from_object = Upright(o.position, o.yaw);
    objects_.push_back(std::move(w));
  }
  // Holes after all objects, so object indices stay those of the scene.
  const int scene_objects = static_cast<int>(objects_.size());
  for (int i = 0; i < scene_objects; ++i) {
    if (!objects_[i].IsStand()) continue;
    const io::SceneObject& stand = scene.objects[i];
    for (const io::HoleInWorld& h : io::HolesOf(stand, objects_[i].kind)) {
      WorldHole wh;
      wh.hole = h;
      wh.stand = i;
      if (h.filled) {
        // The scene says a part stands there: an obstacle without a scene id.
        WorldObject part;
        part.id = h.name + ":part";
        part.kind = catalogue.Get(objects_[i].kind.accepts);
        part.world_from_object = Upright(h.top - Eigen::Vector3d(0, 0, h.depth), stand.yaw);
        part.state = PartState::kInHole;
        part.hole = h.name;
        part.from_filled_hole = true;
        wh.part = static_cast<int>(objects_.size());
        objects_.push_back(std::move(part));
      }
      holes_.push_back(wh);
    }
  }
}

int World::FindObject(const std::string& id) const {
  for (std::size_t i = 0; i < objects_.size(); ++i) {
    if (objects_[i].id == id) return static_cast<int>(i);
  }
  return -1;
}

int World::FindHole(const std::string& name) const {
  for (std::size_t i = 0; i < holes_.size(); ++i) {
    if (holes_[i].hole.name == name) return static_cast<int>(i);
  }
  return -1;
}

WorldAction World::Grasp(int arm, const std::string& object_id,
                         const Eigen::Isometry3d& world_from_tcp) {
  assert(arm >= 0 && arm < static_cast<int>(held_.size()));
  if (held_[arm] >= 0) {
    return Failure("the gripper already holds " + objects_[held_[arm]].id);
  }
  const int i = FindObject(object_id);
  if (i < 0 || objects_[i].from_filled_hole) {
    return Failure("there is no object \"" + object_id + "\" in the scene");
  }
  WorldObject& o = objects_[i];
  if (o.IsStand()) return Failure(object_id + " is a stand, not a part");
  if (o.state == PartState::kHeld) return Failure(object_id + " is held by another arm");
  const Eigen::Vector3d grasp_point =
      o.world_from_object * Eigen::Vector3d(0, 0, o.kind.height - o.kind.grasp_below_top);
  const double miss = (world_from_tcp.translation() - grasp_point).norm();
  const double tolerance = options_.GraspToleranceFor(object_id);
  if (miss > tolerance) {
    return Failure("TCP " + Mm(miss) + " from " + object_id + "'s grasp point (tolerance " +
                       Mm(tolerance) + ")",
                   miss, tolerance);
  }
  const double tilt = AngleFrom(world_from_tcp.linear().col(2), -Eigen::Vector3d::UnitZ());
  if (tilt > options_.grasp_axis_tolerance) {
    return Failure("gripper axis " + Deg(tilt) + " from vertical (tolerance " +
                       Deg(options_.grasp_axis_tolerance) + ")",
                   miss, tolerance);
  }
  if (o.state == PartState::kInHole) {
    const int h = FindHole(o.hole);
    if (h >= 0) holes_[h].part = -1;
    o.hole.clear();
  }
  o.state = PartState::kHeld;
  o.held_by = arm;
  o.tcp_from_object = world_from_tcp.inverse() * o.world_from_object;
  if (options_.centring_fingers) {
    // The grooves push the part's axis onto the gripper's (TCP z, pointing down the part) and
    // turn it parallel to it, as two V-grooves closing along a cylinder do; along the axis and
    // about it nothing moves.
    Eigen::Matrix3d r = o.tcp_from_object.linear();
    const Eigen::Vector3d z = -Eigen::Vector3d::UnitZ();
    Eigen::Vector3d x = r.col(0) - r.col(0).dot(z) * z;
    if (x.norm() < 1e-9) x = Eigen::Vector3d::UnitX();
    x.normalize();
    r.col(0) = x;
    r.col(1) = z.cross(x);
    r.col(2) = z;
    o.tcp_from_object.linear() = r;
    o.tcp_from_object.translation().head<2>().setZero();
    o.world_from_object = world_from_tcp * o.tcp_from_object;
  }
  held_[arm] = i;
  return WorldAction{true, "", miss, tolerance};
}

double World::AxisOffset(const WorldObject& part, const WorldHole& hole) const {
  const Eigen::Vector3d bottom = part.Bottom();
  const Eigen::Vector3d axis = part.world_from_object.linear().col(2);
  Eigen::Vector3d at = bottom;
  // The axis where it crosses the hole's opening (the chamfer's height).
  if (std::abs(axis.z()) > 0.1) at = bottom + axis * ((hole.hole.top.z() - bottom.z()) / axis.z());
  return (at.head<2>() - hole.hole.top.head<2>()).norm();
}

WorldAction World::Release(int arm, const std::string& object_id, const std::string& hole_name,
                           const Eigen::Isometry3d& world_from_tcp) {
  assert(arm >= 0 && arm < static_cast<int>(held_.size()));
  const int i = FindObject(object_id);
  if (held_[arm] < 0) return Failure("the gripper holds nothing (release of " + object_id + ")");
  if (i != held_[arm]) {
    return Failure("the gripper holds " + objects_[held_[arm]].id + ", not " + object_id);
  }
  MoveHeld(arm, world_from_tcp);
  WorldObject& part = objects_[i];
  const double tilt = AngleFrom(part.world_from_object.linear().col(2), Eigen::Vector3d::UnitZ());
  if (tilt > options_.release_axis_tolerance) {
    return Failure(object_id + "'s axis is " + Deg(tilt) + " from vertical (tolerance " +
                   Deg(options_.release_axis_tolerance) + ")");
  }
  const double yaw = YawOf(part.world_from_object);
  if (!hole_name.empty()) {
    const int h = FindHole(hole_name);
    if (h < 0) return Failure("there is no hole \"" + hole_name + "\" in the scene");
    WorldHole& hole = holes_[h];
    const WorldObject& stand = objects_[hole.stand];
    if (stand.kind.accepts != part.kind.name) {
      return Failure(stand.id + " takes " + stand.kind.accepts + ", not " + part.kind.name + " (" +
                     object_id + ")");
    }
    if (hole.part >= 0) {
      return Failure(hole_name + " is already filled" +
                     (objects_[hole.part].from_filled_hole ? std::string(" (by the scene)")
                                                           : " by " + objects_[hole.part].id));
    }
    const double offset = AxisOffset(part, hole);
    const double tolerance = options_.InsertionToleranceFor(hole_name);
    if (offset > tolerance) {
      return Failure(object_id + "'s axis is " + Mm(offset) + " from " + hole_name +
                         "'s axis (tolerance " + Mm(tolerance) + ")",
                     offset, tolerance);
    }
    const double floor_z = hole.hole.top.z() - hole.hole.depth;
    const double height = part.Bottom().z() - floor_z;
    if (std::abs(height) > options_.release_height_tolerance) {
      return Failure(object_id + "'s bottom is " + Mm(std::abs(height)) +
                         (height > 0 ? " above" : " below") + " the floor of " + hole_name +
                         " (tolerance " + Mm(options_.release_height_tolerance) + ")",
                     offset, tolerance);
    }
    part.world_from_object =
        Upright(Eigen::Vector3d(hole.hole.top.x(), hole.hole.top.y(), floor_z), yaw);
    part.state = PartState::kInHole;
    part.hole = hole_name;
    part.held_by = -1;
    hole.part = i;
    held_[arm] = -1;
    return WorldAction{true, "", offset, tolerance};
  }
  // Put down on the tray.
  const double height = part.Bottom().z();
  if (std::abs(height) > options_.release_height_tolerance) {
    return Failure(object_id + "'s bottom is " + Mm(std::abs(height)) +
                       (height > 0 ? " above" : " below") + " the tray surface (tolerance " +
                       Mm(options_.release_height_tolerance) + ")",
                   std::abs(height), options_.release_height_tolerance);
  }
  io::SceneObject placed;
  placed.id = object_id;
  placed.kind = part.kind.name;
  placed.position = Eigen::Vector3d(part.Bottom().x(), part.Bottom().y(), 0.0);
  placed.yaw = yaw;
  const double r = part.kind.FootprintRadius();
  if (placed.position.x() - r < tray_.min_xy.x() || placed.position.x() + r > tray_.max_xy.x() ||
      placed.position.y() - r < tray_.min_xy.y() || placed.position.y() + r > tray_.max_xy.y()) {
    return Failure(object_id + " would stand off the tray at (" + Mm(placed.position.x()) + ", " +
                   Mm(placed.position.y()) + ")");
  }
  for (std::size_t k = 0; k < objects_.size(); ++k) {
    const WorldObject& other = objects_[k];
    if (static_cast<int>(k) == i || other.state != PartState::kOnTray) continue;
    io::SceneObject o;
    o.id = other.id;
    o.kind = other.kind.name;
    o.position = other.Bottom();
    o.yaw = YawOf(other.world_from_object);
    if (io::FootprintsOverlap(placed, part.kind, o, other.kind, options_.put_down_clearance)) {
      return Failure(object_id + " would be put down on " + other.id + " (no free tray area)");
    }
  }
  part.world_from_object = Upright(placed.position, yaw);
  part.state = PartState::kOnTray;
  part.held_by = -1;
  held_[arm] = -1;
  return WorldAction{true, "", std::abs(height), options_.release_height_tolerance};
}

void World::MoveHeld(int arm, const Eigen::Isometry3d& world_from_tcp) {
  const int i = held_[arm];
  if (i >= 0) objects_[i].world_from_object = world_from_tcp * objects_[i].tcp_from_object;
}

Capsule World::PartCapsule(int object) const {
  const WorldObject& o = objects_[object];
  return Capsule{o.Bottom(), o.Top(), 0.5 * o.kind.diameter};
}

Box World::StandBox(const WorldObject& o) const {
  Box b;
  b.min = Eigen::Vector3d(-0.5 * o.kind.length, -0.5 * o.kind.width, 0.0);
  b.max = Eigen::Vector3d(0.5 * o.kind.length, 0.5 * o.kind.width, o.kind.height);
  return b;
}

void World::BoundingSphere(int object, Eigen::Vector3d* centre, double* radius) const {
  const WorldObject& o = objects_[object];
  *centre = o.world_from_object * Eigen::Vector3d(0, 0, 0.5 * o.kind.height);
  if (o.kind.shape == io::ShapeKind::kBox) {
    *radius = 0.5 * Eigen::Vector3d(o.kind.length, o.kind.width, o.kind.height).norm();
  } else {
    *radius = std::hypot(0.5 * o.kind.height, 0.5 * o.kind.diameter);
  }
}

double World::CapsuleToObject(const Capsule& capsule, int object) const {
  const WorldObject& o = objects_[object];
  if (o.kind.shape != io::ShapeKind::kBox) return CapsuleDistance(capsule, PartCapsule(object));
  const Eigen::Isometry3d object_from_world = o.world_from_object.inverse();
  const Capsule local{object_from_world * capsule.a, object_from_world * capsule.b, capsule.radius};
  return CapsuleBoxDistance(local, StandBox(o));
}

double World::PartToObject(int part, int object) const {
  const WorldObject& p = objects_[part];
  const WorldObject& o = objects_[object];
  const double d = CapsuleToObject(PartCapsule(part), object);
  // The capsule reaches the part's radius below its flat base, so a part lowered into a hole
  // comes within its radius of the stand before its base enters: that is no contact either.
  if (!o.IsStand() || d >= 0.5 * p.kind.diameter) return d;
  // Touching a stand: fine if the part is going into one of its free holes.
  for (const WorldHole& h : holes_) {
    if (h.stand != object || h.part >= 0 || o.kind.accepts != p.kind.name) continue;
    if (AxisOffset(p, h) > options_.InsertionToleranceFor(h.hole.name)) continue;
    const double floor_z = h.hole.top.z() - h.hole.depth;
    const double lowest = std::min(p.Bottom().z(), p.Top().z());
    if (lowest < floor_z - options_.contact_tolerance)
      return lowest - floor_z;  // through the floor
    return kInfinity;
  }
  return d;
}

double World::PartAboveTable(int part) const {
  const WorldObject& p = objects_[part];
  const Eigen::Vector3d axis = p.world_from_object.linear().col(2);
  const double r = 0.5 * p.kind.diameter;
  // The lowest point of a cylinder lies on the rim of its lower end disc.
  const double rim = r * std::sqrt(std::max(0.0, 1.0 - axis.z() * axis.z()));
  const double lowest = std::min(p.Bottom().z(), p.Top().z()) - rim;
  const Eigen::Vector2d xy = p.Bottom().head<2>();
  const bool over_table = xy.x() >= tray_.min_xy.x() - r && xy.x() <= tray_.max_xy.x() + r &&
                          xy.y() >= tray_.min_xy.y() - r && xy.y() <= tray_.max_xy.y() + r;
  if (over_table) return lowest;
  return CapsuleBoxDistance(PartCapsule(part), TableBox(tray_));
}

io::Scene World::AsScene() const {
  io::Scene scene;
  for (const WorldObject& o : objects_) {
    if (o.from_filled_hole || o.state != PartState::kOnTray) continue;
    io::SceneObject s;
    s.id = o.id;
    s.kind = o.kind.name;
    s.position = o.Bottom();
    s.yaw = YawOf(o.world_from_object);
    scene.objects.push_back(s);
  }
  for (const WorldHole& h : holes_) {
    if (h.part < 0) continue;
    for (io::SceneObject& s : scene.objects) {
      if (s.id == objects_[h.stand].id) s.filled.push_back(h.hole.name);
    }
  }
  return scene;
}

}  // namespace bodyspace::hw
