#include "hw/simple_message_driver.h"

#include <gtest/gtest.h>

#include <chrono>

#include "tests/hw/fake_controller.h"

namespace bodyspace::hw {
namespace {
using testing::FakeController;
using testing::FakeControllerOptions;

TrajectoryPoint Point(double j1, double duration) {
  TrajectoryPoint p;
  p.q[0] = j1;
  p.velocity = 0.5;
  p.duration = duration;
  return p;
}

// Reads states until j1 is within 1e-4 rad of `j1`; false if not within `states` messages.
bool WaitForJ1(SimpleMessageDriver& driver, double j1, int states, JointState* state) {
  for (int k = 0; k < states; ++k) {
    if (!driver.ReadJointState(state).ok()) return false;
    if (std::abs(state->q[0] - j1) < 1e-4) return true;
  }
  return false;
}

TEST(SimpleMessageDriverTest, StreamsPointsAndFollowsTheFeedback) {
  FakeController controller(FakeControllerOptions{});
  SimpleMessageDriver driver(controller.DriverOptions());
  ASSERT_TRUE(driver.Connect().ok());
  JointState s;
  ASSERT_TRUE(driver.ReadJointState(&s).ok());
  EXPECT_NEAR(s.q.norm(), 0.0, 1e-6);
  const DriverResult r = driver.StreamTrajectory({Point(0.2, 0.5), Point(0.4, 0.5)});
  ASSERT_TRUE(r.ok()) << r.message;
  ASSERT_TRUE(WaitForJ1(driver, 0.4, 500, &s));
  EXPECT_GE(s.time, 1.0 - 1e-3);  // controller time: two 0.5 s segments
  EXPECT_TRUE(driver.last_status().has_value());
  const auto points = controller.points();
  ASSERT_EQ(points.size(), 2u);
  EXPECT_EQ(points[0].sequence, 0);
  EXPECT_EQ(points[1].sequence, 1);
  EXPECT_FLOAT_EQ(points[1].joints[0], 0.4f);
  EXPECT_TRUE(driver.Stop().ok());
  EXPECT_EQ(driver.SetGripper(true).status, DriverStatus::kUnsupported);
}

TEST(SimpleMessageDriverTest, JointPositionStatesWork) {
  FakeControllerOptions o;
  o.send_joint_position = true;
  FakeController controller(o);
  SimpleMessageDriver driver(controller.DriverOptions());
  ASSERT_TRUE(driver.Connect().ok());
  ASSERT_TRUE(driver.StreamTrajectory({Point(-0.1, 0.2)}).ok());
  JointState s;
  EXPECT_TRUE(WaitForJ1(driver, -0.1, 500, &s));
  EXPECT_FALSE(s.has_velocity);
}

TEST(SimpleMessageDriverTest, ImpreciseControllerClockFallsBackToTheHostClock) {
  FakeControllerOptions o;
  o.clock_start = 1e6;  // 11.6 days of uptime: float32 steps of 62.5 ms
  FakeController controller(o);
  SimpleMessageDriver driver(controller.DriverOptions());
  ASSERT_TRUE(driver.Connect().ok());
  JointState s;
  ASSERT_TRUE(driver.ReadJointState(&s).ok());
  EXPECT_DOUBLE_EQ(s.time, s.host_time);

  FakeController precise(FakeControllerOptions{});
  SimpleMessageDriver driver2(precise.DriverOptions());
  ASSERT_TRUE(driver2.Connect().ok());
  ASSERT_TRUE(driver2.ReadJointState(&s).ok());
  EXPECT_LT(s.time, 100.0);  // the controller's clock
}

TEST(SimpleMessageDriverTest, MalformedStateStreamIsAProtocolError) {
  FakeControllerOptions o;
  o.corrupt_state = true;
  FakeController controller(o);
  SimpleMessageDriver driver(controller.DriverOptions());
  ASSERT_TRUE(driver.Connect().ok());
  JointState s;
  const DriverResult r = driver.ReadJointState(&s);
  EXPECT_EQ(r.status, DriverStatus::kProtocolError);
  EXPECT_NE(r.message.find("frame length 1073741824"), std::string::npos) << r.message;
}

TEST(SimpleMessageDriverTest, HostClockByDefaultAndInt32TimesAreRefused) {
  FakeControllerOptions o;
  o.clock_start = 100.0;
  o.int32_time = true;
  FakeController controller(o);
  SimpleMessageDriverOptions d = controller.DriverOptions();
  d.feedback_time = false;
  SimpleMessageDriver driver(d);
  ASSERT_TRUE(driver.Connect().ok());
  JointState s;
  ASSERT_TRUE(driver.ReadJointState(&s).ok());
  EXPECT_DOUBLE_EQ(s.time, s.host_time);

  FakeController controller2(o);
  SimpleMessageDriver trusting(controller2.DriverOptions());
  ASSERT_TRUE(trusting.Connect().ok());
  const DriverResult r = trusting.ReadJointState(&s);
  EXPECT_EQ(r.status, DriverStatus::kProtocolError);
  EXPECT_NE(r.message.find("int32"), std::string::npos) << r.message;
}

TEST(SimpleMessageDriverTest, RefusedPoint) {
  FakeControllerOptions o;
  o.refuse_at_point = 2;
  FakeController controller(o);
  SimpleMessageDriver driver(controller.DriverOptions());
  ASSERT_TRUE(driver.Connect().ok());
  const DriverResult r =
      driver.StreamTrajectory({Point(0.1, 0.1), Point(0.2, 0.1), Point(0.3, 0.1)});
  EXPECT_EQ(r.status, DriverStatus::kPointRefused);
  EXPECT_NE(r.message.find("refused trajectory point 1"), std::string::npos) << r.message;
  EXPECT_EQ(controller.points_accepted(), 1);  // the third point was never sent
}

TEST(SimpleMessageDriverTest, DroppedConnection) {
  FakeControllerOptions o;
  o.drop_at_point = 1;
  FakeController controller(o);
  SimpleMessageDriver driver(controller.DriverOptions());
  ASSERT_TRUE(driver.Connect().ok());
  const DriverResult r = driver.StreamTrajectory({Point(0.1, 0.1)});
  EXPECT_EQ(r.status, DriverStatus::kConnectionLost) << r.message;
  JointState s;
  EXPECT_EQ(driver.ReadJointState(&s).status, DriverStatus::kNotConnected);
}

TEST(SimpleMessageDriverTest, SilentControllerTimesOut) {
  FakeControllerOptions o;
  o.silent_at_point = 1;
  FakeController controller(o);
  SimpleMessageDriverOptions d = controller.DriverOptions();
  d.reply_timeout = 0.2;
  SimpleMessageDriver driver(d);
  ASSERT_TRUE(driver.Connect().ok());
  const auto start = std::chrono::steady_clock::now();
  const DriverResult r = driver.StreamTrajectory({Point(0.1, 0.1)});
  const double waited =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_EQ(r.status, DriverStatus::kTimeout) << r.message;
  EXPECT_NE(r.message.find("stopped answering"), std::string::npos) << r.message;
  EXPECT_LT(waited, 1.0);
}

TEST(SimpleMessageDriverTest, NothingListeningFailsToConnect) {
  TcpListener l;
  ASSERT_TRUE(l.Listen(0).ok());
  const int port = l.port();
  l.Close();  // the port is now (very likely) closed
  SimpleMessageDriverOptions o;
  o.host = "127.0.0.1";
  o.motion_port = port;
  o.state_port = port == 65535 ? port - 1 : port + 1;
  o.connect_timeout = 0.5;
  SimpleMessageDriver driver(o);
  const DriverResult r = driver.Connect();
  EXPECT_EQ(r.status, DriverStatus::kNotConnected);
  EXPECT_NE(r.message.find("motion port"), std::string::npos) << r.message;
}

TEST(SimpleMessageDriverTest, OptionsAreChecked) {
  SimpleMessageDriverOptions o;
  std::string error;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("host"), std::string::npos);
  o.host = "ctrl";
  o.state_port = o.motion_port;
  EXPECT_FALSE(o.IsValid(&error));
  o.state_port = 11002;
  o.reply_timeout = 0.0;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("reply_timeout"), std::string::npos);
}

}  // namespace
}  // namespace bodyspace::hw
