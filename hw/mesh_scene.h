#pragma once

#include <string>
#include <vector>

#include "hw/cell.h"
#include "hw/mesh.h"
#include "io/cell.h"
#include "io/scene.h"

namespace bodyspace::hw {

// What a part of the rendered scene is, for its colour and for per-kind statistics.
enum class SurfaceKind { kFloor, kTray, kObject, kInsertedPart, kArm };
const char* ToString(SurfaceKind kind);

// One mesh of the scene in the world frame.
struct ScenePart {
  TriangleMesh mesh;
  SurfaceKind surface = SurfaceKind::kObject;
  std::string name;  // object id, hole name ("stand1/h2") for a part in a hole, arm name, "tray"
  std::string kind;  // catalogue kind of an object or an inserted part; empty otherwise
};

// The collision capsules of an arm placed in the world.
struct ArmCapsules {
  std::string name;
  std::vector<Capsule> capsules;
};
// Every arm of the cell at its home configuration.
std::vector<ArmCapsules> ArmCapsulesAtHome(const Cell& cell);

struct SceneMeshOptions {
  int segments = 64;             // sides of cylinders and wells (64: 8 um chord error at r = 7 mm)
  int capsule_segments = 24;     // around each arm capsule
  bool floor = true;             // a floor under the tray, so pixels beside the tray see something
  double floor_z = -0.80;        // m, world height of the floor
  double floor_half_size = 3.0;  // m, half the floor's side, centred under the tray

  bool IsValid(std::string* error) const;
};

// Meshes of the floor, the tray slab (its top at z = 0), every object of the scene at its pose,
// a part of the stand's accepted kind standing on the floor of every filled hole, and the given
// arm capsules. Throws Error for kinds the catalogue lacks.
std::vector<ScenePart> BuildSceneParts(const io::CellDescription& cell, const io::Scene& scene,
                                       const std::vector<ArmCapsules>& arms,
                                       const SceneMeshOptions& options = {});

}  // namespace bodyspace::hw
