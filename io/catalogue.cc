#include "io/catalogue.h"

#include <cmath>

#include "io/error.h"

namespace bodyspace::io {

double ObjectKind::FootprintRadius() const {
  if (shape == ShapeKind::kCylinder) return 0.5 * diameter;
  return 0.5 * std::hypot(length, width);
}

const ObjectKind* Catalogue::Find(const std::string& name) const {
  for (const auto& k : kinds) {
    if (k.name == name) return &k;
  }
  return nullptr;
}

const ObjectKind& Catalogue::Get(const std::string& name) const {
  const ObjectKind* k = Find(name);
  if (k == nullptr) {
    std::string known;
    for (const auto& kind : kinds) known += (known.empty() ? "" : ", ") + kind.name;
    throw Error("unknown object kind \"" + name + "\" (catalogue has: " + known + ")");
  }
  return *k;
}

Catalogue DefaultCatalogue() {
  Catalogue c;
  ObjectKind fuse14;
  fuse14.name = "fuse-14x51";
  fuse14.shape = ShapeKind::kCylinder;
  fuse14.diameter = 0.014;
  fuse14.height = 0.051;
  fuse14.grasp_below_top = 0.010;
  c.kinds.push_back(fuse14);

  ObjectKind fuse10;
  fuse10.name = "fuse-10x38";
  fuse10.shape = ShapeKind::kCylinder;
  fuse10.diameter = 0.010;
  fuse10.height = 0.038;
  fuse10.grasp_below_top = 0.008;
  c.kinds.push_back(fuse10);

  ObjectKind stand3;
  stand3.name = "stand-3x14";
  stand3.shape = ShapeKind::kBox;
  stand3.length = 0.150;
  stand3.width = 0.050;
  stand3.height = 0.040;
  stand3.accepts = "fuse-14x51";
  for (double x : {-0.045, 0.0, 0.045}) stand3.holes.push_back({x, 0.015, 0.025});
  c.kinds.push_back(stand3);

  ObjectKind stand4;
  stand4.name = "stand-4x10";
  stand4.shape = ShapeKind::kBox;
  stand4.length = 0.160;
  stand4.width = 0.040;
  stand4.height = 0.035;
  stand4.accepts = "fuse-10x38";
  for (double x : {-0.054, -0.018, 0.018, 0.054}) stand4.holes.push_back({x, 0.011, 0.020});
  c.kinds.push_back(stand4);
  return c;
}

}  // namespace bodyspace::io
