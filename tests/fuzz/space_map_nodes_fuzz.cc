// A space map's nodes.csv.
#include <sstream>

#include "io/space_map_format.h"
#include "tests/fuzz/fuzz_util.h"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  bodyspace::fuzz::Quiet();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  bodyspace::fuzz::ExpectOnlyError([&] {
    std::istringstream in(bodyspace::fuzz::AsString(data, size));
    bodyspace::io::ReadSpaceMapNodes(in, "fuzz/nodes.csv");
  });
  return 0;
}
