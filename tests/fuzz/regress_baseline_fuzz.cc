// A regression baseline (tests/regress/*.json); the reader takes only a path.
#include "io/regress.h"
#include "tests/fuzz/fuzz_util.h"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  bodyspace::fuzz::Quiet();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::string path = (bodyspace::fuzz::ScratchDir() / "baseline.json").string();
  bodyspace::fuzz::WriteBytes(path, bodyspace::fuzz::AsString(data, size));
  bodyspace::fuzz::ExpectOnlyError([&] { bodyspace::io::ReadBaseline(path); });
  return 0;
}
