#pragma once

#include <map>
#include <string>
#include <vector>

#include "hw/cell.h"
#include "hw/reachability.h"
#include "io/scene.h"

namespace bodyspace::datasets {

// The layouts of the paper's Fig. 1 and beyond. Reachability is judged with the true
// kinematics (a top-down grasp within an arm's working ranges, hw::SolveTopDownIk).
enum class LayoutKind {
  kStructured,   // Fig. 1b: per arm one stand and three fuses that only it reaches
  kScattered,    // Fig. 1c / 6: two stands, six fuses at random
  kRedundant,    // Fig. 1d: three stands, six fuses (more holes than fuses)
  kCooperation,  // Fig. 1e / 7: every fuse reachable only by one arm, the stand only by another
  kTwoTypes,     // Fig. 8: both fuse kinds with a stand of each kind
  kRandom,       // counts and kinds from the options
};
const char* ToString(LayoutKind kind);
// Throws Error on an unknown name, listing the known ones.
LayoutKind LayoutKindFromString(const std::string& name);
std::vector<LayoutKind> AllLayoutKinds();

struct SceneOptions {
  LayoutKind kind = LayoutKind::kScattered;
  unsigned seed = 1;
  // kRandom: how many objects of each catalogue kind.
  std::map<std::string, int> counts;
  // kRandom: require every object to be reachable by some arm (stands: every hole by one arm).
  bool require_reachable = true;
  // kCooperation: the arm that reaches the fuses and the one that reaches the stand; empty:
  // the arm with the largest base y and the one with the smallest.
  std::string fuse_arm;
  std::string stand_arm;
  double min_gap = 0.03;      // m between object footprints (room for the gripper's fingers)
  double edge_margin = 0.02;  // m between footprints and the tray's edge
  int max_attempts = 20000;   // placement draws before the layout is declared impossible
  hw::TopDownIkOptions ik;    // reachability test

  bool IsValid(std::string* error) const;
};

// Which arms reach an object: a fuse at its grasp point, a stand at every hole's insertion
// point (the TCP when a fuse stands in the hole), each with a vertical gripper and also
// hw::kMinApproachHeight above it (a fuse must be lifted out, and enter a hole from above its
// opening). A stand is reached by an arm only when all its holes are; `partly` lists arms that
// reach some but not all.
struct ObjectReach {
  std::vector<std::string> arms;
  std::vector<std::string> partly;
};
ObjectReach ReachOf(const hw::Cell& cell, const io::SceneObject& object,
                    const hw::TopDownIkOptions& ik = {});
// Grasp point of a part lying on the tray (the TCP), and the TCP when the part sits in a hole.
Eigen::Vector3d GraspPoint(const io::SceneObject& part, const io::ObjectKind& kind);
Eigen::Vector3d InsertionPoint(const io::HoleInWorld& hole, const io::ObjectKind& part_kind);

struct SceneSummary {
  bool success = false;
  std::string message;
  int objects = 0;
  int attempts = 0;
  double wall_time = 0.0;
  std::string BriefReport() const;
};

// Generates a layout of `options.kind` on the cell's tray. On failure the summary says why and
// `scene` is left empty.
SceneSummary GenerateScene(const hw::Cell& cell, const SceneOptions& options, io::Scene* scene);

}  // namespace bodyspace::datasets
