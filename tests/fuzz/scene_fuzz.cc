// scene.json (bodyspace.scene/1) against the default catalogue.
#include <sstream>

#include "io/scene.h"
#include "tests/fuzz/fuzz_util.h"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  bodyspace::fuzz::Quiet();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const bodyspace::io::Catalogue catalogue = bodyspace::io::DefaultCatalogue();
  bodyspace::fuzz::ExpectOnlyError([&] {
    std::istringstream in(bodyspace::fuzz::AsString(data, size));
    bodyspace::io::ReadScene(in, catalogue, "fuzz/scene.json");
  });
  return 0;
}
