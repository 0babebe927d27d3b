// babble.csv, without and with joint bounds (the second path rejects rows outside them).
#include <sstream>

#include "io/babble_log.h"
#include "tests/fuzz/fuzz_util.h"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  bodyspace::fuzz::Quiet();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using bodyspace::io::JointBounds;
  static const JointBounds bounds = [] {
    JointBounds b;
    b.lower.setConstant(-3.0);
    b.upper.setConstant(3.0);
    return b;
  }();
  const std::string text = bodyspace::fuzz::AsString(data, size);
  bodyspace::fuzz::ExpectOnlyError([&] {
    std::istringstream in(text);
    bodyspace::io::ReadBabbleLog(in, "fuzz/babble.csv");
  });
  bodyspace::fuzz::ExpectOnlyError([&] {
    std::istringstream in(text);
    bodyspace::io::ReadBabbleLog(in, "fuzz/babble.csv", bounds);
  });
  return 0;
}
