#include "hw/mesh_scene.h"

#include "io/error.h"

namespace bodyspace::hw {

const char* ToString(SurfaceKind kind) {
  switch (kind) {
    case SurfaceKind::kFloor:
      return "floor";
    case SurfaceKind::kTray:
      return "tray";
    case SurfaceKind::kObject:
      return "object";
    case SurfaceKind::kInsertedPart:
      return "inserted-part";
    case SurfaceKind::kArm:
      return "arm";
  }
  return "unknown";
}

std::vector<ArmCapsules> ArmCapsulesAtHome(const Cell& cell) {
  std::vector<ArmCapsules> arms;
  for (const Arm& arm : cell.true_arms())
    arms.push_back({arm.name(), arm.CapsulesInWorld(arm.home())});
  return arms;
}

bool SceneMeshOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& m) {
    if (error != nullptr) *error = m;
    return false;
  };
  if (segments < 8 || segments > 4096) {
    return fail("segments = " + std::to_string(segments) + ": must be in 8..4096");
  }
  if (capsule_segments < 4 || capsule_segments > 1024) {
    return fail("capsule_segments = " + std::to_string(capsule_segments) + ": must be in 4..1024");
  }
  if (floor && !(floor_z < 0.0)) {
    return fail("floor_z = " + std::to_string(floor_z) + ": the floor must lie below the tray");
  }
  if (floor && !(floor_half_size > 0.0)) {
    return fail("floor_half_size = " + std::to_string(floor_half_size) + ": must be positive");
  }
  return true;
}

namespace {

Eigen::Isometry3d WorldFromObject(const io::SceneObject& o) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = Eigen::AngleAxisd(o.yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  t.translation() = o.position;
  return t;
}

}  // namespace

std::vector<ScenePart> BuildSceneParts(const io::CellDescription& cell, const io::Scene& scene,
                                       const std::vector<ArmCapsules>& arms,
                                       const SceneMeshOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw Error("scene meshes: " + error);
  std::vector<ScenePart> parts;
  const io::TrayDescription& tray = cell.tray;
  if (options.floor) {
    const Eigen::Vector2d c = 0.5 * (tray.min_xy + tray.max_xy);
    const double s = options.floor_half_size, z = options.floor_z;
    ScenePart floor{TriangleMesh{}, SurfaceKind::kFloor, "floor", ""};
    const int a = floor.mesh.AddVertex({c.x() - s, c.y() - s, z});
    const int b = floor.mesh.AddVertex({c.x() + s, c.y() - s, z});
    const int d = floor.mesh.AddVertex({c.x() + s, c.y() + s, z});
    const int e = floor.mesh.AddVertex({c.x() - s, c.y() + s, z});
    floor.mesh.AddQuad(a, b, d, e);
    parts.push_back(std::move(floor));
  }
  parts.push_back({MakeBoxMesh(Eigen::Vector3d(tray.min_xy.x(), tray.min_xy.y(), -tray.thickness),
                               Eigen::Vector3d(tray.max_xy.x(), tray.max_xy.y(), 0.0)),
                   SurfaceKind::kTray, "tray", ""});
  for (const io::SceneObject& o : scene.objects) {
    const io::ObjectKind& kind = cell.catalogue.Get(o.kind);
    ScenePart part{MakeObjectMesh(kind, options.segments), SurfaceKind::kObject, o.id, o.kind};
    part.mesh.Transform(WorldFromObject(o));
    parts.push_back(std::move(part));
    if (!kind.IsStand()) continue;
    const io::ObjectKind& accepted = cell.catalogue.Get(kind.accepts);
    for (const io::HoleInWorld& hole : io::HolesOf(o, kind)) {
      if (!hole.filled) continue;
      // The part stands with its bottom on the hole's floor (cell.md, "Objects").
      io::SceneObject inserted;
      inserted.position = hole.top - Eigen::Vector3d(0, 0, hole.depth);
      inserted.yaw = o.yaw;
      ScenePart p{MakeObjectMesh(accepted, options.segments), SurfaceKind::kInsertedPart, hole.name,
                  accepted.name};
      p.mesh.Transform(WorldFromObject(inserted));
      parts.push_back(std::move(p));
    }
  }
  for (const ArmCapsules& arm : arms) {
    ScenePart part{TriangleMesh{}, SurfaceKind::kArm, arm.name, ""};
    for (const Capsule& c : arm.capsules) {
      if (c.radius > 0.0) part.mesh.Append(MakeCapsuleMesh(c, options.capsule_segments));
    }
    if (!part.mesh.triangles.empty()) parts.push_back(std::move(part));
  }
  return parts;
}

}  // namespace bodyspace::hw
