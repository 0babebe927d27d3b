#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "io/arm_deviation.h"
#include "io/catalogue.h"
#include "io/controller_io.h"
#include "io/tool.h"

namespace bodyspace::io {

inline constexpr const char* kCellFormat = "bodyspace.cell/1";

// One arm of the cell as the cell file describes it. Angles in rad, lengths in m.
struct ArmDescription {
  std::string name;  // "tx90l"
  std::string urdf;  // absolute path (resolved relative to the cell file)
  // The tool on the flange when the description ends there (every maker's does); absent: the
  // URDF itself carries the tool and ends in a link called `tcp` (the reference arms).
  std::optional<ToolDescription> tool;
  GripperDescription gripper;  // the jaws (default: the reference cell's PG70)
  Eigen::Vector3d base_position = Eigen::Vector3d::Zero();  // world_from_base translation
  double base_yaw = 0.0;                                    // world_from_base rotation about z
  Eigen::Matrix<double, 6, 1> home = Eigen::Matrix<double, 6, 1>::Zero();
  // The working joint ranges of the arm's one posture; babbling, the learnt models and
  // reachability all live inside them.
  Eigen::Matrix<double, 6, 1> work_lower = Eigen::Matrix<double, 6, 1>::Zero();
  Eigen::Matrix<double, 6, 1> work_upper = Eigen::Matrix<double, 6, 1>::Zero();
  // How the arm as built differs from the URDF and the base above; absent: the arm is its
  // description. Only the simulated cell's judges (simulator, babbling, rendering) read it.
  std::optional<ArmDeviation> deviation;
  // How its controller is wired (io/controller_io.h); absent: DefaultControllerIo.
  std::optional<ControllerIo> controller_io;
  // What runs the arm: "staubli_cs8" (the plan writes it a VAL3 application, `bodyspace deploy`
  // sends it) or "ros" (the plan's ROS trajectories drive it; no program of its own).
  std::string controller = "staubli_cs8";
  bool HasVal3Controller() const { return controller == "staubli_cs8"; }

  Eigen::Isometry3d WorldFromBase() const;
};

// The tray: its top surface is world z = 0; the reachable volume extends up to `max_height`.
struct TrayDescription {
  Eigen::Vector2d min_xy = Eigen::Vector2d(-0.20, -0.30);
  Eigen::Vector2d max_xy = Eigen::Vector2d(0.50, 0.50);
  double max_height = 0.35;
  double thickness = 0.05;  // for rendering and collision: the tray slab below z = 0
};

// A pinhole RGB-D camera. camera frame: x right, y down, z forward (OpenCV convention).
struct CameraDescription {
  int width = 640;
  int height = 480;
  double fx = 525.0, fy = 525.0, cx = 319.5, cy = 239.5;
  Eigen::Isometry3d world_from_camera = Eigen::Isometry3d::Identity();
};

// A region no arm may enter (fixtures, a wall, the operator's side), axis-aligned in the world
// frame, m. Checked by the real-arm babbling before a goal is sent; optional in the cell file.
struct KeepOutBox {
  std::string name;
  Eigen::Vector3d min = Eigen::Vector3d::Zero();
  Eigen::Vector3d max = Eigen::Vector3d::Zero();
};

struct CellDescription {
  std::string name;
  std::string source;  // the cell file's path
  std::vector<ArmDescription> arms;
  // ROS package name -> its directory (absolute), for the descriptions' package:// meshes;
  // packages not listed here are looked up on ROS_PACKAGE_PATH.
  std::map<std::string, std::string> packages;
  TrayDescription tray;
  CameraDescription camera;
  Catalogue catalogue;
  std::vector<KeepOutBox> keep_out;

  const ArmDescription& Arm(const std::string& name) const;  // throws Error if unknown
  std::vector<std::string> ArmNames() const;
};

// Reads and validates a cell file (format tag, arms non-empty with unique names, URDF files
// exist, ranges ordered and home inside them, finite numbers, camera intrinsics positive,
// catalogue entries consistent). Errors name the file and the field.
CellDescription ReadCellDescription(const std::string& path);
CellDescription CellDescriptionFromJson(const nlohmann::json& j, const std::string& source);
nlohmann::json CellDescriptionToJson(const CellDescription& cell);

// The built-in reference cell file: $BODYSPACE_DATA_DIR/reference_cell/cell.json, or the
// source tree's hw/data when the variable is not set.
std::string ReferenceCellPath();
std::string DataDirectory();

}  // namespace bodyspace::io
