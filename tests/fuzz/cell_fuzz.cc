// A cell file loaded as a cell: the reader (io::ReadCellDescription) and then every arm's URDF
// (hw::Cell::Load), so a mutated cell reaches the URDF checks against the working ranges. The
// file sits beside links to the reference arms' URDFs and the maker descriptions, so that the
// seeds (reference and mixed cells) name files that exist.
#include <filesystem>

#include "hw/cell.h"
#include "tests/fuzz/fuzz_util.h"

namespace fs = std::filesystem;

namespace {
fs::path CellPath() {
  const fs::path data = fs::path(BODYSPACE_TEST_SOURCE_DIR) / "hw" / "data";
  const fs::path cells = bodyspace::fuzz::ScratchDir() / "reference_cell";
  fs::create_directories(cells);
  for (const char* urdf : {"rx130b.urdf", "tx90l.urdf"}) {
    fs::create_symlink(data / "reference_cell" / urdf, cells / urdf);
  }
  fs::create_directory_symlink(data / "descriptions",
                               bodyspace::fuzz::ScratchDir() / "descriptions");
  return cells / "cell.json";
}
}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  bodyspace::fuzz::Quiet();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::string path = CellPath().string();
  bodyspace::fuzz::WriteBytes(path, bodyspace::fuzz::AsString(data, size));
  bodyspace::fuzz::ExpectOnlyError([&] { bodyspace::hw::Cell::Load(path); });
  return 0;
}
