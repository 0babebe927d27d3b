// An artifact's manifest.json as ReadAndVerifyArtifact reads it, in a directory holding one
// small file (the seeds' manifests list it), so the hash and size checks run too.
#include <filesystem>

#include "io/manifest.h"
#include "tests/fuzz/fuzz_util.h"

namespace fs = std::filesystem;

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  bodyspace::fuzz::Quiet();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const fs::path dir = [] {
    const fs::path d = bodyspace::fuzz::ScratchDir() / "artifact";
    fs::create_directories(d);
    bodyspace::fuzz::WriteBytes(d / "data.csv", "x\n1\n");
    return d;
  }();
  bodyspace::fuzz::WriteBytes(dir / "manifest.json", bodyspace::fuzz::AsString(data, size));
  bodyspace::fuzz::ExpectOnlyError([&] { bodyspace::io::ReadAndVerifyArtifact(dir, ""); });
  bodyspace::fuzz::ExpectOnlyError([&] { bodyspace::io::ReadAndVerifyArtifact(dir, "babble"); });
  return 0;
}
