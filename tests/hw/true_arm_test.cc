// The arm as built against its description: deviations in the cell file, their draw, joint
// compliance and the classical calibration that identifies them.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "hw/arm_perturbation.h"
#include "hw/cell.h"
#include "hw/kinematic_calibration.h"
#include "io/cell.h"
#include "io/error.h"
#include "tests/hw/hw_test_util.h"

namespace bodyspace::hw {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;

const Cell& Reference() {
  static const Cell cell = Cell::Load(io::ReferenceCellPath());
  return cell;
}

// The reference cell's description without its deviations: the arms as they are described.
Cell Described() {
  io::CellDescription d = Reference().description();
  for (io::ArmDescription& a : d.arms) a.deviation.reset();
  return Cell::FromDescription(d);
}

TEST(TrueArm, ReferenceCellArmsAreBuiltOffTheirDescription) {
  const Cell& cell = Reference();
  ASSERT_TRUE(cell.HasDeviations());
  for (std::size_t a = 0; a < cell.arms().size(); ++a) {
    EXPECT_FALSE(cell.arms()[a].as_built);
    EXPECT_TRUE(cell.true_arms()[a].as_built);
    const Joints q = cell.arms()[a].home();
    const double off = (cell.true_arms()[a].TcpInWorld(q) - cell.arms()[a].TcpInWorld(q)).norm();
    EXPECT_GT(off, 2e-4) << cell.arms()[a].name();
    EXPECT_LT(off, 5e-3) << cell.arms()[a].name();
  }
}

TEST(TrueArm, DrawIsDeterministicPerSeedAndExactIsTheDescription) {
  const Cell described = Described();
  const Arm& arm = described.arm("tx90l");
  PerturbOptions o;
  o.workspace_samples = 60;
  o.seed = 5;
  const io::ArmDeviation a = DrawDeviation(arm, o), b = DrawDeviation(arm, o);
  EXPECT_EQ(DeviationToParameters(a), DeviationToParameters(b));
  o.seed = 6;
  EXPECT_NE(DeviationToParameters(a), DeviationToParameters(DrawDeviation(arm, o)));

  o.profile = DeviationProfile::kExact;
  const io::ArmDeviation exact = DrawDeviation(arm, o);
  EXPECT_TRUE(exact.IsExact());
  const Arm built = ApplyDeviation(arm, exact);
  std::mt19937_64 rng(3);
  for (int k = 0; k < 50; ++k) {
    const Joints q = testing::RandomJoints(arm.work_lower(), arm.work_upper(), &rng);
    EXPECT_EQ(built.TcpInWorld(q), arm.TcpInWorld(q));
    EXPECT_EQ(built.FlangeInWorld(q), arm.FlangeInWorld(q));
  }
}

TEST(TrueArm, UncalibratedProfileMeetsItsErrorOverTheTray) {
  const Cell described = Described();
  for (const Arm& arm : described.arms()) {
    const std::vector<Joints> qs = TrayWorkspaceConfigurations(arm, 300, 99);
    ASSERT_GT(qs.size(), 250u);
    for (unsigned seed : {1u, 2u}) {
      PerturbOptions o;
      o.seed = seed;
      o.workspace_samples = 100;
      const TcpErrorStats s = CompareTcp(arm, ApplyDeviation(arm, DrawDeviation(arm, o)), qs);
      EXPECT_GT(s.rms, 0.9e-3) << arm.name() << " seed " << seed;
      EXPECT_LT(s.rms, 2.2e-3) << arm.name() << " seed " << seed;
      EXPECT_LT(s.max, 5e-3) << arm.name() << " seed " << seed;
    }
  }
}

TEST(TrueArm, GravityMakesACompliantArmSag) {
  const Cell described = Described();
  const Arm& arm = described.arm("rx130b");
  io::ArmDeviation d;
  d.compliance = io::JointCompliance{};
  d.compliance->link_mass << 30, 27, 8, 17, 3, 1;
  d.compliance->tool_mass = 2;
  d.compliance->stiffness << 0, 4e5, 2e5, 0, 0, 0;
  const Arm built = ApplyDeviation(arm, d);
  ASSERT_TRUE(built.model.compliant());
  // Upper arm and forearm horizontal: the shoulder carries the most torque.
  Joints q;
  q << 0.5, M_PI / 2, 0.0, 0.0, M_PI / 2, 0.0;
  const Eigen::Vector3d rigid = arm.TcpInWorld(q), sagging = built.TcpInWorld(q);
  EXPECT_LT(sagging.z(), rigid.z() - 5e-4);
  EXPECT_LT((sagging - rigid).norm(), 5e-3);
  // Upright, gravity has no lever on j2 and j3.
  Joints up = Joints::Zero();
  EXPECT_LT((built.TcpInWorld(up) - arm.TcpInWorld(up)).norm(), 1e-9);
}

// Joints spread over the tray workspace with the wrist turned around it: what babbling sees.
std::vector<Joints> CalibrationPoses(const Arm& arm, int count) {
  std::vector<Joints> qs = TrayWorkspaceConfigurations(arm, count, 7);
  std::mt19937_64 rng(11);
  std::normal_distribution<double> wrist(0.0, 0.3);
  for (Joints& q : qs) {
    for (int i = 3; i < 6; ++i) q[i] += wrist(rng);
    q = q.cwiseMax(arm.work_lower()).cwiseMin(arm.work_upper());
  }
  return qs;
}

io::BabbleLog ExactLog(const Arm& built, const std::vector<Joints>& qs) {
  io::BabbleLog log;
  log.Resize(static_cast<int>(qs.size()));
  for (int i = 0; i < log.size(); ++i) {
    log.t[i] = 0.1 * i;
    log.q.row(i) = qs[i].transpose();
    const RobotModel::EndPoints e = built.EndPointsInWorld(qs[i]);
    log.tcp.row(i) = e.tcp.transpose();
    log.flange.row(i) = e.flange.transpose();
  }
  return log;
}

TEST(Calibration, RecoversKnownParametersFromANoiselessLog) {
  const Cell described = Described();
  const Arm& arm = described.arm("tx90l");
  const std::vector<Joints> qs = CalibrationPoses(arm, 400);
  const io::BabbleLog probe = ExactLog(arm, qs);
  const std::vector<int> free = IdentifiableParameters(arm, probe);
  // The usual count for a 6R arm measured at two points: well below 53, well above 20.
  EXPECT_GT(free.size(), 24u);
  EXPECT_LT(free.size(), 53u);

  // A deviation in the identifiable parameters only, as large as an uncalibrated arm's.
  PerturbOptions o;
  o.compliance = false;
  o.workspace_samples = 60;
  const Eigen::VectorXd drawn = DeviationToParameters(DrawDeviation(arm, o));
  Eigen::VectorXd truth = Eigen::VectorXd::Zero(kCalibrationParameters);
  for (int k : free) truth[k] = drawn[k];
  const Arm built = ApplyDeviation(arm, ParametersToDeviation(truth));
  const CalibrationSummary s = CalibrateArm(arm, ExactLog(built, qs));
  EXPECT_GT(s.before.rms, 3e-4);
  EXPECT_LT(s.after.max, 1e-8);
  const Eigen::VectorXd found = DeviationToParameters(s.deviation);
  for (int k = 0; k < kCalibrationParameters; ++k) {
    EXPECT_NEAR(found[k], truth[k], 1e-6) << CalibrationParameterName(k);
  }
}

TEST(Calibration, CalibratedUrdfReproducesTheIdentifiedArm) {
  const Cell described = Described();
  const Arm& arm = described.arm("rx130b");
  PerturbOptions o;
  o.compliance = false;
  o.workspace_samples = 60;
  const io::ArmDeviation d = DrawDeviation(arm, o);
  const Arm built = ApplyDeviation(arm, d);
  const RobotModel calibrated =
      RobotModel::FromUrdfString(CalibratedUrdf(arm.description.urdf, d), "calibrated.urdf");
  EXPECT_EQ(calibrated.joint_names(), arm.model.joint_names());
  EXPECT_EQ(calibrated.capsules().size(), arm.model.capsules().size());
  std::mt19937_64 rng(5);
  for (int k = 0; k < 50; ++k) {
    const Joints q = testing::RandomJoints(arm.work_lower(), arm.work_upper(), &rng);
    const Eigen::Vector3d tcp = arm.world_from_base * calibrated.BaseFromTcp(q).translation();
    // urdfdom writes 6 significant digits: rpy to 1e-7 rad, about 0.3 um at the tool.
    EXPECT_LT((tcp - built.TcpInWorld(q)).norm(), 1e-6);
  }
}

nlohmann::json ReferenceJson() { return io::CellDescriptionToJson(Reference().description()); }

void ExpectRefused(const nlohmann::json& j, const std::vector<std::string>& parts) {
  try {
    io::CellDescriptionFromJson(j, "cell.json");
    ADD_FAILURE() << "accepted";
  } catch (const Error& e) {
    const std::string what = e.what();
    EXPECT_EQ(what.find('\n'), std::string::npos) << what;
    for (const std::string& p : parts) EXPECT_THAT(what, HasSubstr(p));
  }
}

TEST(Deviations, BadEntriesAreRefusedWithOneLine) {
  nlohmann::json j = ReferenceJson();
  j["arms"][0]["deviations"]["joint_zero_offsets"][1] = std::numeric_limits<double>::quiet_NaN();
  ExpectRefused(j, {"cell.json", "arms[0].deviations.joint_zero_offsets"});

  j = ReferenceJson();
  j["arms"][1]["deviations"]["joint_zero_offsets"][2] = 0.5;  // degrees typed as radians
  ExpectRefused(j, {"arms[1].deviations.joint_zero_offsets", "j3 = 0.5 rad", "radians"});

  j = ReferenceJson();
  j["arms"][0]["deviations"]["tool"]["tilt"] = {0.1, 0.0};  // 5.7 degrees
  ExpectRefused(j, {"arms[0].deviations.tool.tilt", "exceeds 5 deg"});

  j = ReferenceJson();
  j["arms"][0]["deviations"]["joint_origins"][3]["translation"] = {0.0, 0.02, 0.0};
  ExpectRefused(j, {"joint_origins[3].translation", "mm"});

  j = ReferenceJson();
  j["arms"][0]["deviations"]["joint_origins"].erase(0);
  ExpectRefused(j, {"joint_origins", "expected 6 entries"});

  j = ReferenceJson();
  j["arms"][0]["deviations"]["compliance"]["stiffness"][1] = 10.0;
  ExpectRefused(j, {"compliance.stiffness", "j2"});
}

TEST(Deviations, RoundTripThroughTheCellFile) {
  const io::CellDescription& d = Reference().description();
  const io::CellDescription back =
      io::CellDescriptionFromJson(io::CellDescriptionToJson(d), d.source);
  for (std::size_t a = 0; a < d.arms.size(); ++a) {
    ASSERT_TRUE(back.arms[a].deviation.has_value());
    EXPECT_EQ(DeviationToParameters(*back.arms[a].deviation),
              DeviationToParameters(*d.arms[a].deviation));
    EXPECT_EQ(back.arms[a].deviation->compliance.has_value(),
              d.arms[a].deviation->compliance.has_value());
  }
}

}  // namespace
}  // namespace bodyspace::hw
