#include "plan/uncertainty_screen.h"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <sstream>

namespace bodyspace::plan {

namespace {

std::string Mm(double m) {
  std::ostringstream s;
  s.precision(m < 0.00995 ? 2 : 3);
  s << 1e3 * m;
  return s.str();
}

// A free hole's bound: its stand's position bound and the yaw bound at the hole's offset from
// the stand's centre.
double HoleBound(const io::SceneObject& stand, const io::HoleInWorld& hole, double* offset) {
  *offset = std::hypot(hole.top.x() - stand.position.x(), hole.top.y() - stand.position.y());
  return stand.uncertainty->BoundAt(*offset);
}

}  // namespace

void UncertaintyScreen::ApplyTo(AssemblyProblem* problem) const {
  for (const UnplacedPart& p : refused_parts) problem->refused_parts.insert(p.part);
  for (const UnplacedPart& h : refused_holes) problem->refused_holes.insert(h.part);
}

UncertaintyScreen ScreenUncertainty(const io::Catalogue& catalogue, const io::Scene& scene,
                                    const hw::WorldOptions& world) {
  UncertaintyScreen out;
  for (const io::SceneObject& o : scene.objects) {
    if (!o.uncertainty) continue;
    const io::ObjectKind& kind = catalogue.Get(o.kind);
    const io::PoseUncertainty& u = *o.uncertainty;
    if (!kind.IsStand()) {
      // The fingers centre a part they close on within the capture range: a part off by more
      // is missed or knocked over.
      if (hw::LessInQuadrature(world.grasp_position_tolerance, u.bound_xy) < kMinReachBudget) {
        out.refused_parts.push_back(
            {o.id, "pose uncertain: " + Mm(u.bound_xy) + " mm at 99 %, capture range " +
                       Mm(world.grasp_position_tolerance) + " mm; look again"});
      }
      continue;
    }
    for (const io::HoleInWorld& hole : io::HolesOf(o, kind)) {
      if (hole.filled) continue;
      double offset = 0.0;
      const double bound = HoleBound(o, hole, &offset);
      if (hw::LessInQuadrature(world.insertion_tolerance, bound) >= kMinReachBudget) continue;
      std::ostringstream why;
      why.precision(2);
      why << "pose uncertain: " << Mm(bound) << " mm at 99 % (" << o.id << " " << Mm(u.bound_xy)
          << " mm, yaw " << std::fixed << u.bound_yaw * 180.0 / M_PI << " deg at "
          << std::setprecision(0) << 1e3 * offset << " mm), insertion play "
          << Mm(world.insertion_tolerance) << " mm";
      if (bound <= world.insertion_tolerance) {
        why << " leaves the arm under " << Mm(kMinReachBudget) << " mm";
      }
      why << "; look again";
      out.refused_holes.push_back({hole.name, why.str()});
    }
  }
  return out;
}

void SetDetectionMargins(const io::Catalogue& catalogue, const io::Scene& scene, double fallback,
                         hw::SimOptions* sim) {
  bool detected = false;
  for (const io::SceneObject& o : scene.objects) detected = detected || o.confidence.has_value();
  if (!detected) return;
  for (const io::SceneObject& o : scene.objects) {
    double margin = fallback;
    if (o.uncertainty) {
      const io::ObjectKind& kind = catalogue.Get(o.kind);
      // A box's farthest point from its centre is a corner of its footprint.
      const double reach = kind.IsStand() || kind.shape == io::ShapeKind::kBox
                               ? std::hypot(0.5 * kind.length, 0.5 * kind.width)
                               : 0.0;
      margin = o.uncertainty->BoundAt(reach);
    }
    double& m = sim->object_margins[o.id];
    m = std::max(m, margin);
    if (!o.uncertainty) continue;
    const io::ObjectKind& kind = catalogue.Get(o.kind);
    if (!kind.IsStand()) {
      double& g = sim->world.grasp_margins[o.id];
      g = std::max(g, o.uncertainty->bound_xy);
      continue;
    }
    for (const io::HoleInWorld& h : io::HolesOf(o, kind)) {
      double offset = 0.0;
      double& i = sim->world.insertion_margins[h.name];
      i = std::max(i, HoleBound(o, h, &offset));
    }
  }
}

void SetTolerances(const io::Catalogue& catalogue, const io::Scene& scene,
                   const hw::WorldOptions& world, AssemblyProblem* problem) {
  for (const io::SceneObject& o : scene.objects) {
    const io::ObjectKind& kind = catalogue.Get(o.kind);
    if (!kind.IsStand()) {
      problem->grasp_tolerances[o.id] = world.GraspToleranceFor(o.id);
      continue;
    }
    for (const io::HoleInWorld& h : io::HolesOf(o, kind))
      problem->insertion_tolerances[h.name] = world.InsertionToleranceFor(h.name);
  }
}

}  // namespace bodyspace::plan
