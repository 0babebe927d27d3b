#pragma once

#include <string>

#include "hw/robot_model.h"

namespace bodyspace::hw {

// How each collision mesh of `model` became its capsule, one panel per mesh: the mesh's
// vertices projected on two planes through the capsule's axis (side and end-on views) with the
// capsule's outline over them, titled with the mesh's name and the capsule's radius, length
// and volume over the mesh's.
// Written atomically as PNG; nothing is written for a model without meshes (returns false).
bool DrawMeshCapsuleFits(const RobotModel& model, const std::string& png_path);

}  // namespace bodyspace::hw
