#include "hw/sim.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "hw/geometry.h"
#include "hw/reachability.h"
#include "hw/sim_program_builder.h"
#include "hw/sim_schedule.h"
#include "hw/world.h"
#include "io/cell.h"
#include "io/error.h"

namespace bodyspace::hw {
namespace {
using ::testing::ElementsAre;
using ::testing::HasSubstr;

// The reference cell with the arms' homes over their own sides of the tray (TCP 0.25 m up at
// (0.12, -0.15) and (0.12, 0.36)), where the collision programs below were timed: both arms
// reach the meeting points together from there. The reference homes beside the tray would
// bring the RX130B there long after the TX90L has left.
const Cell& ReferenceCell() {
  static const Cell cell = [] {
    io::CellDescription d = io::ReadCellDescription(io::ReferenceCellPath());
    for (io::ArmDescription& arm : d.arms) {
      if (arm.name == "rx130b") {
        arm.home << 0.851038, 0.688287, 1.049215, 0.0, 1.40409, 0.0;
      } else {
        arm.home << -0.493155, 0.316899, 1.330523, 0.0, 1.49417, 0.0;
      }
    }
    return Cell::FromDescription(std::move(d));
  }();
  return cell;
}

// A fuse and a stand on the rx130b's side of the tray, away from the shared band where the
// collision programs meet.
io::Scene TestScene() {
  io::Scene scene;
  io::SceneObject fuse;
  fuse.id = "fuse1";
  fuse.kind = "fuse-14x51";
  fuse.position = Eigen::Vector3d(0.22, -0.16, 0.0);
  io::SceneObject stand;
  stand.id = "stand1";
  stand.kind = "stand-3x14";
  stand.position = Eigen::Vector3d(0.05, -0.18, 0.0);
  scene.objects = {fuse, stand};
  return scene;
}

// The meeting points of the collision programs: in the band both arms reach, 60 mm apart.
const Eigen::Vector3d kRxMeet(0.08, 0.09, 0.15);
const Eigen::Vector3d kTxMeet(0.08, 0.15, 0.15);

const io::SimViolation* FirstOfKind(const SimulationSummary& s, io::ViolationKind kind) {
  for (const auto& v : s.report.violations) {
    if (v.kind == kind) return &v;
  }
  return nullptr;
}

std::string Describe(const SimulationSummary& s) { return s.FullReport(); }

// Where an arm of `program` is at time t, by linear interpolation of its samples (the
// program's own times: these test programs have no waits that shift anything).
Joints ArmAt(const io::ArmProgram& arm, double t) {
  Joints q = arm.home;
  for (const io::ProgramStep& s : arm.steps) {
    if (s.type != io::StepType::kMove) continue;
    const auto& tr = s.trajectory;
    if (t >= tr.t.back()) {
      q = tr.q.back();
      continue;
    }
    if (t <= tr.t.front()) break;
    const auto it = std::upper_bound(tr.t.begin(), tr.t.end(), t);
    const std::size_t k = static_cast<std::size_t>(it - tr.t.begin()) - 1;
    const double f = (t - tr.t[k]) / (tr.t[k + 1] - tr.t[k]);
    return tr.q[k] + f * (tr.q[k + 1] - tr.q[k]);
  }
  return q;
}

// The closest pair of capsules between the two arms at time t, computed independently of the
// simulator from the arms' capsule models.
struct Closest {
  double distance = std::numeric_limits<double>::infinity();
  std::string rx_link, tx_link;
};
Closest ClosestPair(const io::Program& program, double t) {
  // The simulator judges the arms as built.
  const Arm& rx = ReferenceCell().true_arm("rx130b");
  const Arm& tx = ReferenceCell().true_arm("tx90l");
  const auto rc = rx.CapsulesInWorld(ArmAt(*program.Find("rx130b"), t));
  const auto tc = tx.CapsulesInWorld(ArmAt(*program.Find("tx90l"), t));
  Closest best;
  for (std::size_t i = 0; i < rc.size(); ++i) {
    for (std::size_t j = 0; j < tc.size(); ++j) {
      const double d = CapsuleDistance(rc[i], tc[j]);
      if (d < best.distance) {
        best = {d, rx.model.capsules()[i].name, tx.model.capsules()[j].name};
      }
    }
  }
  return best;
}

// Both arms drive to the meeting points at once and come back; with `wait`, the tx90l first
// waits until the rx130b has left again (or, with `wait_for_arrival`, only until it arrived).
io::Program MeetingProgram(bool wait, bool wait_for_arrival = false) {
  ProgramBuilder b(ReferenceCell(), TestScene());
  const int arrive = b.MoveToTcp("rx130b", kRxMeet);
  const int leave = b.MoveTo("rx130b", ReferenceCell().arm("rx130b").home());
  if (wait) b.WaitFor("tx90l", "rx130b", wait_for_arrival ? arrive : leave);
  b.MoveToTcp("tx90l", kTxMeet);
  b.MoveTo("tx90l", ReferenceCell().arm("tx90l").home());
  return b.Build();
}

TEST(Sim, ArmsDrivenIntoEachOtherAreFlaggedWithTimeAndLinks) {
  const io::Program program = MeetingProgram(/*wait=*/false);
  const SimulationSummary s = Simulate(ReferenceCell(), TestScene(), program);
  ASSERT_EQ(s.status, SimStatus::kUnsafe) << Describe(s);
  EXPECT_EQ(s.report.verdict, io::SimVerdict::kUnsafe);
  const io::SimViolation* v = FirstOfKind(s, io::ViolationKind::kArmArm);
  ASSERT_NE(v, nullptr) << Describe(s);
  EXPECT_EQ(&s.report.violations.front(), v) << "the collision is the first violation";
  EXPECT_THAT(v->arms, ElementsAre("rx130b", "tx90l"));
  ASSERT_TRUE(v->distance.has_value());
  EXPECT_LT(*v->distance, 0.010);
  EXPECT_LE(v->time, v->worst_time);
  EXPECT_LE(v->worst_time, v->end_time);

  // The time: the first instant the independent check finds the arms closer than 10 mm, to
  // within one sample of the program (dense search at 0.5 ms), and exactly the first of the
  // program's sample times (the simulator's grid) where it does.
  double first_dense = -1.0;
  for (double t = 0.0; t <= program.Makespan(); t += 0.0005) {
    if (ClosestPair(program, t).distance < 0.010) {
      first_dense = t;
      break;
    }
  }
  ASSERT_GE(first_dense, 0.0);
  std::vector<double> grid;
  for (const auto& arm : program.arms) {
    for (const auto& step : arm.steps)
      grid.insert(grid.end(), step.trajectory.t.begin(), step.trajectory.t.end());
  }
  std::sort(grid.begin(), grid.end());
  double first_on_grid = -1.0;
  for (double t : grid) {
    if (ClosestPair(program, t).distance < 0.010) {
      first_on_grid = t;
      break;
    }
  }
  EXPECT_NEAR(v->time, first_on_grid, 1e-9);
  EXPECT_GE(v->time, first_dense - 0.0005);
  EXPECT_LT(v->time - first_dense, 0.1);
  // The links: the closest pair at that time, named in the message too.
  const Closest at = ClosestPair(program, v->time);
  EXPECT_THAT(v->links, ElementsAre(at.rx_link, at.tx_link));
  EXPECT_THAT(v->message, HasSubstr(at.rx_link));
  EXPECT_THAT(v->message, HasSubstr(at.tx_link));
  EXPECT_THAT(s.message, HasSubstr("rx130b"));
  EXPECT_TRUE(s.report.min_arm_clearance.measured);
  EXPECT_LT(s.report.min_arm_clearance.distance, 0.0);  // the grippers overlap
}

TEST(Sim, TheSameProgramWithAWaitIsAccepted) {
  const io::Program program = MeetingProgram(/*wait=*/true);
  const SimulationSummary s = Simulate(ReferenceCell(), TestScene(), program);
  EXPECT_EQ(s.status, SimStatus::kOk) << Describe(s);
  EXPECT_EQ(s.report.verdict, io::SimVerdict::kOk);
  EXPECT_TRUE(s.report.violations.empty());
  ASSERT_TRUE(s.report.min_arm_clearance.measured);
  EXPECT_GE(s.report.min_arm_clearance.distance, 0.010);
  // The tx90l waited while the rx130b went and came back.
  const io::ArmProgram& rx = *program.Find("rx130b");
  const double rx_busy = rx.steps[0].Duration() + rx.steps[1].Duration();
  ASSERT_EQ(s.report.arms.size(), 2u);
  EXPECT_EQ(s.report.arms[1].name, "tx90l");
  EXPECT_NEAR(s.report.arms[1].waiting, rx_busy, 1e-9);
  EXPECT_NEAR(s.report.arms[0].busy, rx_busy, 1e-9);
  EXPECT_NEAR(s.report.makespan, program.Makespan(), 1e-9);
  EXPECT_NEAR(s.report.arms[0].idle, s.report.makespan - rx_busy, 1e-9);
  EXPECT_GT(s.report.arms[0].path_length, 0.2);
  EXPECT_TRUE(s.report.warnings.empty()) << s.report.warnings.front();
}

TEST(Sim, WaitingOnlyForArrivalStillCollides) {
  const SimulationSummary s = Simulate(ReferenceCell(), TestScene(), MeetingProgram(true, true));
  EXPECT_EQ(s.status, SimStatus::kUnsafe) << Describe(s);
  EXPECT_NE(FirstOfKind(s, io::ViolationKind::kArmArm), nullptr);
}

// rx130b picks fuse1 and inserts it into stand1/h2 with the TCP `offset` off the insertion
// point.
io::Program InsertProgram(const Eigen::Vector3d& offset) {
  const io::Scene scene = TestScene();
  const io::Catalogue& catalogue = ReferenceCell().catalogue();
  const io::ObjectKind& fuse_kind = catalogue.Get("fuse-14x51");
  const Eigen::Vector3d grasp = GraspPointOf(*scene.Find("fuse1"), fuse_kind);
  const io::HoleInWorld hole =
      io::HolesOf(*scene.Find("stand1"), catalogue.Get("stand-3x14"))[1];  // stand1/h2
  const Eigen::Vector3d insert = InsertionPointOf(hole, fuse_kind) + offset;
  const Eigen::Vector3d up(0, 0, 0.08);
  ProgramBuilder b(ReferenceCell(), scene);
  b.MoveToTcp("rx130b", grasp + up);
  b.MoveLineTo("rx130b", grasp);
  b.Grasp("rx130b", "fuse1", grasp);
  b.MoveLineTo("rx130b", grasp + up);
  b.MoveToTcp("rx130b", insert + up);
  b.MoveLineTo("rx130b", insert);
  b.Release("rx130b", "fuse1", hole.name, insert);
  b.MoveLineTo("rx130b", insert + up);
  b.MoveTo("rx130b", ReferenceCell().arm("rx130b").home());
  return b.Build();
}

TEST(Sim, PickAndInsertIsCorrect) {
  const SimulationSummary s = Simulate(ReferenceCell(), TestScene(), InsertProgram({0, 0, 0}));
  EXPECT_EQ(s.status, SimStatus::kOk) << Describe(s);
  EXPECT_EQ(s.report.parts_inserted, 1);
  ASSERT_EQ(s.report.stands.size(), 1u);
  EXPECT_EQ(s.report.stands[0].filled_after, 1);
  EXPECT_THAT(s.report.stands[0].inserted, ElementsAre("fuse1 -> stand1/h2"));
  EXPECT_FALSE(s.report.stands[0].complete);
  EXPECT_EQ(s.report.assemblies_completed, 0);
  const io::SceneObject* stand = s.final_scene.Find("stand1");
  ASSERT_NE(stand, nullptr);
  EXPECT_THAT(stand->filled, ElementsAre("stand1/h2"));
  EXPECT_EQ(s.final_scene.Find("fuse1"), nullptr);
  // The part moved with the gripper: the rx130b's TCP trace reaches the stand.
  ASSERT_FALSE(s.tcp_traces[0].empty());
  EXPECT_TRUE(s.report.min_object_clearance.measured);
  EXPECT_GE(s.report.min_object_clearance.distance, -0.0005);
}

TEST(Sim, AReleaseTwoMillimetresOffAHoleIsFlagged) {
  const SimulationSummary s = Simulate(ReferenceCell(), TestScene(), InsertProgram({0.002, 0, 0}));
  EXPECT_NE(s.status, SimStatus::kOk) << Describe(s);
  const io::SimViolation* release = FirstOfKind(s, io::ViolationKind::kRelease);
  ASSERT_NE(release, nullptr) << Describe(s);
  EXPECT_THAT(release->message, HasSubstr("from stand1/h2's axis"));
  EXPECT_THAT(release->arms, ElementsAre("rx130b"));
  ASSERT_TRUE(release->step.has_value());
  EXPECT_EQ(*release->step, 6);
  ASSERT_TRUE(release->distance.has_value());
  EXPECT_NEAR(*release->distance, 0.002, 0.0003);
  // On its way down the misaligned fuse hits the stand's top before the release.
  const io::SimViolation* crash = FirstOfKind(s, io::ViolationKind::kPartObject);
  ASSERT_NE(crash, nullptr) << Describe(s);
  EXPECT_THAT(crash->links, ElementsAre("part:fuse1", "object:stand1"));
  EXPECT_LT(crash->time, release->time);
  EXPECT_EQ(s.report.parts_inserted, 0);
  EXPECT_FALSE(s.report.arms[0].steps[6].ok);
}

TEST(Sim, AGraspOfAnObjectThatIsNotThereIsFlagged) {
  const io::Scene scene = TestScene();
  const Eigen::Vector3d empty_spot(0.25, -0.02, 0.041);
  ProgramBuilder b(ReferenceCell(), scene);
  b.MoveToTcp("rx130b", empty_spot + Eigen::Vector3d(0, 0, 0.08));
  b.MoveLineTo("rx130b", empty_spot);
  const int grasp = b.Grasp("rx130b", "fuse1", empty_spot);  // fuse1 stands elsewhere
  const int ghost = b.Grasp("rx130b", "fuse7", empty_spot);  // no such object at all
  const SimulationSummary s = Simulate(ReferenceCell(), scene, b.Build());
  EXPECT_EQ(s.status, SimStatus::kIncorrect) << Describe(s);
  EXPECT_EQ(s.report.verdict, io::SimVerdict::kIncorrect);
  ASSERT_EQ(s.report.violations.size(), 2u) << Describe(s);
  const io::SimViolation& first = s.report.violations[0];
  EXPECT_EQ(first.kind, io::ViolationKind::kGrasp);
  EXPECT_EQ(first.step.value_or(-1), grasp);
  EXPECT_THAT(first.message, HasSubstr("from fuse1's grasp point"));
  EXPECT_GT(first.distance.value_or(0.0), 0.1);
  const io::SimViolation& second = s.report.violations[1];
  EXPECT_EQ(second.step.value_or(-1), ghost);
  EXPECT_THAT(second.message, HasSubstr("no object \"fuse7\""));
  EXPECT_EQ(s.message, first.message);
  EXPECT_FALSE(s.report.arms[0].steps[grasp].ok);
}

TEST(Sim, ADeadlockedPairOfWaitsIsAnError) {
  io::Program p = MeetingProgram(false);
  // rx130b waits for the tx90l's return (its step 1) before it moves; the tx90l waits for the
  // rx130b's return before it returns itself.
  auto& rx = p.arms[0].steps;
  auto& tx = p.arms[1].steps;
  io::ProgramStep rx_wait;
  rx_wait.type = io::StepType::kWait;
  rx_wait.wait_arm = "tx90l";
  rx_wait.wait_step = 2;
  rx.insert(rx.begin(), rx_wait);
  io::ProgramStep tx_wait;
  tx_wait.type = io::StepType::kWait;
  tx_wait.wait_arm = "rx130b";
  tx_wait.wait_step = 2;
  tx.insert(tx.begin() + 1, tx_wait);
  // Renumber and re-time contiguously (the stated times do not matter to the deadlock).
  for (auto* steps : {&rx, &tx}) {
    double t = 0.0;
    for (std::size_t k = 0; k < steps->size(); ++k) {
      io::ProgramStep& s = (*steps)[k];
      s.index = static_cast<int>(k);
      const double shift = t - s.t_start;
      s.t_start += shift;
      s.t_end = s.type == io::StepType::kWait ? s.t_start : s.t_end + shift;
      for (double& x : s.trajectory.t) x += shift;
      t = s.t_end;
    }
  }
  ASSERT_NO_THROW(io::ValidateProgram(p, "deadlock"));
  const ExecutedSchedule schedule = ExecuteSchedule(p);
  EXPECT_FALSE(schedule.complete);
  EXPECT_EQ(schedule.cycle.size(), 2u);
  const SimulationSummary s = Simulate(ReferenceCell(), TestScene(), p);
  EXPECT_EQ(s.status, SimStatus::kDeadlock) << Describe(s);
  EXPECT_EQ(s.report.verdict, io::SimVerdict::kError);
  EXPECT_FALSE(s.ok());
  EXPECT_THAT(s.message, HasSubstr("deadlock"));
  EXPECT_THAT(s.message, HasSubstr("rx130b step 0 waits for tx90l step 2"));
  EXPECT_THAT(s.message, HasSubstr("tx90l step 1 waits for rx130b step 2"));
  const io::SimViolation* v = FirstOfKind(s, io::ViolationKind::kDeadlock);
  ASSERT_NE(v, nullptr);
  // The tx90l got stuck when its first move ended.
  EXPECT_NEAR(v->time, p.arms[1].steps[0].t_end, 1e-9);
}

TEST(Sim, ExecutedTimelineFollowsTheWaitsNotTheStatedTimes) {
  io::Program p = MeetingProgram(true);
  // The wait claims to end a second later than the step it waits for.
  auto& tx = p.arms[1].steps;
  for (std::size_t k = 0; k < tx.size(); ++k) {
    if (tx[k].type == io::StepType::kWait) {
      tx[k].t_end += 1.0;
    } else {
      tx[k].t_start += 1.0;
      tx[k].t_end += 1.0;
      for (double& t : tx[k].trajectory.t) t += 1.0;
    }
  }
  ASSERT_NO_THROW(io::ValidateProgram(p, "late"));
  const ExecutedSchedule schedule = ExecuteSchedule(p);
  ASSERT_TRUE(schedule.complete);
  EXPECT_NEAR(schedule.steps[1][1].start, p.arms[0].steps[1].t_end, 1e-9);
  EXPECT_NEAR(schedule.Shift(p, 1, 1), -1.0, 1e-9);
  const SimulationSummary s = Simulate(ReferenceCell(), TestScene(), p);
  EXPECT_EQ(s.status, SimStatus::kOk) << Describe(s);
  ASSERT_FALSE(s.report.warnings.empty());
  EXPECT_THAT(s.report.warnings.front(), HasSubstr("earlier than planned"));
  EXPECT_NEAR(s.report.makespan, p.Makespan() - 1.0, 1e-9);
}

TEST(Sim, JointLimitsAndSpeedsAreChecked) {
  // Too fast for a cell that demands 20 % of the rated speeds (the builder plans at 30 %).
  const io::Program program = MeetingProgram(true);
  SimOptions slow;
  slow.speed_limit_fraction = 0.2;
  const SimulationSummary hard = Simulate(ReferenceCell(), TestScene(), program, slow);
  EXPECT_EQ(hard.status, SimStatus::kUnsafe) << Describe(hard);
  // Accelerating from rest is the first excess.
  const io::SimViolation* acceleration = FirstOfKind(hard, io::ViolationKind::kJointAcceleration);
  ASSERT_NE(acceleration, nullptr) << Describe(hard);
  EXPECT_THAT(acceleration->message, HasSubstr("20 % of rated"));
  slow.check_acceleration = false;
  const SimulationSummary fast = Simulate(ReferenceCell(), TestScene(), program, slow);
  EXPECT_EQ(fast.status, SimStatus::kUnsafe) << Describe(fast);
  const io::SimViolation* speed = FirstOfKind(fast, io::ViolationKind::kJointSpeed);
  ASSERT_NE(speed, nullptr) << Describe(fast);
  EXPECT_EQ(FirstOfKind(fast, io::ViolationKind::kJointAcceleration), nullptr);
  EXPECT_THAT(speed->message, HasSubstr("rad/s, limit"));
  // At the rated speeds the same program passes.
  EXPECT_EQ(Simulate(ReferenceCell(), TestScene(), program).status, SimStatus::kOk);

  // A move beyond j2's upper limit.
  const Arm& rx = ReferenceCell().arm("rx130b");
  ProgramBuilder b(ReferenceCell(), TestScene());
  Joints beyond = rx.home();
  beyond[1] = rx.model.upper()[1] + 0.05;
  b.MoveTo("rx130b", beyond);
  const SimulationSummary limit = Simulate(ReferenceCell(), TestScene(), b.Build());
  const io::SimViolation* v = FirstOfKind(limit, io::ViolationKind::kJointLimit);
  ASSERT_NE(v, nullptr) << Describe(limit);
  EXPECT_THAT(v->links, ElementsAre("j2"));
  EXPECT_THAT(v->message, HasSubstr("upper limit"));
  EXPECT_NE(limit.status, SimStatus::kOk);
}

TEST(Sim, AProgramMustFitTheCellAndTheScene) {
  io::Program p = MeetingProgram(true);
  io::Scene other = TestScene();
  other.objects[0].position.x() += 0.01;
  const SimulationSummary wrong_scene = Simulate(ReferenceCell(), other, p);
  EXPECT_EQ(wrong_scene.status, SimStatus::kMismatch);
  EXPECT_THAT(wrong_scene.message, HasSubstr("another scene"));
  SimOptions lax;
  lax.check_scene_digest = false;
  EXPECT_EQ(Simulate(ReferenceCell(), other, p, lax).status, SimStatus::kOk);

  io::Program renamed = p;
  renamed.arms[1].name = "ur5";
  renamed.arms[0].steps.clear();  // nothing waits on the renamed arm any more
  renamed.arms[1].steps.erase(renamed.arms[1].steps.begin());
  for (std::size_t k = 0; k < renamed.arms[1].steps.size(); ++k)
    renamed.arms[1].steps[k].index = static_cast<int>(k);
  const SimulationSummary unknown = Simulate(ReferenceCell(), TestScene(), renamed);
  EXPECT_EQ(unknown.status, SimStatus::kMismatch);
  EXPECT_THAT(unknown.message, ::testing::AnyOf(HasSubstr("ur5"), HasSubstr("format")));

  io::Program other_cell = p;
  other_cell.cell = "lab-cell";
  EXPECT_THAT(Simulate(ReferenceCell(), TestScene(), other_cell).message, HasSubstr("lab-cell"));

  SimOptions bad;
  bad.arm_arm_margin = -1.0;
  const SimulationSummary invalid = Simulate(ReferenceCell(), TestScene(), p, bad);
  EXPECT_EQ(invalid.status, SimStatus::kInvalidOptions);
  EXPECT_THAT(invalid.message, HasSubstr("arm_arm_margin"));
}

TEST(Sim, ReportsReadBack) {
  const SimulationSummary s = Simulate(ReferenceCell(), TestScene(), MeetingProgram(false));
  std::ostringstream out;
  io::WriteSimReport(out, s.report);
  std::istringstream in(out.str());
  const io::SimReport r = io::ReadSimReport(in, "report.json");
  EXPECT_EQ(r.verdict, io::SimVerdict::kUnsafe);
  ASSERT_EQ(r.violations.size(), s.report.violations.size());
  EXPECT_EQ(r.violations[0].kind, io::ViolationKind::kArmArm);
  EXPECT_EQ(r.violations[0].links, s.report.violations[0].links);
  EXPECT_EQ(r.violations[0].time, s.report.violations[0].time);
  EXPECT_EQ(r.min_arm_clearance.distance, s.report.min_arm_clearance.distance);
  EXPECT_EQ(r.arms.size(), 2u);
  EXPECT_EQ(r.arms[0].steps.size(), s.report.arms[0].steps.size());
  EXPECT_THAT(s.BriefReport(), HasSubstr("unsafe"));
  EXPECT_THAT(s.FullReport(), HasSubstr("arm-arm"));
  // A report with an unknown verdict is refused with the field named.
  std::string text = out.str();
  text.replace(text.find("\"unsafe\""), 8, "\"fine\"");
  std::istringstream broken(text);
  try {
    io::ReadSimReport(broken, "report.json");
    FAIL() << "unknown verdict accepted";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("verdict"));
  }
}

}  // namespace
}  // namespace bodyspace::hw
