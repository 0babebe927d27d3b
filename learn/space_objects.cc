#include "learn/space_objects.h"

namespace bodyspace::learn {

std::vector<ObjectFootprint> FootprintsOf(const io::Scene& scene, const io::Catalogue& catalogue) {
  std::vector<ObjectFootprint> footprints;
  footprints.reserve(scene.objects.size());
  for (const io::SceneObject& o : scene.objects) {
    const io::ObjectKind& kind = catalogue.Get(o.kind);
    footprints.push_back(
        {o.position + Eigen::Vector3d(0.0, 0.0, 0.5 * kind.height), kind.FootprintRadius()});
  }
  return footprints;
}

double FootprintGap(const ObjectFootprint& object, const Eigen::Vector3d& p) {
  return (p.head<2>() - object.centre.head<2>()).norm() - object.radius;
}

std::vector<int> OccupiedNeurons(const SpaceMap& map, const std::vector<ObjectFootprint>& objects,
                                 double margin) {
  std::vector<int> occupied;
  for (int i = 0; i < map.num_neurons(); ++i) {
    const Eigen::Vector3d s = map.weight(i);
    for (const ObjectFootprint& o : objects) {
      if (FootprintGap(o, s) <= margin) {
        occupied.push_back(i);
        break;
      }
    }
  }
  return occupied;
}

Points3 ObjectCentres(const std::vector<ObjectFootprint>& objects) {
  Points3 centres(static_cast<Eigen::Index>(objects.size()), 3);
  for (size_t k = 0; k < objects.size(); ++k) {
    centres.row(static_cast<Eigen::Index>(k)) = objects[k].centre.transpose();
  }
  return centres;
}

}  // namespace bodyspace::learn
