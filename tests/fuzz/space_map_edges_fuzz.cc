// A space map's edges.mtx (Matrix Market) for a map of kNodes nodes (the seeds' size) and for
// any size (expected_nodes < 0, where the size line alone bounds the indices).
#include <sstream>

#include "io/space_map_format.h"
#include "tests/fuzz/fuzz_util.h"

namespace {
constexpr int kNodes = 6;
}

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  bodyspace::fuzz::Quiet();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text = bodyspace::fuzz::AsString(data, size);
  for (const int nodes : {kNodes, -1}) {
    bodyspace::fuzz::ExpectOnlyError([&] {
      std::istringstream in(text);
      bodyspace::io::ReadSpaceMapEdges(in, "fuzz/edges.mtx", nodes);
    });
  }
  return 0;
}
