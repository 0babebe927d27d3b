// An external tracker's CSV (t,x,y,z).
#include <sstream>

#include "io/tracker_log.h"
#include "tests/fuzz/fuzz_util.h"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  bodyspace::fuzz::Quiet();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  bodyspace::fuzz::ExpectOnlyError([&] {
    std::istringstream in(bodyspace::fuzz::AsString(data, size));
    bodyspace::io::ReadTrackerLog(in, "fuzz/tracker.csv");
  });
  return 0;
}
