// A cell's catalogue: the input is the "catalogue" array, read inside the reference cell file
// (the catalogue has no file of its own), then a scene is read against the catalogue so the
// kinds' sizes and holes reach the scene checks.
#include <sstream>

#include "io/cell.h"
#include "io/json_fields.h"
#include "io/scene.h"
#include "tests/fuzz/fuzz_util.h"

namespace {
// The reference cell's kinds (fuse-14x51 and its stand), one of each.
const char* kScene = R"({"format": "bodyspace.scene/1", "frame": "world", "objects": [
  {"id": "fuse1", "kind": "fuse-14x51", "position": [0.10, 0.20, 0.0], "yaw": 0.0},
  {"id": "stand1", "kind": "stand-14x51", "position": [0.30, -0.10, 0.0], "yaw": 0.5}]})";
}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  bodyspace::fuzz::Quiet();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace io = bodyspace::io;
  static const std::string source = io::ReferenceCellPath();
  static const nlohmann::json reference = io::ReadJsonFile(source);
  bodyspace::fuzz::ExpectOnlyError([&] {
    nlohmann::json cell = reference;
    cell["catalogue"] = io::ParseJson(bodyspace::fuzz::AsString(data, size), "fuzz/catalogue");
    const io::CellDescription d = io::CellDescriptionFromJson(cell, source);
    for (const auto& kind : d.catalogue.kinds) kind.FootprintRadius();
    std::istringstream in(kScene);
    io::ReadScene(in, d.catalogue, "fuzz/scene.json");
  });
  return 0;
}
