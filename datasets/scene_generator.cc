#include "datasets/scene_generator.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <random>
#include <sstream>

#include "hw/world.h"
#include "io/error.h"

namespace bodyspace::datasets {

const char* ToString(LayoutKind kind) {
  switch (kind) {
    case LayoutKind::kStructured:
      return "structured";
    case LayoutKind::kScattered:
      return "scattered";
    case LayoutKind::kRedundant:
      return "redundant";
    case LayoutKind::kCooperation:
      return "cooperation";
    case LayoutKind::kTwoTypes:
      return "two-types";
    case LayoutKind::kRandom:
      return "random";
  }
  return "unknown";
}

std::vector<LayoutKind> AllLayoutKinds() {
  return {LayoutKind::kStructured,  LayoutKind::kScattered, LayoutKind::kRedundant,
          LayoutKind::kCooperation, LayoutKind::kTwoTypes,  LayoutKind::kRandom};
}

LayoutKind LayoutKindFromString(const std::string& name) {
  std::string known;
  for (LayoutKind k : AllLayoutKinds()) {
    if (name == ToString(k)) return k;
    known += (known.empty() ? "" : ", ") + std::string(ToString(k));
  }
  throw Error("unknown layout kind \"" + name + "\" (known: " + known + ")");
}

bool SceneOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& what) {
    if (error != nullptr) *error = what;
    return false;
  };
  if (kind == LayoutKind::kRandom) {
    int total = 0;
    for (const auto& [name, n] : counts) {
      if (n < 0) return fail("counts: " + name + " = " + std::to_string(n) + " is negative");
      total += n;
    }
    if (total == 0) return fail("counts: a random layout needs at least one object");
  } else if (!counts.empty()) {
    return fail("counts: only the random layout takes counts");
  }
  if (!(min_gap >= 0.0 && min_gap < 0.5)) return fail("min_gap: must be in [0, 0.5) m");
  if (!(edge_margin >= 0.0 && edge_margin < 0.2)) return fail("edge_margin: must be in [0, 0.2) m");
  if (max_attempts < 1) return fail("max_attempts: must be >= 1");
  return ik.IsValid(error);
}

std::string SceneSummary::BriefReport() const {
  std::ostringstream s;
  s.precision(3);
  if (!success) return "scene: failed: " + message;
  s << "scene: " << objects << " objects placed (" << attempts << " draws) in " << wall_time
    << " s";
  return s.str();
}

Eigen::Vector3d GraspPoint(const io::SceneObject& part, const io::ObjectKind& kind) {
  return part.position + Eigen::Vector3d(0, 0, kind.height - kind.grasp_below_top);
}

Eigen::Vector3d InsertionPoint(const io::HoleInWorld& hole, const io::ObjectKind& part_kind) {
  // The inserted part stands on the hole's floor; the gripper holds it where it grasped it.
  return hole.top +
         Eigen::Vector3d(0, 0, -hole.depth + part_kind.height - part_kind.grasp_below_top);
}

ObjectReach ReachOf(const hw::Cell& cell, const io::SceneObject& object,
                    const hw::TopDownIkOptions& ik) {
  auto reaches = [&](const hw::Arm& arm, const Eigen::Vector3d& p) {
    return hw::SolveTopDownIk(arm, p, ik).success &&
           hw::SolveTopDownIk(arm, p + Eigen::Vector3d(0, 0, hw::kMinApproachHeight), ik).success;
  };
  ObjectReach reach;
  const io::ObjectKind& kind = cell.catalogue().Get(object.kind);
  for (const hw::Arm& arm : cell.arms()) {
    if (!kind.IsStand()) {
      if (reaches(arm, GraspPoint(object, kind))) reach.arms.push_back(arm.name());
      continue;
    }
    const io::ObjectKind& part = cell.catalogue().Get(kind.accepts);
    int reached = 0;
    const auto holes = io::HolesOf(object, kind);
    for (const auto& h : holes) reached += reaches(arm, InsertionPoint(h, part));
    if (reached == static_cast<int>(holes.size())) {
      reach.arms.push_back(arm.name());
    } else if (reached > 0) {
      reach.partly.push_back(arm.name());
    }
  }
  return reach;
}

namespace {

// What a placed object must satisfy, given its reach.
using ReachRule = std::function<bool(const ObjectReach&)>;

ReachRule AnyArm() {
  return [](const ObjectReach& r) { return !r.arms.empty(); };
}
// Reached by `arm` alone; no other arm reaches even a part of it.
ReachRule OnlyArm(const std::string& arm) {
  return [arm](const ObjectReach& r) {
    return r.arms.size() == 1 && r.arms[0] == arm && r.partly.empty();
  };
}
ReachRule Anything() {
  return [](const ObjectReach&) { return true; };
}

struct Request {
  std::string kind;
  ReachRule rule;
};

class Placer {
 public:
  Placer(const hw::Cell& cell, const SceneOptions& options, std::mt19937_64* rng)
      : cell_(cell), options_(options), rng_(*rng) {}

  // Places one object; false when no valid place was found within the draw budget.
  bool Place(const Request& request, const std::string& id, io::Scene* scene, int budget,
             int* attempts) {
    const io::ObjectKind& kind = cell_.catalogue().Get(request.kind);
    const io::TrayDescription& tray = cell_.tray();
    std::uniform_real_distribution<double> ux(tray.min_xy.x(), tray.max_xy.x());
    std::uniform_real_distribution<double> uy(tray.min_xy.y(), tray.max_xy.y());
    std::uniform_real_distribution<double> uyaw(-0.5 * M_PI, 0.5 * M_PI);
    for (int k = 0; k < budget; ++k) {
      ++*attempts;
      io::SceneObject o;
      o.id = id;
      o.kind = kind.name;
      o.position = Eigen::Vector3d(ux(rng_), uy(rng_), 0.0);
      // Stands are symmetric under a half turn; fuses are round, so their yaw is irrelevant.
      o.yaw = kind.shape == io::ShapeKind::kBox ? uyaw(rng_) : 0.0;
      if (!InsideTray(o, kind)) continue;
      bool free = true;
      for (const auto& other : scene->objects) {
        if (io::FootprintsOverlap(o, kind, other, cell_.catalogue().Get(other.kind),
                                  options_.min_gap)) {
          free = false;
          break;
        }
      }
      if (!free) continue;
      if (!request.rule(ReachOf(cell_, o, options_.ik))) continue;
      scene->objects.push_back(o);
      return true;
    }
    return false;
  }

 private:
  bool InsideTray(const io::SceneObject& o, const io::ObjectKind& kind) const {
    const io::TrayDescription& tray = cell_.tray();
    const double m = options_.edge_margin;
    std::vector<Eigen::Vector2d> corners;
    if (kind.shape == io::ShapeKind::kCylinder) {
      const double r = 0.5 * kind.diameter;
      corners = {{o.position.x() - r, o.position.y() - r},
                 {o.position.x() + r, o.position.y() + r}};
    } else {
      const Eigen::Rotation2Dd rot(o.yaw);
      for (int sx : {-1, 1}) {
        for (int sy : {-1, 1}) {
          corners.push_back(o.position.head<2>() +
                            rot * Eigen::Vector2d(0.5 * sx * kind.length, 0.5 * sy * kind.width));
        }
      }
    }
    for (const auto& c : corners) {
      if (c.x() < tray.min_xy.x() + m || c.x() > tray.max_xy.x() - m) return false;
      if (c.y() < tray.min_xy.y() + m || c.y() > tray.max_xy.y() - m) return false;
    }
    return true;
  }

  const hw::Cell& cell_;
  const SceneOptions& options_;
  std::mt19937_64& rng_;
};

std::vector<const io::ObjectKind*> StandKinds(const io::Catalogue& c) {
  std::vector<const io::ObjectKind*> stands;
  for (const auto& k : c.kinds) {
    if (k.IsStand()) stands.push_back(&k);
  }
  return stands;
}

// The requests of a layout kind, stands first (they are the hardest to fit).
std::vector<Request> Requests(const hw::Cell& cell, const SceneOptions& o) {
  const auto stands = StandKinds(cell.catalogue());
  auto need_stands = [&](std::size_t n) {
    if (stands.size() < n) {
      throw Error(std::string("layout \"") + ToString(o.kind) + "\" needs " + std::to_string(n) +
                  " stand kind(s) in the catalogue, it has " + std::to_string(stands.size()));
    }
  };
  std::vector<Request> req;
  auto add = [&](const std::string& kind, int n, const ReachRule& rule) {
    for (int i = 0; i < n; ++i) req.push_back({kind, rule});
  };
  switch (o.kind) {
    case LayoutKind::kStructured: {
      need_stands(1);
      const int holes = static_cast<int>(stands[0]->holes.size());
      for (const auto& arm : cell.arms()) add(stands[0]->name, 1, OnlyArm(arm.name()));
      for (const auto& arm : cell.arms()) add(stands[0]->accepts, holes, OnlyArm(arm.name()));
      break;
    }
    case LayoutKind::kScattered:
    case LayoutKind::kRedundant: {
      need_stands(1);
      const int n_stands = o.kind == LayoutKind::kScattered ? 2 : 3;
      add(stands[0]->name, n_stands, AnyArm());
      add(stands[0]->accepts, 6, AnyArm());
      break;
    }
    case LayoutKind::kCooperation: {
      need_stands(1);
      if (cell.arms().size() < 2) throw Error("layout \"cooperation\" needs at least two arms");
      std::string fuse_arm = o.fuse_arm, stand_arm = o.stand_arm;
      auto by_y = cell.arms();
      std::sort(by_y.begin(), by_y.end(), [](const hw::Arm& a, const hw::Arm& b) {
        return a.world_from_base.translation().y() < b.world_from_base.translation().y();
      });
      if (fuse_arm.empty()) fuse_arm = by_y.back().name();
      if (stand_arm.empty()) stand_arm = by_y.front().name();
      cell.arm(fuse_arm);
      cell.arm(stand_arm);
      if (fuse_arm == stand_arm)
        throw Error("cooperation: the fuse arm and the stand arm must differ");
      add(stands[0]->name, 1, OnlyArm(stand_arm));
      add(stands[0]->accepts, static_cast<int>(stands[0]->holes.size()), OnlyArm(fuse_arm));
      break;
    }
    case LayoutKind::kTwoTypes: {
      need_stands(2);
      for (int s = 0; s < 2; ++s) add(stands[s]->name, 1, AnyArm());
      for (int s = 0; s < 2; ++s) {
        add(stands[s]->accepts, static_cast<int>(stands[s]->holes.size()), AnyArm());
      }
      break;
    }
    case LayoutKind::kRandom: {
      // Stands first, then parts, each in catalogue order.
      for (bool stand_pass : {true, false}) {
        for (const auto& k : cell.catalogue().kinds) {
          auto it = o.counts.find(k.name);
          if (it == o.counts.end() || k.IsStand() != stand_pass) continue;
          add(k.name, it->second, o.require_reachable ? AnyArm() : Anything());
        }
      }
      for (const auto& [name, n] : o.counts) cell.catalogue().Get(name);  // unknown kinds
      break;
    }
  }
  return req;
}

}  // namespace

SceneSummary GenerateScene(const hw::Cell& cell, const SceneOptions& options, io::Scene* scene) {
  const auto start = std::chrono::steady_clock::now();
  SceneSummary summary;
  std::string error;
  if (!options.IsValid(&error)) {
    summary.message = "invalid options: " + error;
    return summary;
  }
  const std::vector<Request> requests = Requests(cell, options);
  std::mt19937_64 rng(options.seed);
  Placer placer(cell, options, &rng);
  // A bad early placement can leave no room for a later object: start the layout over then.
  const int per_object = std::max(50, options.max_attempts / 10);
  while (summary.attempts < options.max_attempts) {
    io::Scene s;
    int fuse_count = 0, stand_count = 0;
    bool complete = true;
    for (const Request& r : requests) {
      const bool stand = cell.catalogue().Get(r.kind).IsStand();
      const std::string id =
          stand ? "stand" + std::to_string(++stand_count) : "fuse" + std::to_string(++fuse_count);
      if (!placer.Place(r, id, &s, per_object, &summary.attempts)) {
        complete = false;
        summary.message = "could not place " + id + " (" + r.kind + ")";
        break;
      }
    }
    if (complete) {
      *scene = s;
      summary.success = true;
      summary.message.clear();
      summary.objects = static_cast<int>(s.objects.size());
      break;
    }
  }
  if (!summary.success) {
    summary.message = std::string("no ") + ToString(options.kind) + " layout found in " +
                      std::to_string(summary.attempts) + " draws (last: " + summary.message + ")";
  }
  summary.wall_time =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return summary;
}

}  // namespace bodyspace::datasets
