// A byte stream from a controller, decoded frame by frame as the driver does: the length
// prefix, the header, then the typed decoder of the frame's message type.
#include <cstring>

#include "hw/simple_message.h"
#include "tests/fuzz/fuzz_util.h"

namespace sm = bodyspace::hw::simple_message;

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  bodyspace::fuzz::Quiet();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string source = "fuzz:stream";
  std::size_t at = 0;
  while (size - at >= sm::kPrefixBytes) {
    int length = 0;
    try {
      length = sm::FrameLength(data + at, source);
    } catch (const bodyspace::Error&) {
      return 0;
    }
    at += sm::kPrefixBytes;
    if (length < 0 || static_cast<std::size_t>(length) > size - at) return 0;
    // A copy of exactly the frame, so ASan sees any read beyond `length`.
    const std::vector<std::uint8_t> frame(data + at, data + at + length);
    at += static_cast<std::size_t>(length);
    bodyspace::fuzz::ExpectOnlyError([&] {
      const sm::Message m = sm::DecodeFrame(frame.data(), length, source);
      sm::MsgTypeName(m.type);
      bodyspace::fuzz::ExpectOnlyError([&] { sm::DecodeJointTrajPt(m, source); });
      bodyspace::fuzz::ExpectOnlyError([&] { sm::DecodeJointPosition(m, source); });
      bodyspace::fuzz::ExpectOnlyError([&] { sm::DecodeJointFeedback(m, source); });
      bodyspace::fuzz::ExpectOnlyError([&] { sm::DecodeRobotStatus(m, source); });
    });
  }
  return 0;
}
