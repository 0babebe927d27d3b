// An arm description (URDF) as hw::RobotModel reads it, with and without a cell-declared tool;
// package:// resolves into the maker descriptions of hw/data/descriptions.
#include <filesystem>

#include "hw/cell.h"
#include "hw/robot_model.h"
#include "tests/fuzz/fuzz_util.h"

namespace fs = std::filesystem;

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  bodyspace::fuzz::Quiet();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using bodyspace::hw::RobotLoadOptions;
  using bodyspace::hw::RobotModel;
  static const fs::path descriptions = fs::path(BODYSPACE_TEST_SOURCE_DIR) / "hw/data/descriptions";
  static const std::string source = (descriptions / "ur_description/urdf/fuzz.urdf").string();
  static const RobotLoadOptions plain = [] {
    RobotLoadOptions o;
    o.packages = {{"ur_description", (descriptions / "ur_description").string()},
                  {"abb_irb2400_support", (descriptions / "abb_irb2400_support").string()}};
    return o;
  }();
  // The mixed cell's UR5 tool, so a maker's description (no tcp link) loads too.
  static const RobotLoadOptions with_tool = [] {
    RobotLoadOptions o = plain;
    const bodyspace::io::CellDescription cell = bodyspace::io::ReadCellDescription(
        (fs::path(BODYSPACE_TEST_SOURCE_DIR) / "hw/data/mixed_cell/cell.json").string());
    for (const auto& arm : cell.arms) {
      if (arm.tool) o.tool = arm.tool;
    }
    return o;
  }();
  const std::string xml = bodyspace::fuzz::AsString(data, size);
  bodyspace::fuzz::ExpectOnlyError([&] { RobotModel::FromUrdfString(xml, source, plain); });
  bodyspace::fuzz::ExpectOnlyError([&] { RobotModel::FromUrdfString(xml, source, with_tool); });
  return 0;
}
