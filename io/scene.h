#pragma once

#include <Eigen/Core>
#include <cmath>
#include <istream>
#include <nlohmann/json.hpp>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "io/catalogue.h"

namespace bodyspace::io {

inline constexpr const char* kSceneFormat = "bodyspace.scene/1";

// How well perception knows an object's pose (detected scenes only, optional). The covariance is
// of the base centre's (x, y) in the world frame; the bounds are calibrated so that the true
// pose lies within them for 99 % of objects (over rendered scenes, notebooks_docs/perception.md):
// the true (x, y) within bound_xy of `position`, the true yaw within bound_yaw of `yaw` (boxes).
struct PoseUncertainty {
  Eigen::Matrix2d covariance_xy = Eigen::Matrix2d::Zero();  // m^2, symmetric positive definite
  double yaw_variance = 0.0;                                // rad^2; 0 for cylinders
  double bound_xy = 0.0;                                    // m, a radius in the tray plane
  double bound_yaw = 0.0;                                   // rad; 0 for cylinders
  // The bound (m) on a point `offset` metres from the object's centre (a hole of a stand, a
  // corner of its footprint): the centre's bound and what the yaw bound turns the point by, in
  // quadrature (taken as independent; their plain sum would state up to 1.4 times the bound).
  // Calibrated like the others (perception.md: holes).
  double BoundAt(double offset) const { return std::hypot(bound_xy, offset * bound_yaw); }
};

// An object on the tray. `position` is the centre of its base in the world frame (m); yaw is
// about world z (rad).
struct SceneObject {
  std::string id;
  std::string kind;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  double yaw = 0.0;
  std::vector<std::string> filled;             // stands: holes already holding a fuse ("stand1/h2")
  std::optional<double> confidence;            // detected scenes only, in [0, 1]
  std::optional<PoseUncertainty> uncertainty;  // detected scenes only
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
  int index = 0;                                  // 1-based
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
// uncertainties (finite, non-negative bounds, a symmetric positive definite covariance; the
// field is optional, files without it load as before), and that no two objects overlap.
Scene SceneFromJson(const nlohmann::json& j, const Catalogue& catalogue, const std::string& source);
nlohmann::json SceneToJson(const Scene& scene);

Scene ReadScene(const std::string& path, const Catalogue& catalogue);
Scene ReadScene(std::istream& in, const Catalogue& catalogue, const std::string& source);
void WriteScene(const std::string& path, const Scene& scene);  // atomic
void WriteScene(std::ostream& out, const Scene& scene);

}  // namespace bodyspace::io
