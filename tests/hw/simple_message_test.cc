#include "hw/simple_message.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "io/error.h"

namespace bodyspace::hw::simple_message {
namespace {
using ::testing::HasSubstr;

// Decodes a frame produced by EncodeFrame the way a receiver does: prefix, then the rest.
Message RoundTrip(const Message& m) {
  const std::vector<std::uint8_t> frame = EncodeFrame(m);
  const int length = FrameLength(frame.data(), "test");
  EXPECT_EQ(static_cast<std::size_t>(length + kPrefixBytes), frame.size());
  return DecodeFrame(frame.data() + kPrefixBytes, length, "test");
}

TEST(SimpleMessageTest, JointTrajPtIsLittleEndianWithTheDocumentedLayout) {
  JointTrajPt p;
  p.sequence = 7;
  p.joints[0] = 1.0f;
  p.velocity = 0.5f;
  p.duration = 2.0f;
  const std::vector<std::uint8_t> f = EncodeFrame(Encode(p, CommType::kRequest));
  // 4 prefix + 12 header + 52 body; length counts header and body.
  ASSERT_EQ(f.size(), 68u);
  EXPECT_EQ(f[0], 64);
  EXPECT_EQ(f[4], 11);  // JOINT_TRAJ_PT
  EXPECT_EQ(f[8], 2);   // service request
  EXPECT_EQ(f[12], 0);  // reply code unused
  EXPECT_EQ(f[16], 7);  // sequence
  // 1.0f = 0x3f800000, low byte first.
  EXPECT_EQ(f[20], 0x00);
  EXPECT_EQ(f[23], 0x3f);
  EXPECT_EQ(f[20 + 9 * 4 + 3], 0x00);  // joint 10 is zero
  EXPECT_EQ(f[60 + 3], 0x3f);          // velocity 0.5f = 0x3f000000 follows the joints
  EXPECT_EQ(f[64 + 3], 0x40);          // duration 2.0f = 0x40000000 ends the frame
}

TEST(SimpleMessageTest, EveryMessageRoundTrips) {
  JointTrajPt p;
  p.sequence = -4;
  for (int i = 0; i < kMaxJoints; ++i) p.joints[i] = 0.1f * static_cast<float>(i) - 0.3f;
  p.velocity = 0.25f;
  p.duration = 1.5f;
  const Message pm = RoundTrip(Encode(p, CommType::kReply, ReplyCode::kFailure));
  EXPECT_EQ(pm.comm, CommType::kReply);
  EXPECT_EQ(pm.reply, ReplyCode::kFailure);
  const JointTrajPt p2 = DecodeJointTrajPt(pm, "test");
  EXPECT_EQ(p2.sequence, -4);
  EXPECT_EQ(p2.joints, p.joints);
  EXPECT_EQ(p2.velocity, 0.25f);
  EXPECT_EQ(p2.duration, 1.5f);

  JointFeedback f;
  f.valid_fields = JointFeedback::kTime | JointFeedback::kPosition;
  f.time = 12.25f;
  f.positions[5] = -3.0f;
  f.velocities[1] = 0.5f;
  f.accelerations[9] = 9.0f;
  const JointFeedback f2 = DecodeJointFeedback(RoundTrip(Encode(f)), "test");
  EXPECT_EQ(f2.valid_fields, f.valid_fields);
  EXPECT_EQ(f2.time, f.time);
  EXPECT_EQ(f2.positions, f.positions);
  EXPECT_EQ(f2.velocities, f.velocities);
  EXPECT_EQ(f2.accelerations, f.accelerations);

  JointPosition jp;
  jp.sequence = 3;
  jp.joints[2] = 1.25f;
  const JointPosition jp2 = DecodeJointPosition(RoundTrip(Encode(jp)), "test");
  EXPECT_EQ(jp2.sequence, 3);
  EXPECT_EQ(jp2.joints, jp.joints);

  RobotStatus s;
  s.drives_powered = 1;
  s.e_stopped = 0;
  s.error_code = 42;
  s.in_error = 1;
  s.in_motion = 0;
  s.mode = 2;
  s.motion_possible = -1;
  const Message sm = RoundTrip(Encode(s));
  EXPECT_EQ(sm.body.size(), static_cast<std::size_t>(kRobotStatusBytes));
  // drives_powered comes first on the wire, motion_possible last.
  EXPECT_EQ(sm.body[0], 1);
  EXPECT_EQ(sm.body[8], 42);
  const RobotStatus s2 = DecodeRobotStatus(sm, "test");
  EXPECT_EQ(s2.error_code, 42);
  EXPECT_EQ(s2.in_error, 1);
  EXPECT_EQ(s2.mode, 2);
  EXPECT_EQ(s2.motion_possible, -1);
}

TEST(SimpleMessageTest, MalformedFramesAreRejectedWithTheSource) {
  // A length below the header, or absurdly large (a big-endian peer sends 0x40000000 for 64).
  const std::uint8_t small[4] = {8, 0, 0, 0};
  EXPECT_THAT([&] { FrameLength(small, "ctrl:11000"); },
              ::testing::ThrowsMessage<Error>(HasSubstr("ctrl:11000: frame length 8")));
  const std::uint8_t big_endian[4] = {0, 0, 0, 64};
  EXPECT_THROW(FrameLength(big_endian, "ctrl"), Error);

  std::vector<std::uint8_t> header(12, 0);
  header[0] = 11;
  header[4] = 9;  // comm type 9
  EXPECT_THAT([&] { DecodeFrame(header.data(), 12, "ctrl"); },
              ::testing::ThrowsMessage<Error>(HasSubstr("comm type 9")));
  header[4] = 3;
  header[8] = 5;  // reply code 5
  EXPECT_THROW(DecodeFrame(header.data(), 12, "ctrl"), Error);
  EXPECT_THROW(DecodeFrame(header.data(), 8, "ctrl"), Error);

  // The right type with a short body, and the wrong type.
  Message m = Encode(JointTrajPt{}, CommType::kRequest);
  m.body.pop_back();
  EXPECT_THAT([&] { DecodeJointTrajPt(m, "ctrl"); },
              ::testing::ThrowsMessage<Error>(HasSubstr("51 bytes, expected 52")));
  EXPECT_THAT(
      [&] { DecodeJointFeedback(Encode(RobotStatus{}), "ctrl"); },
      ::testing::ThrowsMessage<Error>(HasSubstr("expected a JOINT_FEEDBACK message, got STATUS")));
}

}  // namespace
}  // namespace bodyspace::hw::simple_message
