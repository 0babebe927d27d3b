#include "io/scene.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

#include "io/atomic_file.h"
#include "io/error.h"
#include "io/json_fields.h"

namespace bodyspace::io {
using nlohmann::json;

const SceneObject* Scene::Find(const std::string& id) const {
  for (const auto& o : objects) {
    if (o.id == id) return &o;
  }
  return nullptr;
}

std::string HoleName(const std::string& stand_id, int index) {
  return stand_id + "/h" + std::to_string(index);
}

std::vector<HoleInWorld> HolesOf(const SceneObject& stand, const ObjectKind& kind) {
  std::vector<HoleInWorld> holes;
  // Holes are numbered from the stand's local -x, whatever order the catalogue lists them in.
  std::vector<HoleSpec> sorted = kind.holes;
  std::sort(sorted.begin(), sorted.end(),
            [](const HoleSpec& a, const HoleSpec& b) { return a.local_x < b.local_x; });
  const double c = std::cos(stand.yaw), s = std::sin(stand.yaw);
  for (std::size_t i = 0; i < sorted.size(); ++i) {
    HoleInWorld h;
    h.index = static_cast<int>(i) + 1;
    h.stand_id = stand.id;
    h.name = HoleName(stand.id, h.index);
    h.top = stand.position + Eigen::Vector3d(c * sorted[i].local_x, s * sorted[i].local_x,
                                             kind.height);
    h.depth = sorted[i].depth;
    h.diameter = sorted[i].diameter;
    h.filled = std::find(stand.filled.begin(), stand.filled.end(), h.name) != stand.filled.end();
    holes.push_back(h);
  }
  return holes;
}

namespace {

// Separating-axis test of two footprints, each a disc or an oriented rectangle.
struct Footprint {
  bool disc = true;
  Eigen::Vector2d centre;
  double radius = 0.0;                   // disc
  Eigen::Vector2d half = Eigen::Vector2d::Zero();  // rectangle half sizes
  Eigen::Matrix2d axes = Eigen::Matrix2d::Identity();  // columns: local x, y
};

Footprint MakeFootprint(const SceneObject& o, const ObjectKind& k, double grow) {
  Footprint f;
  f.centre = o.position.head<2>();
  if (k.shape == ShapeKind::kCylinder) {
    f.disc = true;
    f.radius = 0.5 * k.diameter + grow;
  } else {
    f.disc = false;
    f.half = Eigen::Vector2d(0.5 * k.length + grow, 0.5 * k.width + grow);
    f.axes = Eigen::Rotation2Dd(o.yaw).toRotationMatrix();
  }
  return f;
}

double RectPointDistance(const Footprint& r, const Eigen::Vector2d& p) {
  const Eigen::Vector2d local = r.axes.transpose() * (p - r.centre);
  const Eigen::Vector2d d = (local.cwiseAbs() - r.half).cwiseMax(0.0);
  return d.norm();
}

bool Overlap(const Footprint& a, const Footprint& b) {
  if (a.disc && b.disc) return (a.centre - b.centre).norm() < a.radius + b.radius;
  if (a.disc != b.disc) {
    const Footprint& d = a.disc ? a : b;
    const Footprint& r = a.disc ? b : a;
    return RectPointDistance(r, d.centre) < d.radius;
  }
  // Two rectangles: separating axis theorem over the four edge normals.
  for (const Footprint* f : {&a, &b}) {
    for (int k = 0; k < 2; ++k) {
      const Eigen::Vector2d axis = f->axes.col(k);
      auto extent = [&](const Footprint& r) {
        return r.half.x() * std::abs(axis.dot(r.axes.col(0))) +
               r.half.y() * std::abs(axis.dot(r.axes.col(1)));
      };
      const double dist = std::abs(axis.dot(a.centre - b.centre));
      if (dist >= extent(a) + extent(b)) return false;
    }
  }
  return true;
}

// Covariances in m^2 of objects on a tray: anything beyond (1 m)^2 is a unit error.
PoseUncertainty UncertaintyFromJson(const JsonFields& u) {
  PoseUncertainty p;
  const Eigen::VectorXd c = u.Vector("covariance_xy_m2", 3);  // xx, xy, yy
  p.covariance_xy << c[0], c[1], c[1], c[2];
  if (!(c[0] > 0.0 && c[2] > 0.0 && c[0] * c[2] - c[1] * c[1] > 0.0)) {
    u.Fail("covariance_xy_m2", "must be symmetric positive definite ([xx, xy, yy])");
  }
  if (c.cwiseAbs().maxCoeff() > 1.0) u.Fail("covariance_xy_m2", "beyond 1 m^2 (units must be m^2)");
  p.yaw_variance = u.NumberIn("yaw_variance_rad2", 0.0, 10.0);
  p.bound_xy = u.NumberIn("bound_xy_m", 0.0, 1.0);
  p.bound_yaw = u.NumberIn("bound_yaw_rad", 0.0, M_PI);
  return p;
}

}  // namespace

bool FootprintsOverlap(const SceneObject& a, const ObjectKind& ka, const SceneObject& b,
                       const ObjectKind& kb, double clearance) {
  return Overlap(MakeFootprint(a, ka, 0.5 * clearance), MakeFootprint(b, kb, 0.5 * clearance));
}

Scene SceneFromJson(const json& j, const Catalogue& catalogue, const std::string& source) {
  JsonFields f(j, source);
  f.RequireFormat(kSceneFormat);
  Scene scene;
  scene.frame = f.String("frame");
  if (scene.frame != "world") f.Fail("frame", "must be \"world\", got \"" + scene.frame + "\"");
  std::set<std::string> ids;
  for (const auto& o : f.Array("objects")) {
    SceneObject obj;
    obj.id = o.String("id");
    if (obj.id.empty() || obj.id.find('/') != std::string::npos) {
      o.Fail("id", "must be non-empty and contain no '/'");
    }
    if (!ids.insert(obj.id).second) o.Fail("id", "duplicate id \"" + obj.id + "\"");
    obj.kind = o.String("kind");
    const ObjectKind* kind = catalogue.Find(obj.kind);
    if (kind == nullptr) {
      try {
        catalogue.Get(obj.kind);
      } catch (const Error& e) {
        o.Fail("kind", e.what());
      }
    }
    obj.position = o.Vector("position", 3);
    if (obj.position.cwiseAbs().maxCoeff() > 10.0) {
      o.Fail("position", "more than 10 m from the origin (units must be metres)");
    }
    obj.yaw = o.Number("yaw");
    if (std::abs(obj.yaw) > 4 * M_PI) o.Fail("yaw", "beyond +-4 pi (units must be radians)");
    if (o.Has("filled")) {
      obj.filled = o.Strings("filled");
      if (!kind->IsStand() && !obj.filled.empty()) o.Fail("filled", "only stands have holes");
      std::set<std::string> seen;
      for (const auto& h : obj.filled) {
        bool valid = false;
        for (int k = 1; k <= static_cast<int>(kind->holes.size()); ++k) {
          valid = valid || h == HoleName(obj.id, k);
        }
        if (!valid) o.Fail("filled", "\"" + h + "\" is not a hole of " + obj.id);
        if (!seen.insert(h).second) o.Fail("filled", "\"" + h + "\" listed twice");
      }
    }
    if (o.Has("confidence")) obj.confidence = o.NumberIn("confidence", 0.0, 1.0);
    if (o.Has("uncertainty")) obj.uncertainty = UncertaintyFromJson(o.Child("uncertainty"));
    scene.objects.push_back(obj);
  }
  for (std::size_t a = 0; a < scene.objects.size(); ++a) {
    for (std::size_t b = a + 1; b < scene.objects.size(); ++b) {
      const auto& oa = scene.objects[a];
      const auto& ob = scene.objects[b];
      if (FootprintsOverlap(oa, catalogue.Get(oa.kind), ob, catalogue.Get(ob.kind))) {
        throw Error(source + ": objects \"" + oa.id + "\" and \"" + ob.id + "\" overlap");
      }
    }
  }
  return scene;
}

json SceneToJson(const Scene& scene) {
  json j;
  j["format"] = kSceneFormat;
  j["frame"] = scene.frame;
  j["objects"] = json::array();
  for (const auto& o : scene.objects) {
    json jo = {{"id", o.id},
               {"kind", o.kind},
               {"position", {o.position.x(), o.position.y(), o.position.z()}},
               {"yaw", o.yaw}};
    if (!o.filled.empty()) jo["filled"] = o.filled;
    if (o.confidence) jo["confidence"] = *o.confidence;
    if (o.uncertainty) {
      const PoseUncertainty& u = *o.uncertainty;
      jo["uncertainty"] = {
          {"covariance_xy_m2",
           {u.covariance_xy(0, 0), 0.5 * (u.covariance_xy(0, 1) + u.covariance_xy(1, 0)),
            u.covariance_xy(1, 1)}},
          {"yaw_variance_rad2", u.yaw_variance},
          {"bound_xy_m", u.bound_xy},
          {"bound_yaw_rad", u.bound_yaw}};
    }
    j["objects"].push_back(jo);
  }
  return j;
}

Scene ReadScene(std::istream& in, const Catalogue& catalogue, const std::string& source) {
  std::ostringstream s;
  s << in.rdbuf();
  return SceneFromJson(ParseJson(s.str(), source), catalogue, source);
}

Scene ReadScene(const std::string& path, const Catalogue& catalogue) {
  return SceneFromJson(ReadJsonFile(path), catalogue, path);
}

void WriteScene(std::ostream& out, const Scene& scene) { out << SceneToJson(scene).dump(2) << "\n"; }

void WriteScene(const std::string& path, const Scene& scene) {
  WriteFileAtomic(path, SceneToJson(scene).dump(2) + "\n");
}

}  // namespace bodyspace::io
