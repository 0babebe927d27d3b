// Arms of other makers loaded from their descriptions as shipped (hw/data/descriptions).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "hw/cell.h"
#include "hw/mesh_import.h"
#include "io/cell.h"
#include "io/error.h"
#include "tests/hw/hw_test_util.h"

namespace bodyspace::hw {
namespace {

using ::testing::HasSubstr;

std::string MixedCellPath() { return io::DataDirectory() + "/mixed_cell/cell.json"; }
std::string DescriptionPath(const std::string& rest) {
  return io::DataDirectory() + "/descriptions/" + rest;
}

template <typename F>
std::string ErrorOf(F&& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

RobotLoadOptions Pg70OnTool0(const std::string& package, const std::string& dir) {
  RobotLoadOptions o;
  o.packages[package] = DescriptionPath(dir);
  io::ToolDescription tool;
  tool.tcp_xyz = Eigen::Vector3d(0, 0, 0.22);
  io::ToolShape palm;
  palm.name = "gripper_palm";
  palm.size = Eigen::Vector3d(0.114, 0.082, 0.080);
  palm.xyz = Eigen::Vector3d(0, 0, 0.04);
  tool.collision.push_back(palm);
  o.tool = tool;
  return o;
}

RobotModel Ur5() {
  return RobotModel::FromUrdfFile(
      DescriptionPath("ur_description/urdf/ur5_joint_limited_robot.urdf"),
      Pg70OnTool0("ur_description", "ur_description"));
}
RobotModel Irb2400() {
  return RobotModel::FromUrdfFile(DescriptionPath("abb_irb2400_support/urdf/irb2400.urdf"),
                                  Pg70OnTool0("abb_irb2400_support", "abb_irb2400_support"));
}

TEST(MakerDescription, Ur5ForwardKinematicsIsTheMakersOwn) {
  const RobotModel m = Ur5();
  EXPECT_EQ(m.joint_names().front(), "shoulder_pan_joint");
  // UR5 at zero (DH: d1 0.089159, a2 0.425, a3 0.39225, d4 0.10915, d5 0.09465, d6 0.0823):
  // the arm stretched along x, the flange facing +y.
  const Eigen::Isometry3d flange = m.BaseFromFlange(Joints::Zero());
  EXPECT_LT((flange.translation() - Eigen::Vector3d(0.81725, 0.19145, -0.005491)).norm(), 1e-5);
  EXPECT_LT((flange.linear().col(2) - Eigen::Vector3d::UnitY()).norm(), 1e-6);
  EXPECT_NEAR(m.tcp_offset(), 0.22, 1e-12);
  const RobotModel::EndPoints e = m.EndPointsAt(Joints::Zero());
  EXPECT_LT((e.tcp - flange.translation() - 0.22 * Eigen::Vector3d::UnitY()).norm(), 1e-6);
  // The offset wrist: the TCP does not lie on the tool axis through the wrist point.
  EXPECT_FALSE(m.reach_geometry().tcp_on_wrist_axis);
}

TEST(MakerDescription, Irb2400ForwardKinematicsIsTheMakersOwn) {
  const RobotModel m = Irb2400();
  // IRB 2400 at zero: the wrist centre 855 mm forward and 1455 mm up, the flange 85 mm beyond.
  const Eigen::Isometry3d flange = m.BaseFromFlange(Joints::Zero());
  EXPECT_LT((flange.translation() - Eigen::Vector3d(0.94, 0, 1.455)).norm(), 1e-4);
  EXPECT_LT((flange.linear().col(2) - Eigen::Vector3d::UnitX()).norm(), 1e-4);
  EXPECT_TRUE(m.reach_geometry().tcp_on_wrist_axis);
}

TEST(MakerDescription, EveryMeshLiesInsideItsCapsule) {
  for (const RobotModel& m : {Ur5(), Irb2400()}) {
    ASSERT_GE(m.mesh_fits().size(), 7u) << m.name();
    for (const MeshCapsuleFit& f : m.mesh_fits()) {
      const LinkCapsule& c = m.capsules().at(f.capsule);
      const ImportedMesh mesh = ImportMesh(f.mesh, f.scale);
      for (const Eigen::Vector3d& v : mesh.vertices) {
        const Eigen::Vector3d p = f.frame_from_mesh * v;
        const Eigen::Vector3d ab = c.b - c.a;
        const double t =
            ab.squaredNorm() > 0 ? std::clamp((p - c.a).dot(ab) / ab.squaredNorm(), 0.0, 1.0) : 0;
        ASSERT_LE((p - (c.a + t * ab)).norm(), c.radius + 1e-9) << m.name() << " " << f.name;
      }
      // A capsule around a link costs volume, but not absurdly much.
      if (f.mesh_volume > 0) {
        EXPECT_LT(f.capsule_volume / f.mesh_volume, 8.0) << f.name;
      }
    }
    // The cell file's tool rides on the flange frame after the meshes.
    EXPECT_EQ(m.capsules().back().name, "gripper_palm");
    EXPECT_EQ(m.capsules().back().link, RobotModel::kFlangeFrame);
  }
}

TEST(MakerDescription, ToolGivenTwiceOrMountMissingIsRefused) {
  RobotLoadOptions tool;
  tool.tool = io::ToolDescription();
  tool.tool->tcp_xyz = Eigen::Vector3d(0, 0, 0.2);
  const std::string reference = testing::ReferenceUrdf("tx90l");
  EXPECT_THAT(ErrorOf([&] { RobotModel::FromUrdfFile(reference, tool); }),
              HasSubstr("has a link called 'tcp' and the cell file declares a tool"));
  RobotLoadOptions ur = Pg70OnTool0("ur_description", "ur_description");
  ur.tool->mount = "tool_flange";
  EXPECT_THAT(ErrorOf([&] {
                RobotModel::FromUrdfFile(
                    DescriptionPath("ur_description/urdf/ur5_joint_limited_robot.urdf"), ur);
              }),
              HasSubstr("no link named 'tool_flange' to mount the cell file's tool on"));
  // Without a tool, a maker's description says what it lacks.
  EXPECT_THAT(ErrorOf([&] {
                RobotModel::FromUrdfFile(
                    DescriptionPath("ur_description/urdf/ur5_joint_limited_robot.urdf"),
                    {{{"ur_description", DescriptionPath("ur_description")}}, std::nullopt});
              }),
              HasSubstr("needs a \"tool\" in the cell file"));
}

// A maker-style chain of `joints` revolute joints (and one prismatic at `prismatic`, 1-based)
// ending at tool0.
std::string ChainUrdf(int joints, int prismatic = 0) {
  std::string s = "<robot name='chain'><link name='base_link'/>";
  std::string parent = "base_link";
  for (int i = 1; i <= joints; ++i) {
    const std::string link = "link_" + std::to_string(i);
    s += "<link name='" + link + "'/><joint name='joint_" + std::to_string(i) + "' type='" +
         (i == prismatic ? "prismatic" : "revolute") + "'><parent link='" + parent +
         "'/><child link='" + link +
         "'/><origin xyz='0 0 0.2'/><axis xyz='0 1 0'/><limit lower='-2' upper='2' "
         "velocity='1' effort='0'/></joint>";
    parent = link;
  }
  return s + "<link name='tool0'/><joint name='flange' type='fixed'><parent link='" + parent +
         "'/><child link='tool0'/></joint></robot>";
}

TEST(MakerDescription, UnsupportedJointsAreRefusedInOneLineNamingTheJoint) {
  RobotLoadOptions tool;
  tool.tool = io::ToolDescription();
  tool.tool->tcp_xyz = Eigen::Vector3d(0, 0, 0.2);
  EXPECT_NO_THROW(RobotModel::FromUrdfString(ChainUrdf(6), "six", tool));
  const std::string seven =
      ErrorOf([&] { RobotModel::FromUrdfString(ChainUrdf(7), "seven", tool); });
  EXPECT_THAT(seven, HasSubstr("seven: more than six revolute joints"));
  EXPECT_THAT(seven, HasSubstr("the seventh is 'joint_7'"));
  EXPECT_EQ(seven.find('\n'), std::string::npos);
  const std::string slide =
      ErrorOf([&] { RobotModel::FromUrdfString(ChainUrdf(6, 3), "slide", tool); });
  EXPECT_THAT(slide, HasSubstr("slide: joint 'joint_3' is prismatic"));
  EXPECT_EQ(slide.find('\n'), std::string::npos);
}

TEST(MakerDescription, TheMixedCellLoadsBothMakersWithTheirTools) {
  const Cell cell = Cell::Load(MixedCellPath());
  ASSERT_EQ(cell.arms().size(), 2u);
  for (const Arm& arm : cell.arms()) {
    EXPECT_NEAR(arm.model.tcp_offset(), 0.22, 1e-12) << arm.name();
    EXPECT_TRUE(arm.description.tool.has_value());
    EXPECT_DOUBLE_EQ(arm.description.gripper.opening, 0.069);
    EXPECT_GE(arm.model.mesh_fits().size(), 7u);
  }
}

}  // namespace
}  // namespace bodyspace::hw
