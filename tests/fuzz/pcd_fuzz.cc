// A PCD file as the readers take it (path only): any cloud (ReadPcd, strict and dropping
// non-finite points) and an organised 4 x 3 cloud (ReadOrganisedPcd, the frames' cloud.pcd).
#include "io/frame_format.h"
#include "io/point_cloud.h"
#include "tests/fuzz/fuzz_util.h"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  bodyspace::fuzz::Quiet();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::string path = (bodyspace::fuzz::ScratchDir() / "cloud.pcd").string();
  bodyspace::fuzz::WriteBytes(path, bodyspace::fuzz::AsString(data, size));
  bodyspace::fuzz::ExpectOnlyError([&] { bodyspace::io::ReadPcd(path); });
  bodyspace::fuzz::ExpectOnlyError([&] { bodyspace::io::ReadPcd(path, true); });
  bodyspace::fuzz::ExpectOnlyError([&] { bodyspace::io::ReadOrganisedPcd(path, 4, 3); });
  return 0;
}
