#include "hw/cell_urdf.h"

#include <tinyxml.h>

#include <iomanip>
#include <sstream>

#include "io/error.h"
#include "io/ros_trajectory_writer.h"

namespace bodyspace::hw {
namespace {

std::string Triple(const Eigen::Vector3d& v) {
  std::ostringstream s;
  s << std::setprecision(17) << v.x() << " " << v.y() << " " << v.z();
  return s.str();
}

void Prefix(TiXmlElement* e, const char* attribute, const std::string& prefix) {
  if (const char* v = e->Attribute(attribute)) e->SetAttribute(attribute, prefix + v);
}

}  // namespace

std::string CombinedCellUrdf(const Cell& cell) {
  TiXmlDocument doc;
  doc.LinkEndChild(new TiXmlDeclaration("1.0", "utf-8", ""));
  auto* robot = new TiXmlElement("robot");
  robot->SetAttribute("name", cell.description().name);
  doc.LinkEndChild(robot);
  auto* world = new TiXmlElement("link");
  world->SetAttribute("name", "world");
  robot->LinkEndChild(world);
  for (const Arm& arm : cell.arms()) {
    TiXmlDocument part;
    if (!part.LoadFile(arm.description.urdf.c_str())) {
      throw Error(arm.description.urdf + ": cannot read the URDF: " + part.ErrorDesc());
    }
    const TiXmlElement* root = part.RootElement();
    if (root == nullptr || std::string(root->Value()) != "robot") {
      throw Error(arm.description.urdf + ": no <robot> element");
    }
    const std::string prefix = io::CombinedJointName(arm.name(), "");
    for (const TiXmlElement* e = root->FirstChildElement(); e != nullptr;
         e = e->NextSiblingElement()) {
      TiXmlElement* copy = e->Clone()->ToElement();
      Prefix(copy, "name", prefix);
      const std::string kind = copy->Value();
      if (kind == "joint") {
        for (const char* tag : {"parent", "child", "mimic"}) {
          if (TiXmlElement* c = copy->FirstChildElement(tag)) {
            Prefix(c, tag == std::string("mimic") ? "joint" : "link", prefix);
          }
        }
      }
      // Materials referred to by name inside links.
      for (TiXmlElement* v = copy->FirstChildElement("visual"); v != nullptr;
           v = v->NextSiblingElement("visual")) {
        if (TiXmlElement* m = v->FirstChildElement("material")) Prefix(m, "name", prefix);
      }
      robot->LinkEndChild(copy);
    }
    const Eigen::Isometry3d w = arm.description.WorldFromBase();
    auto* mount = new TiXmlElement("joint");
    mount->SetAttribute("name", prefix + "world_mount");
    mount->SetAttribute("type", "fixed");
    auto* parent = new TiXmlElement("parent");
    parent->SetAttribute("link", "world");
    auto* child = new TiXmlElement("child");
    child->SetAttribute("link", prefix + "base_link");
    auto* origin = new TiXmlElement("origin");
    origin->SetAttribute("xyz", Triple(w.translation()));
    origin->SetAttribute("rpy", Triple(Eigen::Vector3d(0, 0, arm.description.base_yaw)));
    mount->LinkEndChild(parent);
    mount->LinkEndChild(child);
    mount->LinkEndChild(origin);
    robot->LinkEndChild(mount);
  }
  TiXmlPrinter printer;
  printer.SetIndent("  ");
  doc.Accept(&printer);
  return printer.CStr();
}

}  // namespace bodyspace::hw
