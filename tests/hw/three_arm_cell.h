#pragma once

// The reference cell with a third arm, for the tests that check nothing assumes two arms: a
// second TX90L beyond the tray's +x edge, turned to face it (j1 = 0 points at the tray).

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "hw/cell.h"
#include "io/atomic_file.h"
#include "io/cell.h"
#include "io/json_fields.h"

namespace bodyspace::testing {

inline nlohmann::json ThreeArmCellJson() {
  nlohmann::json j = io::ReadJsonFile(io::ReferenceCellPath());
  // The file is written elsewhere: its URDF paths must not stay relative to the data folder.
  const std::string data = io::DataDirectory() + "/reference_cell/";
  for (auto& arm : j["arms"]) arm["urdf"] = data + arm["urdf"].get<std::string>();
  nlohmann::json third = j["arms"][1];
  third["name"] = "tx90l_far";
  third["base"] = {{"position", {1.25, 0.10, -0.341}}, {"yaw", M_PI}};
  third["working_range"]["lower"][0] = -0.9;
  third["working_range"]["upper"][0] = 0.9;
  third["home"] = {0.0, 0.3, 1.33, 0.0, 1.49, 0.0};
  j["arms"].push_back(third);
  return j;
}

// Writes the cell file to `path` and loads it.
inline hw::Cell LoadThreeArmCell(const std::filesystem::path& path) {
  io::WriteFileAtomic(path, ThreeArmCellJson().dump(2));
  return hw::Cell::Load(path.string());
}

}  // namespace bodyspace::testing
