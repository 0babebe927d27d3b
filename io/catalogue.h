#pragma once

#include <optional>
#include <string>
#include <vector>

namespace bodyspace::io {

enum class ShapeKind { kCylinder, kBox };

// A hole in the top face of a stand, in the stand's local frame (x along its length).
struct HoleSpec {
  double local_x = 0.0;   // m, counted from the stand's centre
  double diameter = 0.0;  // m
  double depth = 0.0;     // m, from the top face to the hole's floor
};

// One kind of object on the tray. Sizes in metres. Cylinders stand upright; boxes lie flat
// with their length along local x.
struct ObjectKind {
  std::string name;  // "fuse-14x51"
  ShapeKind shape = ShapeKind::kCylinder;
  double diameter = 0.0;  // cylinders
  double length = 0.0;    // boxes: along local x
  double width = 0.0;     // boxes: along local y
  double height = 0.0;
  double grasp_below_top = 0.0;  // m; cylinders: where the gripper closes
  std::vector<HoleSpec> holes;   // stands only
  std::string accepts;           // stands: the part kind that fits their holes

  bool IsStand() const { return !holes.empty(); }
  // Radius of a disc that contains the footprint.
  double FootprintRadius() const;
};

// The kinds known to a cell. Readers of scenes validate kinds against it.
struct Catalogue {
  std::vector<ObjectKind> kinds;
  const ObjectKind* Find(const std::string& name) const;
  const ObjectKind& Get(const std::string& name) const;  // throws Error if unknown
};

// The default catalogue of ../shared/reference/cell.md (fuses 14x51, 10x38 and their stands).
Catalogue DefaultCatalogue();

}  // namespace bodyspace::io
