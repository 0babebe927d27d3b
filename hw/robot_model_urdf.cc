// Loading a RobotModel from its description: the URDF chain, the tool and the collision
// geometry (primitives and meshes fitted to capsules).
#include <console_bridge/console.h>
#include <tinyxml.h>
#include <urdf_parser/urdf_parser.h>

#include <algorithm>
#include <cassert>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <functional>
#include <map>
#include <mutex>
#include <sstream>

#include "hw/capsule_fit.h"
#include "hw/mesh_import.h"
#include "hw/robot_model.h"
#include "io/error.h"
#include "io/number_text.h"

namespace bodyspace::hw {
namespace {

Eigen::Isometry3d ToIsometry(const urdf::Pose& pose) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() =
      Eigen::Quaterniond(pose.rotation.w, pose.rotation.x, pose.rotation.y, pose.rotation.z)
          .normalized()
          .toRotationMatrix();
  t.translation() = Eigen::Vector3d(pose.position.x, pose.position.y, pose.position.z);
  return t;
}

std::string JointTypeName(int type) {
  switch (type) {
    case urdf::Joint::REVOLUTE:
      return "revolute";
    case urdf::Joint::CONTINUOUS:
      return "continuous";
    case urdf::Joint::PRISMATIC:
      return "prismatic";
    case urdf::Joint::FLOATING:
      return "floating";
    case urdf::Joint::PLANAR:
      return "planar";
    case urdf::Joint::FIXED:
      return "fixed";
    default:
      return "unknown";
  }
}

using io::NumberText;

// urdfdom reports why it rejected a file only through console_bridge; collect those lines so
// the Error can carry them instead of leaving them on stderr. console_bridge's handler is
// global, hence the lock (URDFs are parsed once per load, never in a hot path).
class CapturingOutputHandler : public console_bridge::OutputHandler {
 public:
  void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
    if (level < console_bridge::CONSOLE_BRIDGE_LOG_WARN) return;
    if (!text_.empty()) text_ += "; ";
    text_ += text;
  }
  const std::string& text() const { return text_; }

 private:
  std::string text_;
};

urdf::ModelInterfaceSharedPtr ParseWithMessages(const std::string& xml, std::string* messages) {
  static std::mutex mutex;
  std::lock_guard<std::mutex> lock(mutex);
  CapturingOutputHandler handler;
  console_bridge::OutputHandler* previous = console_bridge::getOutputHandler();
  console_bridge::useOutputHandler(&handler);
  urdf::ModelInterfaceSharedPtr model;
  try {
    model = urdf::parseURDF(xml);
  } catch (const std::exception& e) {
    handler.log(e.what(), console_bridge::CONSOLE_BRIDGE_LOG_ERROR, "", 0);
    model.reset();
  }
  console_bridge::useOutputHandler(previous);
  *messages = handler.text();
  return model;
}

// urdfdom holds a link's children by shared_ptr: a joint loop (a link its own child, links each
// other's ancestors) becomes a reference cycle it never frees (found by urdf_fuzz), and what it
// says of one does not name the joints. Refused here, from the XML, before urdfdom builds it.
void CheckJointTree(const std::string& xml, const std::function<Error(const std::string&)>& fail) {
  TiXmlDocument doc;
  doc.Parse(xml.c_str());
  const TiXmlElement* robot = doc.Error() ? nullptr : doc.RootElement();
  if (robot == nullptr) return;  // urdfdom says what is wrong with the XML
  std::map<std::string, std::pair<std::string, std::string>> parent_of;  // child -> parent, joint
  for (const TiXmlElement* j = robot->FirstChildElement("joint"); j != nullptr;
       j = j->NextSiblingElement("joint")) {
    const TiXmlElement* p = j->FirstChildElement("parent");
    const TiXmlElement* c = j->FirstChildElement("child");
    if (p == nullptr || c == nullptr || p->Attribute("link") == nullptr ||
        c->Attribute("link") == nullptr) {
      continue;  // urdfdom names what the joint lacks
    }
    const std::string joint = j->Attribute("name") != nullptr ? j->Attribute("name") : "";
    const std::string parent = p->Attribute("link"), child = c->Attribute("link");
    if (parent == child) {
      throw fail("joint '" + joint + "' has link '" + child + "' as both parent and child");
    }
    const auto [it, fresh] = parent_of.emplace(child, std::make_pair(parent, joint));
    if (!fresh) {
      throw fail("link '" + child + "' is the child of two joints, '" + it->second.second +
                 "' and '" + joint + "'");
    }
  }
  // With one parent each, a loop is a walk up the parents that comes back to where it started.
  for (const auto& [start, unused] : parent_of) {
    std::string link = start;
    for (std::size_t step = 0; step <= parent_of.size(); ++step) {
      const auto up = parent_of.find(link);
      if (up == parent_of.end()) break;
      link = up->second.first;
      if (link == start) {
        throw fail("the joints make a loop through link '" + start + "' (a URDF is a tree)");
      }
    }
  }
}

// A cell-declared tool's shapes ride on the flange frame, like the reference URDFs' gripper
// link, and become capsules by the URDF primitives' rule (RobotModel::capsules()).
void AddToolCapsules(const io::ToolDescription& tool, std::vector<LinkCapsule>* capsules) {
  for (const io::ToolShape& shape : tool.collision) {
    LinkCapsule capsule;
    capsule.link = RobotModel::kFlangeFrame;
    capsule.name = shape.name;
    Eigen::Vector3d half = Eigen::Vector3d::Zero();
    switch (shape.kind) {
      case io::ToolShape::Kind::kCylinder:
        half.z() = 0.5 * shape.length;
        capsule.radius = shape.radius;
        break;
      case io::ToolShape::Kind::kBox: {
        int longest = 0;
        shape.size.maxCoeff(&longest);
        half[longest] = 0.5 * shape.size[longest];
        capsule.radius =
            0.5 * std::hypot(shape.size[(longest + 1) % 3], shape.size[(longest + 2) % 3]);
        break;
      }
      case io::ToolShape::Kind::kSphere:
        capsule.radius = shape.radius;
        break;
    }
    const Eigen::Isometry3d origin = shape.Origin();
    capsule.a = origin * (-half);
    capsule.b = origin * half;
    capsules->push_back(capsule);
  }
}

}  // namespace

RobotModel RobotModel::FromUrdfFile(const std::string& urdf_path, const RobotLoadOptions& options) {
  std::ifstream in(urdf_path, std::ios::binary);
  if (!in) {
    throw Error(urdf_path + ": cannot open the URDF file (" + std::strerror(errno) + ")");
  }
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw Error(urdf_path + ": cannot read the URDF file");
  return FromUrdfString(text.str(), urdf_path, options);
}

RobotModel RobotModel::FromUrdfString(const std::string& xml, const std::string& source,
                                      const RobotLoadOptions& options) {
  const auto fail = [&](const std::string& what) -> Error { return Error(source + ": " + what); };
  if (xml.find_first_not_of(" \t\r\n") == std::string::npos) throw fail("the URDF is empty");
  CheckJointTree(xml, fail);
  std::string messages;
  const urdf::ModelInterfaceSharedPtr model = ParseWithMessages(xml, &messages);
  if (!model) {
    throw fail("not a valid URDF" +
               (messages.empty() ? std::string() : " (urdfdom: " + messages + ")"));
  }
  const urdf::LinkConstSharedPtr root = model->getRoot();
  if (!root) throw fail("the URDF has no root link");
  const io::ToolDescription* tool = options.tool ? &*options.tool : nullptr;
  // The chain ends at the TCP: the URDF's own `tcp` link, or the mount of the declared tool.
  const std::string end_name = tool != nullptr ? tool->mount : "tcp";
  if (tool != nullptr && model->getLink("tcp")) {
    throw fail("the description has a link called 'tcp' and the cell file declares a tool on '" +
               tool->mount + "'; give the tool in one place only");
  }
  const urdf::LinkConstSharedPtr end = model->getLink(end_name);
  if (!end) {
    throw fail(tool != nullptr ? "no link named '" + end_name + "' to mount the cell file's tool on"
                               : "no link named 'tcp' (the tool centre point frame); a "
                                 "description without its tool needs a \"tool\" in the cell file");
  }

  // The chain from the root to the end, root first.
  std::vector<urdf::JointConstSharedPtr> chain;
  for (urdf::LinkConstSharedPtr link = end; link != root;) {
    const urdf::JointConstSharedPtr joint = link->parent_joint;
    if (!joint) throw fail("link '" + link->name + "' has no parent joint");
    chain.push_back(joint);
    link = model->getLink(joint->parent_link_name);
    if (!link) throw fail("joint '" + joint->name + "' names an unknown parent link");
  }
  std::reverse(chain.begin(), chain.end());

  RobotModel m;
  m.name_ = model->getName();
  m.source_ = source;
  m.link_names_.push_back(root->name);

  // Where each URDF link sits: (frame index, frame_from_link).
  std::map<std::string, std::pair<int, Eigen::Isometry3d>> placement;
  placement[root->name] = {0, Eigen::Isometry3d::Identity()};

  const bool has_tool0 = model->getLink("tool0") != nullptr;
  const std::string flange_link = tool != nullptr ? tool->mount : has_tool0 ? "tool0" : "flange";
  int frame = 0;                                                      // current frame index
  Eigen::Isometry3d frame_from_here = Eigen::Isometry3d::Identity();  // accumulated fixed joints
  bool flange_found = false;
  std::vector<std::string> revolute_names;
  for (const urdf::JointConstSharedPtr& joint : chain) {
    const Eigen::Isometry3d origin = ToIsometry(joint->parent_to_joint_origin_transform);
    if (joint->type == urdf::Joint::FIXED) {
      frame_from_here = frame_from_here * origin;
      if (joint->child_link_name == flange_link && frame == kNumJoints && !flange_found) {
        m.link6_from_flange_ = frame_from_here;
        frame = kFlangeFrame;
        frame_from_here.setIdentity();
        flange_found = true;
        if (tool != nullptr) {
          m.flange_from_tcp_ = tool->MountFromTcp();
          frame = kTcpFrame;
          placement[joint->child_link_name] = {kFlangeFrame, frame_from_here};
          continue;
        }
      } else if (joint->child_link_name == "tcp") {
        if (static_cast<int>(revolute_names.size()) != kNumJoints) break;  // reported below
        if (!flange_found) {
          throw fail("no '" + flange_link + "' link between the sixth revolute joint and 'tcp'");
        }
        m.flange_from_tcp_ = frame_from_here;
        frame = kTcpFrame;
        frame_from_here.setIdentity();
      }
      placement[joint->child_link_name] = {frame, frame_from_here};
      continue;
    }
    if (joint->type != urdf::Joint::REVOLUTE) {
      throw fail("joint '" + joint->name + "' is " + JointTypeName(joint->type) +
                 "; the chain to '" + end_name +
                 "' may hold only revolute joints with limits and fixed joints");
    }
    if (frame >= kNumJoints || flange_found) {
      throw fail("more than six revolute joints between '" + root->name + "' and '" + end_name +
                 "' (the seventh is '" + joint->name + "'); only 6-axis arms are supported");
    }
    const int i = frame;  // index of this joint, 0-based
    JointSpec& spec = m.joints_[i];
    const Eigen::Isometry3d parent_from_joint = frame_from_here * origin;
    spec.origin_translation = parent_from_joint.translation();
    spec.origin_rotation = parent_from_joint.linear();
    spec.origin_rotates = !spec.origin_rotation.isIdentity(1e-15);
    const Eigen::Vector3d axis(joint->axis.x, joint->axis.y, joint->axis.z);
    if (!axis.allFinite() || axis.norm() < 1e-9) {
      throw fail("joint '" + joint->name + "' has a zero or invalid axis");
    }
    spec.axis = axis.normalized();
    spec.kind = AxisKind::kGeneral;
    for (int k = 0; k < 3; ++k) {
      if (std::abs(std::abs(spec.axis[k]) - 1.0) < 1e-15) {
        spec.kind = static_cast<AxisKind>(k);
        spec.sign = spec.axis[k] > 0 ? 1.0 : -1.0;
      }
    }
    if (!joint->limits) throw fail("joint '" + joint->name + "' has no <limit>");
    const urdf::JointLimits& limits = *joint->limits;
    if (!std::isfinite(limits.lower) || !std::isfinite(limits.upper) ||
        !(limits.lower < limits.upper)) {
      throw fail("joint '" + joint->name + "': limits must be finite with lower < upper, got " +
                 NumberText(limits.lower) + " .. " + NumberText(limits.upper) + " rad");
    }
    if (!std::isfinite(limits.velocity) || !(limits.velocity > 0)) {
      throw fail("joint '" + joint->name + "': velocity limit must be > 0 rad/s, got " +
                 NumberText(limits.velocity));
    }
    m.lower_[i] = limits.lower;
    m.upper_[i] = limits.upper;
    m.velocity_[i] = limits.velocity;
    revolute_names.push_back(joint->name);
    frame = i + 1;
    frame_from_here.setIdentity();
    m.link_names_.push_back(joint->child_link_name);
    placement[joint->child_link_name] = {frame, frame_from_here};
  }
  if (static_cast<int>(revolute_names.size()) != kNumJoints) {
    std::string names;
    for (const auto& n : revolute_names) names += (names.empty() ? "" : ", ") + n;
    throw fail("expected 6 revolute joints between '" + root->name + "' and '" + end_name +
               "', found " + std::to_string(revolute_names.size()) +
               (names.empty() ? "" : " (" + names + ")"));
  }
  if (tool != nullptr && !flange_found) {
    throw fail("the tool's mount '" + end_name +
               "' must follow the sixth joint through fixed joints");
  }
  if (frame != kTcpFrame) throw fail("'tcp' must follow the flange frame through fixed joints");
  m.joint_names_ = revolute_names;
  m.link_names_.push_back("flange");
  m.link_names_.push_back("tcp");

  // Links hanging off the chain (a gripper body, a camera mount) must be fixed to it.
  std::vector<urdf::LinkConstSharedPtr> pending;
  for (const auto& [name, where] : placement) pending.push_back(model->getLink(name));
  while (!pending.empty()) {
    const urdf::LinkConstSharedPtr link = pending.back();
    pending.pop_back();
    const auto [link_frame, frame_from_link] = placement.at(link->name);
    for (const urdf::JointSharedPtr& joint : link->child_joints) {
      if (placement.count(joint->child_link_name)) continue;
      if (joint->type != urdf::Joint::FIXED) {
        throw fail("joint '" + joint->name + "' (" + JointTypeName(joint->type) +
                   ") branches off the chain to '" + end_name +
                   "'; only fixed branches are supported");
      }
      placement[joint->child_link_name] = {
          link_frame, frame_from_link * ToIsometry(joint->parent_to_joint_origin_transform)};
      pending.push_back(model->getLink(joint->child_link_name));
    }
  }

  // Collision geometry -> capsules, in chain order for reproducible indices.
  std::vector<std::pair<int, std::string>> ordered;
  for (const auto& [name, where] : placement) ordered.emplace_back(where.first, name);
  std::sort(ordered.begin(), ordered.end());
  for (const auto& [link_frame, link_name] : ordered) {
    const urdf::LinkConstSharedPtr link = model->getLink(link_name);
    const Eigen::Isometry3d& frame_from_link = placement.at(link_name).second;
    const auto& collisions = link->collision_array;
    for (size_t k = 0; k < collisions.size(); ++k) {
      const urdf::CollisionSharedPtr& collision = collisions[k];
      if (!collision || !collision->geometry) continue;
      LinkCapsule capsule;
      capsule.link = link_frame;
      capsule.name = !collision->name.empty() ? collision->name
                     : collisions.size() == 1 ? link_name
                                              : link_name + "_" + std::to_string(k);
      const Eigen::Isometry3d frame_from_shape = frame_from_link * ToIsometry(collision->origin);
      Eigen::Vector3d half = Eigen::Vector3d::Zero();  // half segment in the shape's frame
      const urdf::Geometry& geometry = *collision->geometry;
      if (geometry.type == urdf::Geometry::CYLINDER) {
        const auto& cylinder = static_cast<const urdf::Cylinder&>(geometry);
        half = Eigen::Vector3d(0, 0, 0.5 * cylinder.length);
        capsule.radius = cylinder.radius;
      } else if (geometry.type == urdf::Geometry::BOX) {
        const auto& box = static_cast<const urdf::Box&>(geometry);
        const Eigen::Vector3d size(box.dim.x, box.dim.y, box.dim.z);
        int longest = 0;
        size.maxCoeff(&longest);
        half[longest] = 0.5 * size[longest];
        const double s1 = size[(longest + 1) % 3], s2 = size[(longest + 2) % 3];
        capsule.radius = 0.5 * std::hypot(s1, s2);
      } else if (geometry.type == urdf::Geometry::SPHERE) {
        capsule.radius = static_cast<const urdf::Sphere&>(geometry).radius;
      } else if (geometry.type == urdf::Geometry::MESH) {
        const auto& mesh = static_cast<const urdf::Mesh&>(geometry);
        MeshCapsuleFit report;
        report.link = link_name;
        report.name = capsule.name;
        report.mesh = ResolveMeshPath(mesh.filename, source, options.packages);
        report.scale = Eigen::Vector3d(mesh.scale.x, mesh.scale.y, mesh.scale.z);
        report.frame_from_mesh = frame_from_shape;
        const ImportedMesh imported = ImportMesh(report.mesh, report.scale);
        std::vector<Eigen::Vector3d> points;
        points.reserve(imported.vertices.size());
        for (const Eigen::Vector3d& v : imported.vertices) points.push_back(frame_from_shape * v);
        const CapsuleFit fit = FitCapsule(points, report.mesh);
        if (!(fit.radius > 0.0)) throw fail("mesh '" + report.mesh + "' has no extent");
        capsule.a = fit.a;
        capsule.b = fit.b;
        capsule.radius = fit.radius;
        report.capsule = static_cast<int>(m.capsules_.size());
        report.vertices = static_cast<int>(imported.vertices.size());
        report.radius = fit.radius;
        report.length = fit.length();
        report.capsule_volume = fit.volume;
        report.mesh_volume = imported.Volume();
        m.capsules_.push_back(capsule);
        m.mesh_fits_.push_back(report);
        continue;
      } else {
        throw fail("link '" + link_name + "': collision '" + capsule.name +
                   "' has an unknown geometry type");
      }
      if (!std::isfinite(capsule.radius) || capsule.radius <= 0 || !half.allFinite()) {
        throw fail("link '" + link_name + "': collision '" + capsule.name +
                   "' has a non-positive or invalid size");
      }
      capsule.a = frame_from_shape * (-half);
      capsule.b = frame_from_shape * half;
      m.capsules_.push_back(capsule);
    }
  }
  if (tool != nullptr) AddToolCapsules(*tool, &m.capsules_);
  m.ComputeDerivedData();
  return m;
}

}  // namespace bodyspace::hw
