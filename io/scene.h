#pragma once

#include <Eigen/Core>
#include <istream>
#include <nlohmann/json.hpp>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "io/catalogue.h"

namespace bodyspace::io {

inline constexpr const char* kSceneFormat = "bodyspace.scene/1";

// An object on the tray. `position` is the centre of its base in the world frame (m); yaw is
// about world z (rad).
struct SceneObject {
  std::string id;
  std::string kind;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  double yaw = 0.0;
  std::vector<std::string> filled;   // stands: holes already holding a fuse ("stand1/h2")
  std::optional<double> confidence;  // detected scenes only, in [0, 1]
};

struct Scene {
  std::string frame = "world";
  std::vector<SceneObject> objects;

  const SceneObject* Find(const std::string& id) const;
};

// A hole of a stand in the world frame. Holes are named "<stand id>/h<k>", k = 1.. counted from
// the stand's local -x.
struct HoleInWorld {
  std::string name;
  std::string stand_id;
  int index = 0;                                // 1-based
  Eigen::Vector3d top = Eigen::Vector3d::Zero();  // centre of the hole's opening, m
  double depth = 0.0;
  double diameter = 0.0;
  bool filled = false;
};
std::vector<HoleInWorld> HolesOf(const SceneObject& stand, const ObjectKind& kind);
std::string HoleName(const std::string& stand_id, int index);

// Footprints (2-D, on the tray) of two objects overlap, with an extra clearance in metres.
bool FootprintsOverlap(const SceneObject& a, const ObjectKind& ka, const SceneObject& b,
                       const ObjectKind& kb, double clearance = 0.0);

// Validated JSON conversion. `source` names the file in errors. Checks the format tag, frame,
// ids (unique, non-empty), kinds (in the catalogue), finite numbers, hole names, confidences,
// and that no two objects overlap.
Scene SceneFromJson(const nlohmann::json& j, const Catalogue& catalogue, const std::string& source);
nlohmann::json SceneToJson(const Scene& scene);

Scene ReadScene(const std::string& path, const Catalogue& catalogue);
Scene ReadScene(std::istream& in, const Catalogue& catalogue, const std::string& source);
void WriteScene(const std::string& path, const Scene& scene);  // atomic
void WriteScene(std::ostream& out, const Scene& scene);

}  // namespace bodyspace::io
