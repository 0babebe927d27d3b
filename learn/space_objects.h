#pragma once

#include <Eigen/Core>
#include <vector>

#include "io/catalogue.h"
#include "io/scene.h"
#include "learn/space_map.h"

namespace bodyspace::learn {

// An object as the space model sees it: where it stands and how much of the tray it covers.
struct ObjectFootprint {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();  // m, world frame (base centre on the tray)
  double radius = 0.0;  // m, a disc on the tray containing the footprint
};

// The footprints of a scene's objects: centre at the object's centroid (base centre raised by
// half its height, the "3D location of the centroid" the paper's activity uses), radius of the
// disc containing its footprint. Throws Error for a kind not in the catalogue.
std::vector<ObjectFootprint> FootprintsOf(const io::Scene& scene, const io::Catalogue& catalogue);

// Horizontal gap between a point and a footprint's edge (negative inside), m.
double FootprintGap(const ObjectFootprint& object, const Eigen::Vector3d& p);

// The neurons an object occupies: within its footprint plus `margin` (m) on the tray, at any
// height of the map's layer (a part carried there would hit the object or the gripper would).
std::vector<int> OccupiedNeurons(const SpaceMap& map, const std::vector<ObjectFootprint>& objects,
                                 double margin = 0.0);

// The objects' centres as rows, for the activity field.
Points3 ObjectCentres(const std::vector<ObjectFootprint>& objects);

}  // namespace bodyspace::learn
