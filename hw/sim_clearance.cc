// The walk's clearance checks at one grid time: arm against arm, arms and held parts against
// the table and the static objects. Bounding spheres skip the exact distance of pairs that are
// certainly farther than both the margin and the smallest clearance so far.

#include <algorithm>
#include <cmath>
#include <limits>

#include "hw/sim_internal.h"

namespace bodyspace::hw::sim_internal {
namespace {

using io::SimViolation;
using io::ViolationKind;

constexpr double kInfinity = std::numeric_limits<double>::infinity();

}  // namespace

void GridWalk::CheckArmPairs(double t) {
  io::SimClearance& arm_min = report_.min_arm_clearance;
  for (int a = 0; a < num_arms_; ++a) {
    for (int b = a + 1; b < num_arms_; ++b) {
      double worst = kInfinity;
      const PlacedCapsule *wa = nullptr, *wb = nullptr;
      for (const PlacedCapsule& ca : placed_[a]) {
        for (const PlacedCapsule& cb : placed_[b]) {
          const double bound = (ca.centre - cb.centre).norm() - ca.bound - cb.bound;
          if (bound >= options_.arm_arm_margin && bound >= arm_min.distance && bound >= worst) {
            continue;
          }
          ++queries_;
          const double d = CapsuleDistance(ca.capsule, cb.capsule);
          if (d < arm_min.distance) {
            arm_min.measured = true;
            arm_min.distance = d;
            arm_min.time = t;
            arm_min.arms = {ArmName(a), ArmName(b)};
            arm_min.links = {*ca.name, *cb.name};
          }
          if (d < worst) worst = d, wa = &ca, wb = &cb;
        }
      }
      if (wa != nullptr && worst < options_.arm_arm_margin) {
        SimViolation v;
        v.kind = ViolationKind::kArmArm;
        v.arms = {ArmName(a), ArmName(b)};
        v.links = {*wa->name, *wb->name};
        v.step = StepAt(a, t);
        v.limit = options_.arm_arm_margin;
        v.where = 0.5 * (wa->centre + wb->centre);
        v.message = At(t) + ": " + ArmName(a) + " " + *wa->name + " and " + ArmName(b) + " " +
                    *wb->name + " " + Apart(worst) + " (margin " + Mm(options_.arm_arm_margin) +
                    ")";
        episodes_.Offend("arm-arm/" + ArmName(a) + "/" + ArmName(b), t, worst, v);
      }
    }
  }
}

void GridWalk::NoteObjectClearance(double d, int a, const std::string& link,
                                   const std::string& what, double t) {
  io::SimClearance& object_min = report_.min_object_clearance;
  if (d < object_min.distance) {
    object_min.measured = true;
    object_min.distance = d;
    object_min.time = t;
    object_min.arms = {ArmName(a)};
    object_min.links = {link, what};
  }
}

void GridWalk::CheckTableAndObjects(double t) {
  const io::SimClearance& object_min = report_.min_object_clearance;
  const int num_objects = static_cast<int>(world_.objects().size());
  for (int a = 0; a < num_arms_; ++a) {
    const int held = world_.HeldBy(a);
    double table_worst = kInfinity;
    const PlacedCapsule* table_capsule = nullptr;
    for (const PlacedCapsule& c : placed_[a]) {
      if (c.part) continue;
      const double low = std::min(c.capsule.a.z(), c.capsule.b.z()) - c.capsule.radius;
      if (low < std::max(options_.arm_table_margin, object_min.distance)) {
        ++queries_;
        const double d = CapsuleBoxDistance(c.capsule, table_);
        NoteObjectClearance(d, a, *c.name, "table", t);
        if (d < table_worst) table_worst = d, table_capsule = &c;
      }
    }
    if (table_capsule != nullptr && table_worst < options_.arm_table_margin) {
      SimViolation v;
      v.kind = ViolationKind::kArmTable;
      v.arms = {ArmName(a)};
      v.links = {*table_capsule->name, "table"};
      v.step = StepAt(a, t);
      v.limit = options_.arm_table_margin;
      v.where = table_capsule->centre;
      v.message = At(t) + ": " + ArmName(a) + " " + *table_capsule->name + " and the table " +
                  Apart(table_worst) + " (margin " + Mm(options_.arm_table_margin) + ")";
      episodes_.Offend("arm-table/" + ArmName(a), t, table_worst, v);
    }
    for (int o = 0; o < num_objects; ++o) {
      const WorldObject& obj = world_.objects()[o];
      if (!obj.IsStatic()) continue;
      Eigen::Vector3d centre;
      double radius = 0.0;
      world_.BoundingSphere(o, &centre, &radius);
      double worst = kInfinity;
      const PlacedCapsule* worst_capsule = nullptr;
      const auto own = options_.object_margins.find(obj.id);
      const double extra = own != options_.object_margins.end() ? own->second : 0.0;
      for (const PlacedCapsule& c : placed_[a]) {
        const double margin =
            extra + (c.part ? options_.part_object_margin : options_.arm_object_margin);
        const double bound = (c.centre - centre).norm() - c.bound - radius;
        if (bound >= margin && bound >= object_min.distance) continue;
        ++queries_;
        const double d =
            c.part ? world_.PartToObject(held, o) : world_.CapsuleToObject(c.capsule, o);
        if (!std::isfinite(d)) continue;  // a part entering its hole
        NoteObjectClearance(d, a, *c.name, "object:" + obj.id, t);
        if (d < margin && d - margin < worst) {
          worst = d - margin;
          worst_capsule = &c;
        }
      }
      if (worst_capsule != nullptr) {
        const bool part = worst_capsule->part;
        const double margin =
            extra + (part ? options_.part_object_margin : options_.arm_object_margin);
        const double d = worst + margin;
        SimViolation v;
        v.kind = part ? ViolationKind::kPartObject : ViolationKind::kArmObject;
        v.arms = {ArmName(a)};
        v.links = {*worst_capsule->name, "object:" + obj.id};
        v.step = StepAt(a, t);
        v.limit = margin;
        v.where = worst_capsule->centre;
        v.message = At(t) + ": " + ArmName(a) + " " + *worst_capsule->name + " and " + obj.id +
                    " " + Apart(d) + " (margin " + Mm(margin) + ")";
        episodes_.Offend(
            std::string(part ? "part-object/" : "arm-object/") + ArmName(a) + "/" + obj.id, t, d,
            v);
      }
    }
    if (held >= 0) {
      const double above = world_.PartAboveTable(held);
      NoteObjectClearance(above, a, part_names_[a], "table", t);
      if (above < -options_.world.contact_tolerance) {
        SimViolation v;
        v.kind = ViolationKind::kPartTable;
        v.arms = {ArmName(a)};
        v.links = {part_names_[a], "table"};
        v.step = StepAt(a, t);
        v.limit = options_.world.contact_tolerance;
        v.where = world_.objects()[held].Bottom();
        v.message = At(t) + ": " + ArmName(a) + " pushes " + world_.objects()[held].id + " " +
                    Mm(-above) + " into the table (tolerance " +
                    Mm(options_.world.contact_tolerance) + ")";
        episodes_.Offend("part-table/" + ArmName(a), t, above, v);
      }
    }
  }
}

}  // namespace bodyspace::hw::sim_internal
