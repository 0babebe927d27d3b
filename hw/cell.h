#pragma once

#include <Eigen/Geometry>
#include <map>
#include <string>
#include <vector>

#include "hw/robot_model.h"
#include "io/cell.h"

namespace bodyspace::hw {

// An arm of the cell with one set of kinematics placed in the world: either the arm as the cell
// describes it (its URDF at the described base: what a planner, the controller and an
// integrator know without measuring) or the arm as built (the description with the cell
// file's deviations: what the simulator judges with). Cell hands out both.
struct Arm {
  io::ArmDescription description;
  RobotModel model;
  Eigen::Isometry3d world_from_base = Eigen::Isometry3d::Identity();
  bool as_built = false;  // true for Cell::true_arms()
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
//
// arms() are the arms as described; true_arms() the arms as built, which differ when the cell
// file gives an arm deviations (io::ArmDeviation) and equal arms() otherwise. A real cell has no
// true_arms(): only the simulator, simulated babbling and rendering, the simulated driver and
// benchmarks (the judges) may read them; everything that plans uses arms() and what it learnt.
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
  // Throw Error while a TruthGuard of this cell is alive: planning code runs under one, so a
  // planner that reads what a real cell cannot know fails loudly.
  const std::vector<Arm>& true_arms() const;
  const Arm& true_arm(const std::string& name) const;  // throws Error if unknown
  // True when some arm as built differs from its description.
  bool HasDeviations() const;

  // This cell's description with each arm's deviations replaced by `believed` (arm name ->
  // deviations; arms not named are believed to be their descriptions): a cell whose arms as
  // built are what a planner believes them to be, for verification before a program is
  // emitted. Compliance is dropped: a geometric belief.
  Cell Believed(const std::map<std::string, io::ArmDeviation>& believed) const;

  // While alive, true_arms() of `cell` throws. Not thread-safe with respect to other guards of
  // the same cell; guards nest.
  class TruthGuard {
   public:
    explicit TruthGuard(const Cell& cell, std::string who);
    ~TruthGuard();
    TruthGuard(const TruthGuard&) = delete;
    TruthGuard& operator=(const TruthGuard&) = delete;

   private:
    const Cell& cell_;
    std::string previous_;
  };
  int ArmIndex(const std::string& name) const;  // -1 if unknown
  const io::TrayDescription& tray() const { return description_.tray; }
  const io::Catalogue& catalogue() const { return description_.catalogue; }

 private:
  io::CellDescription description_;
  std::vector<Arm> arms_;
  std::vector<Arm> true_arms_;
  mutable int truth_forbidden_ = 0;
  mutable std::string truth_forbidden_by_;
};

}  // namespace bodyspace::hw
