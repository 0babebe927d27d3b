#pragma once

#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "hw/robot_model.h"
#include "io/cell.h"

namespace bodyspace::hw {

// An arm of the cell: its description, its true kinematics and where it stands.
struct Arm {
  io::ArmDescription description;
  RobotModel model;
  Eigen::Isometry3d world_from_base = Eigen::Isometry3d::Identity();
  // The cell's tray: the table under it is what the arm's links must stay out of.
  io::TrayDescription tray;

  const std::string& name() const { return description.name; }
  const Joints& work_lower() const { return description.work_lower; }  // rad
  const Joints& work_upper() const { return description.work_upper; }  // rad
  const Joints& home() const { return description.home; }              // rad

  Eigen::Vector3d TcpInWorld(const Joints& q) const;
  Eigen::Vector3d FlangeInWorld(const Joints& q) const;
  // The gripper's approach axis (flange z) in the world; (0,0,-1) when pointing straight down.
  Eigen::Vector3d ToolAxisInWorld(const Joints& q) const;
  // TCP, flange, tool axis and wrist point in the world in one pass (no allocation).
  RobotModel::EndPoints EndPointsInWorld(const Joints& q) const;
  bool WithinWorkingRange(const Joints& q, double tolerance = 1e-9) const;
  std::vector<Capsule> CapsulesInWorld(const Joints& q) const;
};

// The loaded cell: every arm (any number) with its kinematics, the tray, camera and catalogue.
class Cell {
 public:
  // Reads the cell file (io::ReadCellDescription) and every arm's URDF. Throws Error naming
  // the file and the problem. ReferenceCellPath() for the built-in cell.
  static Cell Load(const std::string& cell_path);
  static Cell Load() { return Load(io::ReferenceCellPath()); }
  // Loads each arm's URDF and checks the arm against it: the working range must lie within
  // the URDF limits and the home configuration inside the working range.
  static Cell FromDescription(io::CellDescription description);

  const io::CellDescription& description() const { return description_; }
  const std::vector<Arm>& arms() const { return arms_; }
  const Arm& arm(const std::string& name) const;  // throws Error if unknown
  int ArmIndex(const std::string& name) const;    // -1 if unknown
  const io::TrayDescription& tray() const { return description_.tray; }
  const io::Catalogue& catalogue() const { return description_.catalogue; }

 private:
  io::CellDescription description_;
  std::vector<Arm> arms_;
};

}  // namespace bodyspace::hw
