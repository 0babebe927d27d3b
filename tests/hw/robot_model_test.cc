#include "hw/robot_model.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <urdf_parser/urdf_parser.h>

#include <array>
#include <random>
#include <string>

#include "hw/geometry.h"
#include "io/error.h"
#include "tests/hw/hw_test_util.h"

namespace bodyspace::hw {
namespace {

using testing::Deg;
using ::testing::HasSubstr;
using testing::RandomJoints;
using testing::ReferenceUrdf;

// ---- Independent kinematics, written from shared/reference/cell.md, not from the URDFs ----

struct JointRow {
  Eigen::Vector3d origin;
  Eigen::Vector3d axis;
};
struct ArmTable {
  std::array<JointRow, 6> joints;
  double flange_to_tcp = 0.220;
};

ArmTable Tx90lTable() {
  const Eigen::Vector3d z = Eigen::Vector3d::UnitZ(), y = Eigen::Vector3d::UnitY();
  return ArmTable{{{{{0, 0, 0.478}, z},
                    {{0.050, 0, 0}, y},
                    {{0, 0.050, 0.500}, y},
                    {{0, 0, 0}, z},
                    {{0, 0, 0.550}, y},
                    {{0, 0, 0.100}, z}}}};
}

ArmTable Rx130bTable() {
  const Eigen::Vector3d z = Eigen::Vector3d::UnitZ(), y = Eigen::Vector3d::UnitY();
  return ArmTable{{{{{0, 0, 0.550}, z},
                    {{0, 0, 0}, y},
                    {{0, 0, 0.625}, y},
                    {{0, 0, 0}, z},
                    {{0, 0, 0.625}, y},
                    {{0, 0, 0.110}, z}}}};
}

// Hand-chained: base_from_link_i = prod (Translation(origin_k) * AngleAxis(q_k, axis_k)); the
// flange (tool0) frame is link_6 turned by rpy (0, -90, 0) and then (0, +90, 0).
std::array<Eigen::Isometry3d, 9> HandChained(const ArmTable& table, const Joints& q) {
  std::array<Eigen::Isometry3d, 9> frames;
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  frames[0] = t;
  for (int i = 0; i < 6; ++i) {
    t = t * Eigen::Translation3d(table.joints[i].origin) *
        Eigen::AngleAxisd(q[i], table.joints[i].axis);
    frames[i + 1] = t;
  }
  const Eigen::Isometry3d flange = t * Eigen::AngleAxisd(-M_PI / 2, Eigen::Vector3d::UnitY());
  frames[7] = flange * Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitY());
  frames[8] = frames[7] * Eigen::Translation3d(0, 0, table.flange_to_tcp);
  return frames;
}

// Modified Denavit-Hartenberg (Craig): T_i = RotX(alpha_{i-1}) TransX(a_{i-1}) RotZ(theta_i)
// TransZ(d_i). The DH frames differ from the URDF's (frames 4-6 sit at the wrist centre), so
// only points and the tool axis are compared.
struct DhRow {
  double alpha, a, theta_offset, d;
};
struct DhArm {
  std::array<DhRow, 6> rows;
  double wrist_to_flange;
};

DhArm Tx90lDh() {
  return DhArm{{{{0, 0, 0, 0.478},
                 {-M_PI / 2, 0.050, -M_PI / 2, 0},
                 {0, 0.500, M_PI / 2, 0.050},
                 {M_PI / 2, 0, 0, 0.550},
                 {-M_PI / 2, 0, 0, 0},
                 {M_PI / 2, 0, 0, 0}}},
               0.100};
}

DhArm Rx130bDh() {
  return DhArm{{{{0, 0, 0, 0.550},
                 {-M_PI / 2, 0, -M_PI / 2, 0},
                 {0, 0.625, M_PI / 2, 0},
                 {M_PI / 2, 0, 0, 0.625},
                 {-M_PI / 2, 0, 0, 0},
                 {M_PI / 2, 0, 0, 0}}},
               0.110};
}

struct DhPoints {
  Eigen::Vector3d wrist, flange, tcp, tool_axis;
};

DhPoints DenavitHartenberg(const DhArm& arm, const Joints& q) {
  Eigen::Matrix4d t = Eigen::Matrix4d::Identity();
  for (int i = 0; i < 6; ++i) {
    const DhRow& r = arm.rows[i];
    const double th = q[i] + r.theta_offset;
    const double ca = std::cos(r.alpha), sa = std::sin(r.alpha);
    const double ct = std::cos(th), st = std::sin(th);
    Eigen::Matrix4d m;
    m << ct, -st, 0, r.a,                  //
        st * ca, ct * ca, -sa, -sa * r.d,  //
        st * sa, ct * sa, ca, ca * r.d,    //
        0, 0, 0, 1;
    t = t * m;
  }
  DhPoints p;
  p.wrist = t.block<3, 1>(0, 3);
  p.tool_axis = t.block<3, 1>(0, 2);
  p.flange = p.wrist + arm.wrist_to_flange * p.tool_axis;
  p.tcp = p.flange + 0.220 * p.tool_axis;
  return p;
}

class RobotModelTest : public ::testing::TestWithParam<std::string> {
 protected:
  RobotModel Load() const { return RobotModel::FromUrdfFile(ReferenceUrdf(GetParam())); }
  ArmTable Table() const { return GetParam() == "tx90l" ? Tx90lTable() : Rx130bTable(); }
  DhArm Dh() const { return GetParam() == "tx90l" ? Tx90lDh() : Rx130bDh(); }
};

// ROS viewers draw <visual> elements only: every link that collides is also seen.
TEST(RobotModel, ReferenceUrdfsShowInRosViewers) {
  for (const char* arm : {"rx130b", "tx90l"}) {
    const urdf::ModelInterfaceSharedPtr model =
        urdf::parseURDF(testing::ReadText(ReferenceUrdf(arm)));
    ASSERT_TRUE(model) << arm;
    int links_with_visuals = 0;
    for (const auto& [name, link] : model->links_) {
      EXPECT_EQ(link->visual_array.size(), link->collision_array.size()) << arm << " " << name;
      links_with_visuals += link->visual_array.empty() ? 0 : 1;
      for (const auto& visual : link->visual_array) EXPECT_TRUE(visual->material) << name;
    }
    EXPECT_EQ(links_with_visuals, 8) << arm;  // base, six links, the gripper
  }
}

TEST(RobotModel, ZeroConfigurationIsUpright) {
  const RobotModel tx = RobotModel::FromUrdfFile(ReferenceUrdf("tx90l"));
  const Eigen::Isometry3d tx_flange = tx.BaseFromFlange(Joints::Zero());
  EXPECT_NEAR(tx_flange.translation().z(), 1.628, 1e-12);
  EXPECT_NEAR(tx_flange.translation().x(), 0.050, 1e-12);  // shoulder offset
  EXPECT_NEAR(tx_flange.translation().y(), 0.050, 1e-12);  // elbow offset
  EXPECT_TRUE(tx_flange.linear().isIdentity(1e-12));       // tool axis straight up
  EXPECT_NEAR(tx.BaseFromTcp(Joints::Zero()).translation().z(), 1.628 + 0.220, 1e-12);

  const RobotModel rx = RobotModel::FromUrdfFile(ReferenceUrdf("rx130b"));
  const Eigen::Isometry3d rx_flange = rx.BaseFromFlange(Joints::Zero());
  EXPECT_NEAR(rx_flange.translation().z(), 0.55 + 0.625 + 0.625 + 0.110, 1e-12);
  EXPECT_NEAR(rx_flange.translation().head<2>().norm(), 0.0, 1e-12);
  EXPECT_TRUE(rx_flange.linear().isIdentity(1e-12));
}

TEST_P(RobotModelTest, NamesLimitsAndSpeeds) {
  const RobotModel m = Load();
  EXPECT_EQ(m.name(), GetParam());
  EXPECT_THAT(m.joint_names(), ::testing::ElementsAre("j1", "j2", "j3", "j4", "j5", "j6"));
  EXPECT_THAT(m.link_names(),
              ::testing::ElementsAre("base_link", "link_1", "link_2", "link_3", "link_4", "link_5",
                                     "link_6", "flange", "tcp"));
  EXPECT_NEAR(m.tcp_offset(), 0.220, 1e-12);
  Joints lower, upper, speed;
  if (GetParam() == "tx90l") {
    lower << -180, -130, -145, -270, -115, -270;
    upper << 180, 147.5, 145, 270, 140, 270;
    speed << 400, 390, 420, 540, 475, 760;
  } else {
    lower << -160, -137.5, -142.5, -270, -105, -270;
    upper << 160, 137.5, 142.5, 270, 120, 270;
    speed << 165, 150, 190, 295, 260, 440;  // the RX160 placeholder
  }
  for (int i = 0; i < 6; ++i) {
    EXPECT_NEAR(m.lower()[i], Deg(lower[i]), 1e-12) << i;
    EXPECT_NEAR(m.upper()[i], Deg(upper[i]), 1e-12) << i;
    EXPECT_NEAR(m.max_velocity()[i], Deg(speed[i]), 1e-12) << i;
    EXPECT_NEAR(m.max_acceleration()[i],
                m.max_velocity()[i] / RobotModel::kNominalTimeToMaxVelocity, 1e-12);
  }
}

TEST_P(RobotModelTest, ForwardKinematicsMatchesHandChainedTable) {
  const RobotModel m = Load();
  const ArmTable table = Table();
  std::mt19937_64 rng(11);
  double worst = 0.0, worst_rotation = 0.0;
  for (int n = 0; n < 1000; ++n) {
    const Joints q = RandomJoints(m.lower(), m.upper(), &rng);
    const auto expected = HandChained(table, q);
    const std::vector<Eigen::Isometry3d> frames = m.ForwardKinematics(q);
    ASSERT_EQ(frames.size(), 9u);
    for (int k = 0; k < 9; ++k) {
      worst = std::max(worst, (frames[k].translation() - expected[k].translation()).norm());
      worst_rotation = std::max(worst_rotation, (frames[k].linear() - expected[k].linear()).norm());
    }
  }
  EXPECT_LT(worst, 1e-9);
  EXPECT_LT(worst_rotation, 1e-9);
}

TEST_P(RobotModelTest, ForwardKinematicsMatchesModifiedDh) {
  const RobotModel m = Load();
  const DhArm dh = Dh();
  std::mt19937_64 rng(12);
  double worst = 0.0;
  for (int n = 0; n < 1000; ++n) {
    const Joints q = RandomJoints(m.lower(), m.upper(), &rng);
    const DhPoints p = DenavitHartenberg(dh, q);
    const RobotModel::EndPoints e = m.EndPointsAt(q);
    worst = std::max({worst, (e.wrist - p.wrist).norm(), (e.flange - p.flange).norm(),
                      (e.tcp - p.tcp).norm(), (e.tool_axis - p.tool_axis).norm()});
  }
  EXPECT_LT(worst, 1e-9);
}

TEST_P(RobotModelTest, FastPathsAgreeWithFullForwardKinematics) {
  const RobotModel m = Load();
  std::mt19937_64 rng(13);
  for (int n = 0; n < 200; ++n) {
    const Joints q = RandomJoints(m.lower(), m.upper(), &rng);
    RobotModel::Frames frames;
    m.ForwardKinematics(q, &frames);
    const RobotModel::EndPoints e = m.EndPointsAt(q);
    EXPECT_LT((e.tcp - frames[RobotModel::kTcpFrame].translation()).norm(), 1e-12);
    EXPECT_LT((e.flange - frames[RobotModel::kFlangeFrame].translation()).norm(), 1e-12);
    EXPECT_LT((e.flange - frames[6].translation()).norm(), 1e-12);  // joint 6's origin
    EXPECT_LT((e.wrist - frames[RobotModel::kWristFrame].translation()).norm(), 1e-12);
    EXPECT_LT((e.tool_axis - frames[RobotModel::kFlangeFrame].linear().col(2)).norm(), 1e-12);
    EXPECT_LT((m.WristPoint(q) - e.wrist).norm(), 1e-12);
    EXPECT_TRUE(m.BaseFromTcp(q).isApprox(frames[RobotModel::kTcpFrame], 1e-12));
    EXPECT_TRUE(m.BaseFromFlange(q).isApprox(frames[RobotModel::kFlangeFrame], 1e-12));
    // The TCP lies on the tool axis, tcp_offset beyond the flange.
    EXPECT_LT((e.tcp - e.flange - m.tcp_offset() * e.tool_axis).norm(), 1e-12);
  }
}

TEST_P(RobotModelTest, JacobianMatchesFiniteDifferences) {
  const RobotModel m = Load();
  std::mt19937_64 rng(14);
  const double h = 1e-6;
  double worst = 0.0;
  for (int n = 0; n < 100; ++n) {
    const Joints q = RandomJoints(m.lower(), m.upper(), &rng);
    const Jacobian6 j = m.TcpJacobian(q);
    for (int i = 0; i < 6; ++i) {
      Joints qp = q, qm = q;
      qp[i] += h;
      qm[i] -= h;
      const Eigen::Isometry3d tp = m.BaseFromTcp(qp), tm = m.BaseFromTcp(qm);
      const Eigen::Vector3d v = (tp.translation() - tm.translation()) / (2 * h);
      const Eigen::AngleAxisd delta(tp.linear() * tm.linear().transpose());
      const Eigen::Vector3d w = delta.angle() * delta.axis() / (2 * h);
      worst = std::max({worst, (j.block<3, 1>(0, i) - v).norm(), (j.block<3, 1>(3, i) - w).norm()});
    }
  }
  EXPECT_LT(worst, 1e-6);
}

TEST_P(RobotModelTest, LimitChecks) {
  const RobotModel m = Load();
  EXPECT_TRUE(m.WithinLimits(Joints::Zero()));
  EXPECT_TRUE(m.WithinLimits(m.lower()));
  EXPECT_TRUE(m.WithinLimits(m.upper()));
  EXPECT_EQ(m.LimitViolation(m.upper()), "");
  Joints q = Joints::Zero();
  q[4] = m.upper()[4] + 0.01;
  EXPECT_FALSE(m.WithinLimits(q));
  EXPECT_THAT(m.LimitViolation(q), HasSubstr("j5"));
  EXPECT_THAT(m.LimitViolation(q), HasSubstr("above"));
  q = Joints::Zero();
  q[1] = m.lower()[1] - 0.02;
  EXPECT_FALSE(m.WithinLimits(q));
  EXPECT_THAT(m.LimitViolation(q), HasSubstr("j2"));
  EXPECT_THAT(m.LimitViolation(q), HasSubstr("below"));
  EXPECT_TRUE(m.WithinLimits(q, 0.03));  // the tolerance widens the limits
  q = Joints::Zero();
  q[2] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(m.WithinLimits(q));
  EXPECT_THAT(m.LimitViolation(q), HasSubstr("j3 is not finite"));
}

TEST_P(RobotModelTest, CapsulesFromCollisionGeometry) {
  const RobotModel m = Load();
  ASSERT_EQ(m.capsules().size(), 10u);
  std::vector<std::string> names;
  for (const LinkCapsule& c : m.capsules()) names.push_back(c.name);
  EXPECT_THAT(names, ::testing::ElementsAre("base", "shoulder", "upper_arm", "elbow", "forearm",
                                            "wrist", "flange_disc", "gripper_palm",
                                            "gripper_finger_left", "gripper_finger_right"));
  const LinkCapsule& palm = m.capsules()[7];
  EXPECT_EQ(palm.link, RobotModel::kFlangeFrame);
  // The 114 x 82 x 80 mm box: capsule along x, radius half the diagonal of 82 x 80 mm.
  EXPECT_NEAR(palm.radius, 0.5 * std::hypot(0.082, 0.080), 1e-12);
  EXPECT_NEAR((palm.b - palm.a).norm(), 0.114, 1e-12);
  EXPECT_NEAR(std::abs((palm.b - palm.a).x()), 0.114, 1e-12);
  // The fingers' rounded tips end at the TCP.
  const Joints q = Joints::Zero();
  const std::vector<Capsule> placed = m.CapsulesAt(q);
  const Eigen::Vector3d tcp = m.BaseFromTcp(q).translation();
  const Eigen::Vector3d axis = m.BaseFromTcp(q).linear().col(2);
  for (int i : {8, 9}) {
    const double tip = std::max(placed[i].a.dot(axis), placed[i].b.dot(axis)) + placed[i].radius;
    EXPECT_NEAR(tip, tcp.dot(axis), 1e-12);
    EXPECT_NEAR(placed[i].radius, 0.012, 1e-12);
  }
  // The allocating and the frame-based placement agree.
  RobotModel::Frames frames;
  m.ForwardKinematics(q, &frames);
  for (int i = 0; i < 10; ++i) {
    EXPECT_LT((m.CapsuleAt(i, frames).a - placed[i].a).norm(), 1e-12);
    EXPECT_LT((m.CapsuleAt(i, frames).b - placed[i].b).norm(), 1e-12);
  }
}

TEST_P(RobotModelTest, AdjacentLinksAreTheJointedAndTheZeroLengthSpans) {
  const RobotModel m = Load();
  for (int k = 0; k + 1 < RobotModel::kNumFrames; ++k) EXPECT_TRUE(m.AdjacentLinks(k, k + 1));
  EXPECT_TRUE(m.AdjacentLinks(2, 4));  // link_3 has zero length (j3 and j4 coincide)
  EXPECT_TRUE(m.AdjacentLinks(5, 7));  // link_6 has zero length (j6's origin is the flange)
  EXPECT_TRUE(m.AdjacentLinks(4, 2));  // symmetric
  EXPECT_FALSE(m.AdjacentLinks(1, 3));
  EXPECT_FALSE(m.AdjacentLinks(3, 5));
  EXPECT_FALSE(m.AdjacentLinks(4, 7));
  EXPECT_FALSE(m.AdjacentLinks(0, 7));
  // The RX130B's j2 sits at j1's origin; the TX90L's is 50 mm off it.
  EXPECT_EQ(m.AdjacentLinks(0, 2), GetParam() == "rx130b");
  // At the upright pose only adjacent capsules touch.
  const std::vector<Capsule> placed = m.CapsulesAt(Joints::Zero());
  for (int i = 0; i < static_cast<int>(placed.size()); ++i) {
    for (int j = i + 1; j < static_cast<int>(placed.size()); ++j) {
      if (m.AdjacentCapsules(i, j)) continue;
      EXPECT_GT(CapsuleDistance(placed[i], placed[j]), 0.0)
          << m.capsules()[i].name << " / " << m.capsules()[j].name;
    }
  }
}

TEST_P(RobotModelTest, ReachGeometryBoundsTheRealReach) {
  const RobotModel m = Load();
  const RobotModel::ReachGeometry& r = m.reach_geometry();
  EXPECT_TRUE(r.tcp_on_wrist_axis);
  EXPECT_NEAR(r.wrist_to_tcp, GetParam() == "tx90l" ? 0.320 : 0.330, 1e-12);
  std::mt19937_64 rng(15);
  for (int n = 0; n < 2000; ++n) {
    const Joints q = RandomJoints(m.lower(), m.upper(), &rng);
    const RobotModel::EndPoints e = m.EndPointsAt(q);
    EXPECT_LE(m.DistanceToShoulderCircle(e.wrist), r.max_shoulder_to_wrist + 1e-12);
    EXPECT_LE(m.DistanceToShoulderCircle(e.tcp), r.max_shoulder_to_tcp + 1e-12);
  }
}

INSTANTIATE_TEST_SUITE_P(ReferenceArms, RobotModelTest, ::testing::Values("tx90l", "rx130b"));

// ---- Broken URDFs ----

std::string Replace(std::string text, const std::string& from, const std::string& to) {
  const size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

std::string ErrorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "(no error)";
}

class BrokenUrdfTest : public ::testing::Test {
 protected:
  std::string Write(const std::string& name, const std::string& text) {
    const std::string path = dir_ / name;
    testing::WriteText(path, text);
    return path;
  }
  std::string ErrorLoading(const std::string& path) {
    return ErrorOf([&] { RobotModel::FromUrdfFile(path); });
  }
  const std::string good_ = testing::ReadText(ReferenceUrdf("tx90l"));
  testing::TempDir dir_;
};

TEST_F(BrokenUrdfTest, TheReferenceTextLoadsFromAString) {
  EXPECT_EQ(RobotModel::FromUrdfString(good_, "inline").name(), "tx90l");
}

TEST_F(BrokenUrdfTest, UnreadableFile) {
  const std::string path = dir_ / "missing.urdf";
  const std::string message = ErrorLoading(path);
  EXPECT_THAT(message, HasSubstr(path));
  EXPECT_THAT(message, HasSubstr("cannot open"));
}

TEST_F(BrokenUrdfTest, EmptyAndGarbage) {
  EXPECT_THAT(ErrorLoading(Write("empty.urdf", "")), HasSubstr("empty.urdf: the URDF is empty"));
  const std::string garbage = Write("garbage.urdf", "<robot name='x'><link name=");
  EXPECT_THAT(ErrorLoading(garbage), HasSubstr(garbage + ": not a valid URDF"));
}

TEST_F(BrokenUrdfTest, MissingJoint) {
  // Drop j3: link_3 is left without a parent, so the model has two roots.
  const size_t from = good_.find("<joint name=\"j3\"");
  const size_t to = good_.find("</joint>", from) + std::string("</joint>").size();
  std::string text = good_;
  text.erase(from, to - from);
  const std::string path = Write("no_j3.urdf", text);
  const std::string message = ErrorLoading(path);
  EXPECT_THAT(message, HasSubstr(path + ": "));
  EXPECT_THAT(message, ::testing::AnyOf(HasSubstr("not a valid URDF"), HasSubstr("j3")));
}

// Found by urdf_fuzz: a joint loop became a reference cycle inside urdfdom (a leak) and an
// error that named no joint. Each kind of loop is refused, naming the joints.
TEST_F(BrokenUrdfTest, JointLoopsAreRefusedNamingTheJoints) {
  const std::string self =
      Write("self.urdf", Replace(good_, "<parent link=\"link_1\"/>\n    <child link=\"link_2\"/>",
                                 "<parent link=\"link_1\"/>\n    <child link=\"link_1\"/>"));
  EXPECT_THAT(ErrorLoading(self),
              HasSubstr(self + ": joint 'j2' has link 'link_1' as both parent and child"));
  const std::string two = Write(
      "two_parents.urdf", Replace(good_, "<parent link=\"link_2\"/>\n    <child link=\"link_3\"/>",
                                  "<parent link=\"link_3\"/>\n    <child link=\"link_2\"/>"));
  EXPECT_THAT(ErrorLoading(two),
              HasSubstr(two + ": link 'link_2' is the child of two joints, 'j2' and 'j3'"));
  const std::string loop = Write(
      "loop.urdf", Replace(good_, "<parent link=\"base_link\"/>\n    <child link=\"link_1\"/>",
                           "<parent link=\"link_2\"/>\n    <child link=\"link_1\"/>"));
  EXPECT_THAT(ErrorLoading(loop), HasSubstr(loop + ": the joints make a loop through link"));
}

TEST_F(BrokenUrdfTest, TooFewRevoluteJoints) {
  // j4 made fixed: the chain then holds five revolute joints.
  std::string text =
      Replace(good_, "<joint name=\"j4\" type=\"revolute\">", "<joint name=\"j4\" type=\"fixed\">");
  const std::string path = Write("five_axes.urdf", text);
  const std::string message = ErrorLoading(path);
  EXPECT_THAT(message, HasSubstr(path + ": expected 6 revolute joints"));
  EXPECT_THAT(message, HasSubstr("found 5"));
}

TEST_F(BrokenUrdfTest, WrongJointType) {
  const std::string path =
      Write("prismatic.urdf", Replace(good_, "<joint name=\"j3\" type=\"revolute\">",
                                      "<joint name=\"j3\" type=\"prismatic\">"));
  EXPECT_THAT(ErrorLoading(path), HasSubstr(path + ": joint 'j3' is prismatic"));
  const std::string continuous =
      Write("continuous.urdf", Replace(good_, "<joint name=\"j6\" type=\"revolute\">",
                                       "<joint name=\"j6\" type=\"continuous\">"));
  EXPECT_THAT(ErrorLoading(continuous), HasSubstr("joint 'j6' is continuous"));
}

TEST_F(BrokenUrdfTest, MissingTcpOrFlange) {
  const std::string no_tcp =
      Write("no_tcp.urdf", Replace(Replace(good_, "<link name=\"tcp\"/>", "<link name=\"tip\"/>"),
                                   "<child link=\"tcp\"/>", "<child link=\"tip\"/>"));
  EXPECT_THAT(ErrorLoading(no_tcp), HasSubstr("no link named 'tcp'"));
  std::string text = Replace(good_, "<link name=\"tool0\"/>", "<link name=\"tool_zero\"/>");
  text = Replace(text, "<child link=\"tool0\"/>", "<child link=\"tool_zero\"/>");
  text = Replace(text, "<parent link=\"tool0\"/>", "<parent link=\"tool_zero\"/>");
  // Without tool0 the `flange` link serves, so this one still loads ...
  EXPECT_NO_THROW(RobotModel::FromUrdfString(text, "no_tool0"));
  text = Replace(text, "<link name=\"flange\"/>", "<link name=\"plate\"/>");
  text = Replace(text, "<child link=\"flange\"/>", "<child link=\"plate\"/>");
  text = Replace(text, "<parent link=\"flange\"/>", "<parent link=\"plate\"/>");
  // ... but with neither there is no flange frame.
  EXPECT_THAT(ErrorOf([&] { RobotModel::FromUrdfString(text, "no_flange"); }),
              HasSubstr("no_flange: no 'flange' link"));
}

TEST_F(BrokenUrdfTest, UnresolvableMeshIsNamed) {
  // The forearm's collision (not its visual, which comes first) becomes a mesh.
  const auto collision_mesh = [&](const std::string& filename) {
    std::string text = good_;
    const std::string cylinder = "<cylinder radius=\"0.07\" length=\"0.3\"/>";
    const std::size_t at = text.find(cylinder, text.find("<collision name=\"forearm\">"));
    return text.replace(at, cylinder.size(), "<mesh filename=\"" + filename + "\"/>");
  };
  const std::string path = Write("mesh.urdf", collision_mesh("package://x/forearm.stl"));
  const std::string message = ErrorLoading(path);
  EXPECT_THAT(message, HasSubstr(path + ": mesh 'package://x/forearm.stl': package 'x'"));
  EXPECT_EQ(message.find('\n'), std::string::npos);
  const std::string missing = Write("missing_mesh.urdf", collision_mesh("forearm.stl"));
  EXPECT_THAT(ErrorLoading(missing), HasSubstr("forearm.stl, which does not exist"));
}

}  // namespace
}  // namespace bodyspace::hw
