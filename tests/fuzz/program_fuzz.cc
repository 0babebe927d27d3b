// program.json (bodyspace.program/1): the reader and the validation it runs.
#include <sstream>

#include "io/program.h"
#include "tests/fuzz/fuzz_util.h"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  bodyspace::fuzz::Quiet();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  bodyspace::fuzz::ExpectOnlyError([&] {
    std::istringstream in(bodyspace::fuzz::AsString(data, size));
    bodyspace::io::ReadProgram(in, "fuzz/program.json");
  });
  return 0;
}
