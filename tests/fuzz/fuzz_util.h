#pragma once

// Shared by the libFuzzer targets. A reader's one accepted failure is bodyspace::Error; any
// other exception escapes to libFuzzer (reported as a crash with its input), as do sanitizer
// reports, so a target only needs to call its reader inside ExpectOnlyError.

#include <spdlog/spdlog.h>
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <system_error>

#include "io/error.h"

namespace bodyspace::fuzz {

inline std::string AsString(const std::uint8_t* data, std::size_t size) {
  return std::string(reinterpret_cast<const char*>(data), size);
}

// Readers that only take a path read from here: tmpfs when the machine has one (a file per
// execution on disk would make the disk, not the reader, the bottleneck), one directory per
// process so that parallel fuzzing jobs never read each other's inputs.
inline const std::filesystem::path& ScratchDir() {
  static const std::filesystem::path dir = [] {
    namespace fs = std::filesystem;
    const fs::path base =
        fs::is_directory("/dev/shm") ? fs::path("/dev/shm") : fs::temp_directory_path();
    fs::path d = base / ("bodyspace-fuzz-" + std::to_string(::getpid()));
    fs::remove_all(d);
    fs::create_directories(d);
    std::atexit([] {
      std::error_code ec;
      std::filesystem::remove_all(ScratchDir(), ec);
    });
    return d;
  }();
  return dir;
}

inline void WriteBytes(const std::filesystem::path& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

// The readers' warnings would flood the fuzzer's output; their errors are thrown, not logged.
inline void Quiet() { spdlog::set_level(spdlog::level::off); }

template <class F>
void ExpectOnlyError(F&& read) {
  try {
    read();
  } catch (const bodyspace::Error&) {
  }
}

}  // namespace bodyspace::fuzz

// The whole of a target whose reader takes a stream named `in` (and a source name for its
// errors): `call` reads it, e.g. BODYSPACE_FUZZ_STREAM_READER(io::ReadProgram(in, "p.json")).
#define BODYSPACE_FUZZ_STREAM_READER(call)                                            \
  extern "C" int LLVMFuzzerInitialize(int*, char***) {                                \
    bodyspace::fuzz::Quiet();                                                         \
    return 0;                                                                         \
  }                                                                                   \
  extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) { \
    bodyspace::fuzz::ExpectOnlyError([&] {                                            \
      std::istringstream in(bodyspace::fuzz::AsString(data, size));                   \
      call;                                                                           \
    });                                                                               \
    return 0;                                                                         \
  }
