#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "hw/geometry.h"
#include "hw/robot_model.h"
#include "io/cell.h"
#include "io/scene.h"

namespace bodyspace::hw {

// Where the TCP is when the gripper holds an upright part lying on the tray (world, m): on the
// part's axis, grasp_below_top under its top (cell.md). datasets' GraspPoint is the same.
Eigen::Vector3d GraspPointOf(const io::SceneObject& part, const io::ObjectKind& kind);
// Where the TCP is when the part stands in `hole` on the hole's floor, held as it was grasped.
Eigen::Vector3d InsertionPointOf(const io::HoleInWorld& hole, const io::ObjectKind& part_kind);
// The lowest approach point over a grasp or an insertion point (m above it): a gripper comes
// down vertically from there, a grasped fuse is lifted at least that high, and a fuse enters
// a hole from there (its bottom then clears the opening). An object counts as reachable by an
// arm only when the arm reaches both points with a vertical gripper.
inline constexpr double kMinApproachHeight = 0.045;

// Tolerances of the world's rules (cell.md: grasp within 2 mm and 3 deg, release into a hole
// within 1.0 mm thanks to the 1.5 mm chamfer).
// What a tolerance leaves once an independent error bound is taken off it: sqrt(t^2 - m^2),
// 0 when the bound is the whole tolerance or more. The pose bound of a detected object and the
// error of what the planner believes of an arm come off the world's tolerances this way.
double LessInQuadrature(double tolerance, double margin);

struct WorldOptions {
  double grasp_position_tolerance = 0.002;           // m, TCP from the part's grasp point
  double grasp_axis_tolerance = 3.0 * M_PI / 180.0;  // rad, gripper axis from vertical
  // m, the part's axis from the hole's axis at release (and while it enters the hole).
  double insertion_tolerance = 0.001;
  // m, the part's bottom from the hole's floor (a release into a hole) or from the tray surface
  // (a put-down) at release. The part hangs in the fingers only as well as it was grasped, so
  // this is the grasp's own tolerance.
  double release_height_tolerance = 0.002;
  double release_axis_tolerance = 3.0 * M_PI / 180.0;  // rad, the part's axis from vertical
  // m, free space a part put down on the tray keeps from other objects' footprints.
  double put_down_clearance = 0.0;
  // m a held part may press into a surface it is put on (the tray, a hole's floor): the
  // fingers let it slip that much, so touching there is contact, not a collision.
  double contact_tolerance = 0.0005;
  // The cell's custom fingers are V-grooved: closing on a fuse anywhere within the grasp's
  // capture range (grasp_position_tolerance) centres it on the gripper axis, at the height
  // where they closed. Flat fingers (false) keep the part where it was relative to the TCP.
  bool centring_fingers = true;
  // m, a detected part's (by id) and a hole's (by name) own pose bound, so that a grasp or an
  // insertion judged on the detected scene also holds where the object really is. It comes off
  // grasp_position_tolerance or insertion_tolerance in quadrature (the object's error and the
  // TCP's are independent; their plain sum would be a worst case far beyond both 99 % bounds).
  std::map<std::string, double> grasp_margins;
  std::map<std::string, double> insertion_margins;

  bool IsValid(std::string* error) const;
  // The tolerances left for one part or hole once its margin is taken off: sqrt(t^2 - m^2),
  // 0 when the margin is the whole tolerance or more.
  double GraspToleranceFor(const std::string& part) const;
  double InsertionToleranceFor(const std::string& hole) const;
};

enum class PartState {
  kOnTray,  // standing on the tray
  kHeld,    // in an arm's gripper, moving with it
  kInHole,  // standing in a hole of a stand
};

// One object of the world. Parts (fuses) are upright cylinders whose frame has its origin at
// the centre of the base and z along the axis; stands are boxes lying flat (origin at the
// centre of the base, x along their length).
struct WorldObject {
  std::string id;
  io::ObjectKind kind;
  Eigen::Isometry3d world_from_object = Eigen::Isometry3d::Identity();
  PartState state = PartState::kOnTray;                               // stands: always kOnTray
  int held_by = -1;                                                   // arm index while kHeld
  std::string hole;                                                   // kInHole: the hole's name
  Eigen::Isometry3d tcp_from_object = Eigen::Isometry3d::Identity();  // while kHeld
  // A part the scene lists only as a filled hole ("filled": [...]): an obstacle without an id
  // of its own in the scene (its id here is "<hole>:part").
  bool from_filled_hole = false;

  bool IsStand() const { return kind.IsStand(); }
  bool IsStatic() const { return state != PartState::kHeld; }
  // The part's axis from its base to its top (world).
  Eigen::Vector3d Bottom() const { return world_from_object.translation(); }
  Eigen::Vector3d Top() const { return world_from_object * Eigen::Vector3d(0, 0, kind.height); }
};

struct WorldHole {
  io::HoleInWorld hole;  // geometry (world)
  int stand = -1;        // object index of its stand
  int part = -1;         // object index of the part standing in it, -1 when free
};

// Outcome of a grasp or a release: ok, or why not with the numbers that decided it.
struct WorldAction {
  bool ok = false;
  std::string message;  // one line: what failed and by how much
  double error = 0.0;   // m: position error (grasp: TCP to grasp point; release: axis offset)
  double limit = 0.0;   // m: the tolerance `error` was judged against
};

// The tracked world of the simulator: where every object is, what each gripper holds, which
// holes are filled. Built from a scene; the arms act on it through Grasp / Release / MoveHeld
// with their true TCP poses. Geometry queries for collision checking are below.
class World {
 public:
  // Throws Error when the scene names kinds the catalogue lacks.
  World(const io::Scene& scene, const io::Catalogue& catalogue, const io::TrayDescription& tray,
        int num_arms, const WorldOptions& options = {});

  const std::vector<WorldObject>& objects() const { return objects_; }
  const std::vector<WorldHole>& holes() const { return holes_; }
  const io::TrayDescription& tray() const { return tray_; }
  int FindObject(const std::string& id) const;      // -1 if absent
  int FindHole(const std::string& name) const;      // -1 if absent
  int HeldBy(int arm) const { return held_[arm]; }  // object index, -1 when the gripper is empty

  // Arm `arm` closes its gripper on `object_id` with its TCP at `world_from_tcp`. Succeeds when
  // the gripper is empty, the object is a part not held by anyone, the TCP is within
  // grasp_position_tolerance of the part's grasp point and the gripper axis (TCP z) within
  // grasp_axis_tolerance of straight down. The part then keeps its pose relative to the TCP.
  WorldAction Grasp(int arm, const std::string& object_id, const Eigen::Isometry3d& world_from_tcp);
  // Arm `arm` opens its gripper holding `object_id` into `hole` (or onto the tray when empty).
  // A hole must exist, be free, belong to a stand that accepts the part's kind, and the part's
  // axis must be within insertion_tolerance of the hole's with its bottom within
  // release_height_tolerance of the floor; the part then stands on the floor. A put-down needs
  // the part's bottom within release_height_tolerance of the tray surface and its footprint
  // on free tray area. Either way the part's axis must be within release_axis_tolerance of
  // vertical. On failure the part stays in the gripper.
  WorldAction Release(int arm, const std::string& object_id, const std::string& hole,
                      const Eigen::Isometry3d& world_from_tcp);
  // Moves the part `arm` holds (if any) with its gripper.
  void MoveHeld(int arm, const Eigen::Isometry3d& world_from_tcp);

  // Collision geometry. A part is the capsule around its cylinder (axis base to top, its radius):
  // it contains the cylinder, so distances are conservative by at most the radius at the ends.
  Capsule PartCapsule(int object) const;
  // A bounding sphere of an object (for culling): centre and radius.
  void BoundingSphere(int object, Eigen::Vector3d* centre, double* radius) const;
  // Surface distance from a capsule to a static object (negative: overlap).
  double CapsuleToObject(const Capsule& capsule, int object) const;
  // Distance from held part `part` to static object `object`. A part entering a free hole of a
  // stand that accepts it, with its axis within insertion_tolerance of the hole's and its
  // bottom above the floor, does not touch the stand (the chamfer guides it in): then the
  // part is inside the hole, clear of the stand, and the distance is +infinity (unless it is
  // pushed through the floor by more than contact_tolerance).
  double PartToObject(int part, int object) const;
  // Height of a held part's lowest point above the tray surface (negative: in the table).
  double PartAboveTable(int part) const;

  // The world as a scene: stands with their filled holes, parts still standing on the tray;
  // parts in holes appear as the stand's filled holes, held parts are left out.
  io::Scene AsScene() const;

 private:
  // The box of a stand in its own frame (local x along the length).
  Box StandBox(const WorldObject& o) const;
  // Axis offset of a part's axis from a hole's at the height of the hole's opening (m).
  double AxisOffset(const WorldObject& part, const WorldHole& hole) const;

  WorldOptions options_;
  io::TrayDescription tray_;
  std::vector<WorldObject> objects_;
  std::vector<WorldHole> holes_;
  std::vector<int> held_;  // per arm
};

}  // namespace bodyspace::hw
