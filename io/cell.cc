#include "io/cell.h"

#include <cstdlib>
#include <filesystem>
#include <set>

#include "io/error.h"
#include "io/json_fields.h"
#include "io/path_check.h"

#ifndef BODYSPACE_DEFAULT_DATA_DIR
#define BODYSPACE_DEFAULT_DATA_DIR ""
#endif

namespace bodyspace::io {
namespace fs = std::filesystem;
using nlohmann::json;

Eigen::Isometry3d ArmDescription::WorldFromBase() const {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = Eigen::AngleAxisd(base_yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  t.translation() = base_position;
  return t;
}

const ArmDescription& CellDescription::Arm(const std::string& arm_name) const {
  for (const auto& a : arms) {
    if (a.name == arm_name) return a;
  }
  std::string known;
  for (const auto& a : arms) known += (known.empty() ? "" : ", ") + a.name;
  throw Error(source + ": no arm named \"" + arm_name + "\" (the cell has: " + known + ")");
}

std::vector<std::string> CellDescription::ArmNames() const {
  std::vector<std::string> names;
  for (const auto& a : arms) names.push_back(a.name);
  return names;
}

namespace {

ObjectKind KindFromJson(const JsonFields& k) {
  ObjectKind kind;
  kind.name = k.String("name");
  const std::string shape = k.String("shape");
  if (shape == "cylinder") {
    kind.shape = ShapeKind::kCylinder;
    kind.diameter = k.NumberIn("diameter", 1e-3, 1.0);
    kind.height = k.NumberIn("height", 1e-3, 1.0);
    kind.grasp_below_top = k.NumberIn("grasp_below_top", 0.0, kind.height);
  } else if (shape == "box") {
    kind.shape = ShapeKind::kBox;
    kind.length = k.NumberIn("length", 1e-3, 2.0);
    kind.width = k.NumberIn("width", 1e-3, 2.0);
    kind.height = k.NumberIn("height", 1e-3, 1.0);
    if (k.Has("holes")) {
      for (const auto& h : k.Array("holes")) {
        HoleSpec spec;
        spec.local_x = h.NumberIn("x", -0.5 * kind.length, 0.5 * kind.length);
        spec.diameter = h.NumberIn("diameter", 1e-3, kind.width);
        spec.depth = h.NumberIn("depth", 1e-3, kind.height);
        kind.holes.push_back(spec);
      }
      kind.accepts = k.String("accepts");
    }
  } else {
    k.Fail("shape", "must be \"cylinder\" or \"box\", got \"" + shape + "\"");
  }
  return kind;
}

json KindToJson(const ObjectKind& k) {
  json j = {{"name", k.name}, {"height", k.height}};
  if (k.shape == ShapeKind::kCylinder) {
    j["shape"] = "cylinder";
    j["diameter"] = k.diameter;
    j["grasp_below_top"] = k.grasp_below_top;
  } else {
    j["shape"] = "box";
    j["length"] = k.length;
    j["width"] = k.width;
    if (!k.holes.empty()) {
      j["holes"] = json::array();
      for (const auto& h : k.holes) {
        j["holes"].push_back({{"x", h.local_x}, {"diameter", h.diameter}, {"depth", h.depth}});
      }
      j["accepts"] = k.accepts;
    }
  }
  return j;
}

template <int N>
json VecToJson(const Eigen::Matrix<double, N, 1>& v) {
  json a = json::array();
  for (int i = 0; i < v.size(); ++i) a.push_back(v[i]);
  return a;
}

}  // namespace

CellDescription CellDescriptionFromJson(const json& j, const std::string& source) {
  JsonFields f(j, source);
  f.RequireFormat(kCellFormat);
  CellDescription cell;
  cell.source = source;
  cell.name = f.String("name");
  const fs::path base_dir = fs::absolute(fs::path(source)).parent_path();

  if (f.Has("packages")) {
    const json& packages = f.raw().at("packages");
    if (!packages.is_object()) f.Fail("packages", "expected an object: package name -> directory");
    for (const auto& [package, dir] : packages.items()) {
      if (!dir.is_string() || dir.get<std::string>().empty()) {
        f.Fail("packages", package + ": expected a directory name");
      }
      fs::path path = dir.get<std::string>();
      if (path.is_relative()) path = base_dir / path;
      if (const std::string problem = PathProblem(path, PathKind::kDirectory); !problem.empty()) {
        f.Fail("packages", package + ": directory " + path.string() + " " + problem);
      }
      cell.packages[package] = CanonicalOrSelf(path).string();
    }
  }

  const auto arms = f.Array("arms");
  if (arms.empty()) f.Fail("arms", "a cell needs at least one arm");
  std::set<std::string> names;
  for (const auto& a : arms) {
    ArmDescription arm;
    arm.name = a.String("name");
    if (arm.name.empty()) a.Fail("name", "empty");
    if (!names.insert(arm.name).second) a.Fail("name", "duplicate arm \"" + arm.name + "\"");
    fs::path urdf = a.String("urdf");
    if (urdf.is_relative()) urdf = base_dir / urdf;
    if (const std::string problem = PathProblem(urdf, PathKind::kFile); !problem.empty()) {
      a.Fail("urdf", "file " + urdf.string() + " " + problem);
    }
    arm.urdf = CanonicalOrSelf(urdf).string();
    const JsonFields base = a.Child("base");
    arm.base_position = base.Vector("position", 3);
    arm.base_yaw = base.NumberIn("yaw", -2 * M_PI, 2 * M_PI);
    arm.home = a.Vector("home", 6);
    const JsonFields range = a.Child("working_range");
    arm.work_lower = range.Vector("lower", 6);
    arm.work_upper = range.Vector("upper", 6);
    for (int i = 0; i < 6; ++i) {
      const std::string joint = "j" + std::to_string(i + 1);
      if (arm.work_lower[i] >= arm.work_upper[i]) {
        range.Fail("lower", joint + ": lower bound not below upper bound");
      }
      if (std::abs(arm.work_lower[i]) > 2 * M_PI || std::abs(arm.work_upper[i]) > 2 * M_PI) {
        range.Fail("lower", joint + ": beyond +-2 pi (units must be radians)");
      }
      if (arm.home[i] < arm.work_lower[i] || arm.home[i] > arm.work_upper[i]) {
        a.Fail("home",
               joint + " = " + std::to_string(arm.home[i]) + " rad lies outside the working range");
      }
    }
    if (a.Has("controller")) {
      arm.controller = a.String("controller");
      if (arm.controller != "staubli_cs8" && arm.controller != "ros") {
        a.Fail("controller", "must be \"staubli_cs8\" or \"ros\", got \"" + arm.controller + "\"");
      }
    }
    if (a.Has("tool")) arm.tool = ToolDescriptionFromJson(a.Child("tool"));
    if (a.Has("gripper")) arm.gripper = GripperDescriptionFromJson(a.Child("gripper"));
    if (a.Has("deviations")) arm.deviation = ArmDeviationFromJson(a.Child("deviations"));
    cell.arms.push_back(arm);
  }
  // The wiring names the other arms, so it is read once every arm is known.
  for (std::size_t i = 0; i < arms.size(); ++i) {
    if (!arms[i].Has("controller_io")) continue;
    ArmDescription& arm = cell.arms[i];
    const std::string where = arms[i].path() + ".controller_io";
    arm.controller_io =
        ControllerIoFromJson(arms[i].raw().at("controller_io"),
                             DefaultControllerIo(cell.ArmNames(), arm.name), source, where);
    std::string error;
    if (!CheckControllerIo(*arm.controller_io, cell.ArmNames(), arm.name, 16, &error)) {
      throw Error(source + ": " + where + ": " + error);
    }
  }

  if (f.Has("tray")) {
    const JsonFields t = f.Child("tray");
    cell.tray.min_xy = t.Vector("min_xy", 2);
    cell.tray.max_xy = t.Vector("max_xy", 2);
    cell.tray.max_height = t.NumberIn("max_height", 0.01, 5.0);
    if (t.Has("thickness")) cell.tray.thickness = t.NumberIn("thickness", 0.001, 1.0);
    if ((cell.tray.max_xy - cell.tray.min_xy).minCoeff() <= 0.0) {
      t.Fail("max_xy", "must exceed min_xy in x and y");
    }
  }

  if (f.Has("keep_out")) {
    for (const auto& k : f.Array("keep_out")) {
      KeepOutBox box;
      box.name = k.String("name");
      box.min = k.Vector("min", 3);
      box.max = k.Vector("max", 3);
      if ((box.max - box.min).minCoeff() <= 0.0) k.Fail("max", "must exceed min on every axis");
      cell.keep_out.push_back(box);
    }
  }

  if (f.Has("camera")) {
    const JsonFields c = f.Child("camera");
    cell.camera.width = c.Int("width");
    cell.camera.height = c.Int("height");
    if (cell.camera.width <= 0 || cell.camera.height <= 0) c.Fail("width", "must be positive");
    cell.camera.fx = c.NumberIn("fx", 1.0, 1e5);
    cell.camera.fy = c.NumberIn("fy", 1.0, 1e5);
    cell.camera.cx = c.NumberIn("cx", 0.0, cell.camera.width);
    cell.camera.cy = c.NumberIn("cy", 0.0, cell.camera.height);
    cell.camera.world_from_camera.translation() = c.Vector("position", 3);
    const json& rot = c.raw().contains("rotation") ? c.raw().at("rotation") : json();
    if (!rot.is_array() || rot.size() != 3) c.Fail("rotation", "expected 3 rows of 3 numbers");
    Eigen::Matrix3d r;
    for (int i = 0; i < 3; ++i) {
      if (!rot[i].is_array() || rot[i].size() != 3)
        c.Fail("rotation", "expected 3 rows of 3 numbers");
      for (int k = 0; k < 3; ++k) {
        if (!rot[i][k].is_number()) c.Fail("rotation", "non-numeric entry");
        r(i, k) = rot[i][k].get<double>();
      }
    }
    if ((r.transpose() * r - Eigen::Matrix3d::Identity()).norm() > 1e-6 || r.determinant() < 0) {
      c.Fail("rotation", "not a rotation matrix (orthonormal, determinant +1)");
    }
    cell.camera.world_from_camera.linear() = r;
  }

  if (f.Has("catalogue")) {
    std::set<std::string> kinds;
    for (const auto& k : f.Array("catalogue")) {
      ObjectKind kind = KindFromJson(k);
      if (!kinds.insert(kind.name).second) k.Fail("name", "duplicate kind \"" + kind.name + "\"");
      cell.catalogue.kinds.push_back(kind);
    }
    for (const auto& k : cell.catalogue.kinds) {
      if (k.IsStand()) {
        const ObjectKind* part = cell.catalogue.Find(k.accepts);
        if (part == nullptr) {
          throw Error(source + ": catalogue: stand \"" + k.name + "\" accepts unknown kind \"" +
                      k.accepts + "\"");
        }
        for (const auto& h : k.holes) {
          if (part->diameter >= h.diameter) {
            throw Error(source + ": catalogue: \"" + k.accepts +
                        "\" is too wide for the holes of \"" + k.name + "\"");
          }
        }
      }
    }
  } else {
    cell.catalogue = DefaultCatalogue();
  }
  return cell;
}

json CellDescriptionToJson(const CellDescription& cell) {
  json j;
  j["format"] = kCellFormat;
  j["name"] = cell.name;
  j["arms"] = json::array();
  for (const auto& a : cell.arms) {
    json arm = {{"name", a.name},
                {"urdf", a.urdf},
                {"base", {{"position", VecToJson<3>(a.base_position)}, {"yaw", a.base_yaw}}},
                {"home", VecToJson<6>(a.home)},
                {"working_range",
                 {{"lower", VecToJson<6>(a.work_lower)}, {"upper", VecToJson<6>(a.work_upper)}}}};
    arm["controller"] = a.controller;
    if (a.tool) arm["tool"] = ToolDescriptionToJson(*a.tool);
    arm["gripper"] = GripperDescriptionToJson(a.gripper);
    if (a.deviation) arm["deviations"] = ArmDeviationToJson(*a.deviation);
    if (a.controller_io) arm["controller_io"] = ControllerIoToJson(*a.controller_io);
    j["arms"].push_back(arm);
  }
  if (!cell.packages.empty()) j["packages"] = cell.packages;
  j["tray"] = {{"min_xy", {cell.tray.min_xy.x(), cell.tray.min_xy.y()}},
               {"max_xy", {cell.tray.max_xy.x(), cell.tray.max_xy.y()}},
               {"max_height", cell.tray.max_height},
               {"thickness", cell.tray.thickness}};
  const auto& c = cell.camera;
  json rot = json::array();
  for (int i = 0; i < 3; ++i) {
    rot.push_back({c.world_from_camera.linear()(i, 0), c.world_from_camera.linear()(i, 1),
                   c.world_from_camera.linear()(i, 2)});
  }
  j["camera"] = {{"width", c.width},
                 {"height", c.height},
                 {"fx", c.fx},
                 {"fy", c.fy},
                 {"cx", c.cx},
                 {"cy", c.cy},
                 {"position", VecToJson<3>(Eigen::Vector3d(c.world_from_camera.translation()))},
                 {"rotation", rot}};
  // Written only when present, so cells without keep-out boxes serialise as before.
  for (const auto& k : cell.keep_out) {
    j["keep_out"].push_back(
        {{"name", k.name}, {"min", VecToJson<3>(k.min)}, {"max", VecToJson<3>(k.max)}});
  }
  j["catalogue"] = json::array();
  for (const auto& k : cell.catalogue.kinds) j["catalogue"].push_back(KindToJson(k));
  return j;
}

CellDescription ReadCellDescription(const std::string& path) {
  return CellDescriptionFromJson(ReadJsonFile(path), path);
}

std::string DataDirectory() {
  if (const char* env = std::getenv("BODYSPACE_DATA_DIR"); env != nullptr && *env != '\0') {
    return env;
  }
  return BODYSPACE_DEFAULT_DATA_DIR;
}

std::string ReferenceCellPath() {
  return (fs::path(DataDirectory()) / "reference_cell" / "cell.json").string();
}

}  // namespace bodyspace::io
