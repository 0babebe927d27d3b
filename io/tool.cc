#include "io/tool.h"

#include <cmath>
#include <set>
#include <sstream>

#include "io/arm_deviation.h"
#include "io/error.h"

namespace bodyspace::io {
using nlohmann::json;

namespace {

// The URDF convention (fixed axes x, y, z), which PoseError already composes.
Eigen::Isometry3d FromXyzRpy(const Eigen::Vector3d& xyz, const Eigen::Vector3d& rpy) {
  return PoseError{xyz, rpy}.Transform();
}

json Vec3(const Eigen::Vector3d& v) { return json::array({v.x(), v.y(), v.z()}); }

// A tool larger than this is a unit error (mm for m), not a gripper.
constexpr double kMaxToolReach = 2.0;  // m

}  // namespace

Eigen::Isometry3d ToolShape::Origin() const { return FromXyzRpy(xyz, rpy); }

Eigen::Isometry3d ToolDescription::MountFromTcp() const { return FromXyzRpy(tcp_xyz, tcp_rpy); }

bool GripperDescription::IsValid(std::string* error) const {
  std::ostringstream s;
  const auto in = [&](double v, double lo, double hi, const char* name, const char* unit) {
    if (std::isfinite(v) && v >= lo && v <= hi) return true;
    s << name << " = " << v << ": must lie in [" << lo << ", " << hi << "] " << unit;
    return false;
  };
  const bool ok = in(finger_radius, 1e-4, 0.1, "finger_radius", "m") &&
                  in(finger_offset, 0.0, 0.2, "finger_offset", "m") &&
                  in(opening, 1e-3, 0.5, "opening", "m") &&
                  in(palm_half_width, 0.0, 0.5, "palm_half_width", "m") &&
                  in(capture_range, 0.0, 0.05, "capture_range", "m") &&
                  in(close_time, 0.0, 10.0, "close_time", "s");
  if (!ok && error != nullptr) *error = s.str();
  return ok;
}

ToolDescription ToolDescriptionFromJson(const JsonFields& f) {
  ToolDescription tool;
  if (f.Has("mount")) tool.mount = f.String("mount");
  if (tool.mount.empty()) f.Fail("mount", "empty link name");
  const JsonFields tcp = f.Child("tcp");
  tool.tcp_xyz = tcp.Vector("xyz", 3);
  if (tcp.Has("rpy")) tool.tcp_rpy = tcp.Vector("rpy", 3);
  if (tool.tcp_xyz.norm() > kMaxToolReach) {
    tcp.Fail("xyz", "more than 2 m from the mount (units must be metres)");
  }
  if (tool.tcp_rpy.cwiseAbs().maxCoeff() > 2 * M_PI) {
    tcp.Fail("rpy", "beyond +-2 pi (units must be radians)");
  }
  // PMP reaching aims the flange straight above the TCP target, so the TCP must lie on its own
  // approach axis through the flange point.
  const Eigen::Isometry3d t = tool.MountFromTcp();
  const Eigen::Vector3d axis = t.linear().col(2);
  const Eigen::Vector3d off_axis = tool.tcp_xyz - tool.tcp_xyz.dot(axis) * axis;
  if (off_axis.norm() > 1e-6) {
    std::ostringstream s;
    s << "the TCP lies " << off_axis.norm() * 1e3
      << " mm off its approach axis (its z) through the mount's origin; a TCP must lie on it";
    tcp.Fail("xyz", s.str());
  }
  if (tool.tcp_xyz.dot(axis) < 0.0) tcp.Fail("xyz", "the TCP lies behind the mount (its z < 0)");
  std::set<std::string> names;
  if (f.Has("collision")) {
    for (const JsonFields& c : f.Array("collision")) {
      ToolShape shape;
      shape.name = c.String("name");
      if (shape.name.empty() || !names.insert(shape.name).second) {
        c.Fail("name", "empty or duplicate shape name \"" + shape.name + "\"");
      }
      const int kinds = int(c.Has("box")) + int(c.Has("cylinder")) + int(c.Has("sphere"));
      if (kinds != 1) c.Fail("box", "give exactly one of \"box\", \"cylinder\" or \"sphere\"");
      if (c.Has("box")) {
        shape.kind = ToolShape::Kind::kBox;
        shape.size = c.Vector("box", 3);
        if (shape.size.minCoeff() <= 0 || shape.size.maxCoeff() > kMaxToolReach) {
          c.Fail("box", "sides must lie in (0, 2] m");
        }
      } else if (c.Has("cylinder")) {
        shape.kind = ToolShape::Kind::kCylinder;
        const JsonFields cyl = c.Child("cylinder");
        shape.radius = cyl.NumberIn("radius", 1e-4, 1.0);
        shape.length = cyl.NumberIn("length", 0.0, kMaxToolReach);
      } else {
        shape.kind = ToolShape::Kind::kSphere;
        shape.radius = c.NumberIn("sphere", 1e-4, 1.0);
      }
      if (c.Has("xyz")) shape.xyz = c.Vector("xyz", 3);
      if (c.Has("rpy")) shape.rpy = c.Vector("rpy", 3);
      if (shape.xyz.norm() > kMaxToolReach) c.Fail("xyz", "more than 2 m from the mount");
      tool.collision.push_back(shape);
    }
  }
  return tool;
}

json ToolDescriptionToJson(const ToolDescription& tool) {
  json j = {{"mount", tool.mount},
            {"tcp", {{"xyz", Vec3(tool.tcp_xyz)}, {"rpy", Vec3(tool.tcp_rpy)}}}};
  json shapes = json::array();
  for (const ToolShape& s : tool.collision) {
    json c = {{"name", s.name}, {"xyz", Vec3(s.xyz)}, {"rpy", Vec3(s.rpy)}};
    switch (s.kind) {
      case ToolShape::Kind::kBox:
        c["box"] = Vec3(s.size);
        break;
      case ToolShape::Kind::kCylinder:
        c["cylinder"] = {{"radius", s.radius}, {"length", s.length}};
        break;
      case ToolShape::Kind::kSphere:
        c["sphere"] = s.radius;
        break;
    }
    shapes.push_back(c);
  }
  j["collision"] = shapes;
  return j;
}

GripperDescription GripperDescriptionFromJson(const JsonFields& f) {
  GripperDescription g;
  if (f.Has("name")) g.name = f.String("name");
  if (f.Has("finger_radius")) g.finger_radius = f.Number("finger_radius");
  if (f.Has("finger_offset")) g.finger_offset = f.Number("finger_offset");
  if (f.Has("opening")) g.opening = f.Number("opening");
  if (f.Has("palm_half_width")) g.palm_half_width = f.Number("palm_half_width");
  if (f.Has("capture_range")) g.capture_range = f.Number("capture_range");
  if (f.Has("centring")) g.centring = f.Bool("centring");
  if (f.Has("close_time")) g.close_time = f.Number("close_time");
  std::string error;
  if (!g.IsValid(&error)) {
    const std::string key = error.substr(0, error.find(' '));
    f.Fail(key, error);
  }
  if (2.0 * (g.finger_offset - g.finger_radius) > g.opening + 1e-12) {
    f.Fail("finger_offset", "the fingers' inner faces stand wider apart than the opening");
  }
  return g;
}

json GripperDescriptionToJson(const GripperDescription& g) {
  return {{"name", g.name},
          {"finger_radius", g.finger_radius},
          {"finger_offset", g.finger_offset},
          {"opening", g.opening},
          {"palm_half_width", g.palm_half_width},
          {"capture_range", g.capture_range},
          {"centring", g.centring},
          {"close_time", g.close_time}};
}

}  // namespace bodyspace::io
