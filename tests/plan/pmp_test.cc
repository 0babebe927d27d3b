#include "plan/pmp.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <random>

#include "datasets/babbler.h"
#include "hw/reachability.h"
#include "learn/body_training.h"
#include "tests/plan/measured_tcp_sensor.h"

namespace bodyspace::plan {
namespace {
using ::testing::HasSubstr;

// A small body model of the TX90L learnt from simulated babbling: coarse (millimetres off) on
// purpose, so that the tests show the closed loop doing its job.
struct Fixture {
  hw::Cell cell = hw::Cell::Load(io::ReferenceCellPath());
  learn::BodyModel model;
  Fixture() {
    datasets::BabbleOptions b;
    b.arm = "tx90l";
    b.samples = 1500;
    b.show_progress = false;
    io::BabbleLog log;
    EXPECT_TRUE(datasets::RunBabble(cell, b, &log).IsSuccess());
    learn::TrainBodyOptions t;
    t.hidden = {12, 12};
    t.restarts = 1;
    t.lm.max_epochs = 40;
    t.threads = 1;
    t.show_progress = false;
    const auto s = learn::RunTrainBody(t, log, "tx90l", &model);
    EXPECT_TRUE(s.ok()) << s.BriefReport();
  }
};

const Fixture& F() {
  static const Fixture f;
  return f;
}

PmpReacher MakeReacher(PmpOptions o = {}) {
  const hw::Arm& arm = F().cell.arm("tx90l");
  return PmpReacher(F().model, arm.description.work_lower, arm.description.work_upper, o);
}

// Targets the true arm reaches top-down, from the true inverse kinematics.
std::vector<Eigen::Vector3d> ReachableTargets(int n) {
  const hw::Arm& arm = F().cell.arm("tx90l");
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> ux(-0.1, 0.4), uy(0.1, 0.45), uz(0.03, 0.15);
  std::vector<Eigen::Vector3d> targets;
  while (static_cast<int>(targets.size()) < n) {
    const Eigen::Vector3d p(ux(rng), uy(rng), uz(rng));
    if (hw::SolveTopDownIk(arm, p).success) targets.push_back(p);
  }
  return targets;
}

TEST(Pmp, ClosedLoopReachesFixedTargetsWithinAMillimetre) {
  const hw::Arm& arm = F().cell.arm("tx90l");
  testing::MeasuredTcpSensor sensor(arm);
  PmpReacher reacher = MakeReacher();
  for (const auto& target : ReachableTargets(25)) {
    ReachProblem p;
    p.start = arm.description.home;
    p.tcp_offset = arm.model.tcp_offset();
    p.target = target;
    const ReachResult r = reacher.Reach(p, &sensor);
    ASSERT_TRUE(r.IsReached()) << target.transpose() << ": " << r.BriefReport();
    // Judged with the true kinematics, not the model.
    EXPECT_LT((arm.TcpInWorld(r.q) - target).norm(), 1e-3);
    const double axis = std::acos(-arm.ToolAxisInWorld(r.q).z());
    EXPECT_LT(axis, 2.0 * M_PI / 180.0);
    EXPECT_TRUE(arm.WithinWorkingRange(r.q, 1e-9));
    for (const auto& q : r.joint_path) EXPECT_TRUE(arm.WithinWorkingRange(q, 1e-9));
    EXPECT_EQ(r.joint_path.front(), arm.description.home);
    EXPECT_EQ(r.joint_path.back(), r.q);
    EXPECT_EQ(r.joint_path.size(), r.tcp_path.size());
  }
}

TEST(Pmp, OpenLoopIsOnlyAsGoodAsTheModel) {
  const hw::Arm& arm = F().cell.arm("tx90l");
  PmpReacher reacher = MakeReacher();
  ReachProblem p;
  p.start = arm.description.home;
  p.tcp_offset = arm.model.tcp_offset();
  p.target = ReachableTargets(1)[0];
  const ReachResult r = reacher.Reach(p);
  EXPECT_FALSE(r.measured_miss.has_value());
  // The model believes it is there (by its own verdict: from a home beside the tray the
  // relaxation may settle a millimetre or two short, which only the closed loop corrects).
  EXPECT_TRUE(r.IsReached()) << r.BriefReport();
  EXPECT_LT(r.predicted_miss, reacher.options().open_loop_tolerance);
  EXPECT_EQ(r.feedback_rounds, 0);
}

TEST(Pmp, UnreachableTargetEndsAtTheNearestPointAndSaysHowFar) {
  const hw::Arm& arm = F().cell.arm("tx90l");
  testing::MeasuredTcpSensor sensor(arm);
  PmpReacher reacher = MakeReacher();
  ReachProblem p;
  p.start = arm.description.home;
  p.tcp_offset = arm.model.tcp_offset();
  p.target = Eigen::Vector3d(1.4, 0.3, 0.05);  // 2 m from the base
  const ReachResult r = reacher.Reach(p, &sensor);
  EXPECT_EQ(r.status, ReachStatus::kUnreachable);
  ASSERT_TRUE(r.measured_miss.has_value());
  EXPECT_GT(*r.measured_miss, 0.3);
  EXPECT_THAT(r.message, HasSubstr("mm from the target"));
  EXPECT_TRUE(arm.WithinWorkingRange(r.q, 1e-9));
}

TEST(Pmp, PathIsSmoothFromStartToGoal) {
  const hw::Arm& arm = F().cell.arm("tx90l");
  PmpReacher reacher = MakeReacher();
  ReachProblem p;
  p.start = arm.description.home;
  p.tcp_offset = arm.model.tcp_offset();
  p.target = ReachableTargets(2)[1];
  const ReachResult r = reacher.Reach(p);
  ASSERT_GE(r.joint_path.size(), 10u);
  for (std::size_t i = 1; i < r.joint_path.size(); ++i) {
    EXPECT_LE((r.joint_path[i] - r.joint_path[i - 1]).cwiseAbs().maxCoeff(),
              reacher.options().max_joint_step + 1e-12);
  }
}

TEST(Pmp, InvalidRequestsAreReported) {
  PmpOptions bad;
  bad.tbg_steps = 0;
  EXPECT_FALSE(bad.IsValid(nullptr));
  PmpReacher reacher = MakeReacher(bad);
  ReachProblem p;
  p.target = Eigen::Vector3d(0.1, 0.3, 0.05);
  const ReachResult r = reacher.Reach(p);
  EXPECT_EQ(r.status, ReachStatus::kInvalid);
  EXPECT_THAT(r.message, HasSubstr("tbg_steps"));
  PmpReacher good = MakeReacher();
  p.target = Eigen::Vector3d(NAN, 0, 0);
  EXPECT_EQ(good.Reach(p).status, ReachStatus::kInvalid);
}

}  // namespace
}  // namespace bodyspace::plan
