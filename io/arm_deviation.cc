#include "io/arm_deviation.h"

#include <cmath>
#include <sstream>

namespace bodyspace::io {
namespace {

using nlohmann::json;

constexpr double kDegree = M_PI / 180.0;

std::string Format(double v) {
  std::ostringstream s;
  s.precision(4);
  s << v;
  return s.str();
}

// A vector of `size` finite numbers, each within +-bound. Angles get the hint that matters most
// in practice: a value in degrees read as radians.
Eigen::VectorXd Bounded(const JsonFields& f, const std::string& key, int size, double bound,
                        bool angle, const std::string& element_prefix) {
  const Eigen::VectorXd v = f.Vector(key, size);
  for (int i = 0; i < size; ++i) {
    if (std::abs(v[i]) <= bound) continue;
    const std::string name = element_prefix.empty() ? "[" + std::to_string(i) + "]"
                                                    : element_prefix + std::to_string(i + 1);
    if (angle) {
      f.Fail(key, name + " = " + Format(v[i]) + " rad (" + Format(v[i] / kDegree) +
                      " deg) exceeds " + Format(bound / kDegree) +
                      " deg; deviations are in radians");
    }
    f.Fail(key, name + " = " + Format(v[i]) + " m exceeds " + Format(bound * 1e3) +
                    " mm; deviations are in metres");
  }
  return v;
}

PoseError PoseFromJson(const JsonFields& f, double max_shift, double max_turn) {
  PoseError p;
  if (f.Has("translation")) p.translation = Bounded(f, "translation", 3, max_shift, false, "");
  if (f.Has("rpy")) p.rpy = Bounded(f, "rpy", 3, max_turn, true, "");
  return p;
}

json Vec(const Eigen::VectorXd& v) {
  json a = json::array();
  for (int i = 0; i < v.size(); ++i) a.push_back(v[i]);
  return a;
}

json PoseToJson(const PoseError& p) {
  return {{"translation", Vec(p.translation)}, {"rpy", Vec(p.rpy)}};
}

}  // namespace

Eigen::Isometry3d PoseError::Transform() const {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = (Eigen::AngleAxisd(rpy.z(), Eigen::Vector3d::UnitZ()) *
                Eigen::AngleAxisd(rpy.y(), Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(rpy.x(), Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  t.translation() = translation;
  return t;
}

bool ArmDeviation::IsExact() const {
  if (!joint_zero_offsets.isZero(0.0) || !base.IsZero() || !tool.IsZero()) return false;
  for (const PoseError& p : joint_origins) {
    if (!p.IsZero()) return false;
  }
  return !(compliance && compliance->Active());
}

ArmDeviation ArmDeviationFromJson(const JsonFields& f) {
  ArmDeviation d;
  if (f.Has("profile")) d.profile = f.String("profile");
  if (d.profile.empty()) f.Fail("profile", "empty");
  if (f.Has("seed")) {
    const double s = f.NumberIn("seed", 0, 4294967295.0);
    if (s != std::floor(s)) f.Fail("seed", "must be a whole number");
    d.seed = static_cast<unsigned>(s);
  }
  if (f.Has("joint_zero_offsets")) {
    d.joint_zero_offsets = Bounded(f, "joint_zero_offsets", 6, kMaxJointZeroOffset, true, "j");
  }
  if (f.Has("joint_origins")) {
    const std::vector<JsonFields> origins = f.Array("joint_origins");
    if (origins.size() != 6) {
      f.Fail("joint_origins",
             "expected 6 entries (one per revolute joint), got " + std::to_string(origins.size()));
    }
    for (int i = 0; i < 6; ++i) {
      d.joint_origins[i] = PoseFromJson(origins[i], kMaxJointOriginShift, kMaxJointOriginTurn);
    }
  }
  if (f.Has("base")) d.base = PoseFromJson(f.Child("base"), kMaxBaseShift, kMaxBaseTurn);
  if (f.Has("tool")) {
    const JsonFields t = f.Child("tool");
    if (t.Has("translation")) {
      d.tool.translation = Bounded(t, "translation", 3, kMaxToolShift, false, "");
    }
    if (t.Has("tilt")) {
      const Eigen::VectorXd tilt = t.Vector("tilt", 2);
      const double magnitude = tilt.norm();
      if (magnitude > kMaxToolTilt) {
        t.Fail("tilt", "|tilt| = " + Format(magnitude) + " rad (" + Format(magnitude / kDegree) +
                           " deg) exceeds 5 deg; a tool mounted that far off is not an error to "
                           "calibrate (deviations are in radians)");
      }
      d.tool.rpy = Eigen::Vector3d(tilt[0], tilt[1], 0.0);
    }
  }
  if (f.Has("compliance")) {
    const JsonFields c = f.Child("compliance");
    JointCompliance compliance;
    compliance.link_mass = c.Vector("link_mass", 6);
    compliance.tool_mass = c.NumberIn("tool_mass", 0.0, 100.0);
    compliance.stiffness = c.Vector("stiffness", 6);
    for (int i = 0; i < 6; ++i) {
      if (compliance.link_mass[i] < 0.0 || compliance.link_mass[i] > 1000.0) {
        c.Fail("link_mass", "link_" + std::to_string(i + 1) + " = " +
                                Format(compliance.link_mass[i]) + " kg outside [0, 1000] kg");
      }
      // Below 1e3 N m/rad a 10 kg link at 0.5 m would sag by 3 degrees: not an industrial joint.
      const double k = compliance.stiffness[i];
      if (k != 0.0 && (k < 1e3 || k > 1e9)) {
        c.Fail("stiffness", "j" + std::to_string(i + 1) + " = " + Format(k) +
                                " N m/rad outside [1e3, 1e9] (0 keeps the joint rigid)");
      }
    }
    d.compliance = compliance;
  }
  return d;
}

json ArmDeviationToJson(const ArmDeviation& d) {
  json j;
  j["profile"] = d.profile;
  if (d.seed) j["seed"] = *d.seed;
  j["joint_zero_offsets"] = Vec(d.joint_zero_offsets);
  j["joint_origins"] = json::array();
  for (const PoseError& p : d.joint_origins) j["joint_origins"].push_back(PoseToJson(p));
  j["base"] = PoseToJson(d.base);
  j["tool"] = {{"translation", Vec(d.tool.translation)},
               {"tilt", {d.tool.rpy.x(), d.tool.rpy.y()}}};
  if (d.compliance) {
    j["compliance"] = {{"link_mass", Vec(d.compliance->link_mass)},
                       {"tool_mass", d.compliance->tool_mass},
                       {"stiffness", Vec(d.compliance->stiffness)}};
  }
  return j;
}

}  // namespace bodyspace::io
